// Tests of the udpm receive-port check (src/protocol/udpm_port.hpp): the URL parsing, and that
// a port held by a socket that does not share it is reported while ports LCM can share are not.
#include "protocol/udpm_port.hpp"

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include <cstdlib>
#include <string>

namespace {

//! A UDP socket bound to 0.0.0.0:<port given by the kernel>, with or without SO_REUSEADDR.
class HeldPort {
 public:
  explicit HeldPort(bool reuse) {
    fd_ = socket(AF_INET, SOCK_DGRAM, 0);
    EXPECT_GE(fd_, 0);
    const int one = 1;
    if (reuse) setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_ANY);
    addr.sin_port = 0;
    EXPECT_EQ(bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr), 0);
    socklen_t len = sizeof addr;
    getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &len);
    port_ = ntohs(addr.sin_port);
  }
  ~HeldPort() { close(fd_); }
  int port() const { return port_; }
  std::string url() const { return "udpm://239.255.76.67:" + std::to_string(port_) + "?ttl=0"; }

 private:
  int fd_ = -1;
  int port_ = 0;
};

}  // namespace

TEST(UdpmEndpoint, ParsesAddressPortAndOptions) {
  auto e = ilogmr::udpm_endpoint("udpm://239.255.76.68:7701?ttl=0&recv_buf_size=100000");
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->address, "239.255.76.68");
  EXPECT_EQ(e->port, 7701);
  e = ilogmr::udpm_endpoint("udpm://239.255.76.69");
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->address, "239.255.76.69");
  EXPECT_EQ(e->port, 7667);  // LCM's default port
  EXPECT_FALSE(ilogmr::udpm_endpoint("memq://").has_value());
  EXPECT_FALSE(ilogmr::udpm_endpoint("file:///tmp/x.log?speed=0").has_value());
  for (const char* bad :
       {"udpm://239.255.76.67:", "udpm://239.255.76.67:0", "udpm://239.255.76.67:70000", "udpm://239.255.76.67:12ab"})
    EXPECT_THROW(ilogmr::udpm_endpoint(bad), std::invalid_argument) << bad;
  EXPECT_NE(ilogmr::udpm_port_problem("udpm://239.255.76.67:70000").find("not a number"), std::string::npos);
}

TEST(UdpmEndpoint, EmptyUrlIsLcmDefaultUrl) {
  setenv("LCM_DEFAULT_URL", "udpm://239.255.76.70:7702", 1);
  auto e = ilogmr::udpm_endpoint("");
  unsetenv("LCM_DEFAULT_URL");
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->port, 7702);
  e = ilogmr::udpm_endpoint("");
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->port, 7667);
}

TEST(UdpmPortProblem, PortHeldWithoutSharingIsReported) {
  const HeldPort held(/*reuse=*/false);
  const std::string why = ilogmr::udpm_port_problem(held.url());
  EXPECT_NE(why.find("Address already in use"), std::string::npos) << why;
  EXPECT_NE(why.find(std::to_string(held.port())), std::string::npos) << why;
  EXPECT_THROW(ilogmr::require_udpm_port_free(held.url()), std::runtime_error);
}

TEST(UdpmPortProblem, SharedPortsAndOtherProvidersAreFine) {
  const HeldPort shared(/*reuse=*/true);  // how LCM itself binds: others may join
  EXPECT_EQ(ilogmr::udpm_port_problem(shared.url()), "");
  EXPECT_EQ(ilogmr::udpm_port_problem("memq://"), "");
  EXPECT_EQ(ilogmr::udpm_port_problem("file:///nonexistent.log?speed=0"), "");
}

TEST(UdpmPortProblem, PortOfAReceivingLcmIsFine) {
  const HeldPort probe(/*reuse=*/true);  // a port the kernel just gave out, then freed below
  const std::string url = probe.url();
  lcm::LCM lcm(url);
  if (!lcm.good()) GTEST_SKIP() << "udpm does not open here (no multicast route?)";
  struct Sink {
    void on(const lcm::ReceiveBuffer*, const std::string&) {}
  } sink;
  lcm.subscribe("UDPM_PORT_TEST", &Sink::on, &sink);  // binds the receive socket
  EXPECT_EQ(ilogmr::udpm_port_problem(url), "");
}

TEST(EphemeralPortRange, IsAValidRange) {
  const auto [lo, hi] = ilogmr::ephemeral_port_range();
  EXPECT_GE(lo, 1);
  EXPECT_LE(lo, hi);
  EXPECT_LE(hi, 65535);
}
