// Tests of the experiment's LCM side (tools/runner/bus.cpp, UdpmReservation in pipeline.cpp):
// a taken port is refused up front (LCM 1.3.1 would open it deaf, and the Bus's receive thread
// would then never return), and reserved ports are private, free and outside the ephemeral range.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <cstdlib>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "bus.hpp"
#include "pipeline.hpp"
#include "protocol/udpm_port.hpp"

using ilogmr::runner::Bus;
using ilogmr::runner::UdpmReservation;

namespace {
std::string lock_path(int port) {
  const char* tmp = std::getenv("TMPDIR");
  return std::string(tmp != nullptr && *tmp != '\0' ? tmp : "/tmp") + "/ilogmr-udpm-" + std::to_string(port) + ".lock";
}
//! True if the port's lock file can be flocked now (by a new open file description).
bool lock_is_free(int port) {
  const int fd = open(lock_path(port).c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  if (fd < 0) return false;
  const bool free = flock(fd, LOCK_EX | LOCK_NB) == 0;
  close(fd);
  return free;
}
}  // namespace

TEST(Bus, RefusesAPortHeldWithoutSharing) {
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_ANY);
  ASSERT_EQ(bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr), 0);  // no SO_REUSEADDR
  socklen_t len = sizeof addr;
  getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  const std::string url = "udpm://239.255.76.67:" + std::to_string(ntohs(addr.sin_port)) + "?ttl=0";
  // Before the check this constructed a deaf Bus whose destructor never returned (CTest's
  // timeout would catch a hang here).
  try {
    Bus bus(url);
    ADD_FAILURE() << "Bus opened " << url << " although the port is taken";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("Address already in use"), std::string::npos) << e.what();
  }
  close(fd);
}

TEST(UdpmReservation, PortsArePrivateFreeAndOutsideTheEphemeralRange) {
  const auto [eph_lo, eph_hi] = ilogmr::ephemeral_port_range();
  std::vector<std::unique_ptr<UdpmReservation>> held;
  std::set<int> ports;
  for (int i = 0; i < 64; ++i) {
    held.push_back(std::make_unique<UdpmReservation>());
    const UdpmReservation& r = *held.back();
    EXPECT_TRUE(ports.insert(r.port()).second) << "port " << r.port() << " handed out twice";
    EXPECT_GE(r.port(), 20000);
    if (eph_lo > 20000 || eph_hi < 65535) {  // there is room outside the range
      EXPECT_TRUE(r.port() < eph_lo || r.port() > eph_hi) << r.port() << " is in " << eph_lo << "-" << eph_hi;
    }
    EXPECT_EQ(r.url(), "udpm://239.255.76.67:" + std::to_string(r.port()) + "?ttl=0");
    EXPECT_EQ(ilogmr::udpm_port_problem(r.url()), "");
    EXPECT_FALSE(lock_is_free(r.port())) << "port " << r.port() << " is not locked while reserved";
  }
  const int first = held.front()->port();
  held.clear();
  EXPECT_TRUE(lock_is_free(first)) << "port " << first << " still locked after its reservation ended";
}

TEST(UdpmReservation, SkipsReservedAndTakenPorts) {
  int reserved = 0, taken = 0, free_port = 0;
  { free_port = UdpmReservation().port(); }
  { reserved = UdpmReservation().port(); }
  ASSERT_NE(free_port, reserved);
  // Reserved: its lock is held through another open file description (as another process would).
  const int lock_fd = open(lock_path(reserved).c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  ASSERT_GE(lock_fd, 0);
  ASSERT_EQ(flock(lock_fd, LOCK_EX | LOCK_NB), 0);
  // Taken: bound without SO_REUSEADDR (the kernel picks the port).
  const int sock = socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_ANY);
  ASSERT_EQ(bind(sock, reinterpret_cast<const sockaddr*>(&addr), sizeof addr), 0);
  socklen_t len = sizeof addr;
  getsockname(sock, reinterpret_cast<sockaddr*>(&addr), &len);
  taken = ntohs(addr.sin_port);

  EXPECT_EQ(UdpmReservation({reserved, taken, free_port}).port(), free_port);
  EXPECT_EQ(UdpmReservation({taken, reserved, free_port}).port(), free_port);
  try {
    UdpmReservation r({reserved, taken});
    ADD_FAILURE() << "reserved port " << r.port() << " although both candidates are unusable";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("Address already in use"), std::string::npos) << e.what();
  }
  close(sock);
  close(lock_fd);
  EXPECT_EQ(UdpmReservation({reserved, free_port}).port(), reserved);  // free again
}
