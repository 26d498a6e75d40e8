#pragma once
// Is an LCM udpm URL's port free for receiving?
//
// LCM's udpm transport binds its receive socket to 0.0.0.0:<port> with SO_REUSEADDR, so any
// number of LCM programs share a port. A socket that holds the same port WITHOUT SO_REUSEADDR
// (another program, or the ephemeral port the kernel gave some socket's sendto) makes that bind
// fail with EADDRINUSE. LCM 1.3.1 then only prints "bind: Address already in use": lcm::LCM is
// still good(), publishing works, nothing is ever received, subscribe() may return nullptr, and a
// later handle from another thread waits forever (the failed setup never clears its
// "creating the read thread" flag). So every program that subscribes checks the port first, with
// the same bind LCM will do, and refuses to start with a clear message.
//
// A race remains (a socket may take the port between the check and LCM's bind); for a port
// outside the kernel's ephemeral range only a program binding it explicitly can take it.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

namespace ilogmr {

//! The multicast address and port of a udpm URL; nullopt for other providers (memq, file, ...).
//! An empty URL means $LCM_DEFAULT_URL or LCM's default, as for lcm::LCM.
struct UdpmEndpoint {
  std::string address;  //!< e.g. "239.255.76.67"
  int port = 7667;      //!< [1, 65535]
};

//! Throws std::invalid_argument for a udpm URL whose port is not a number in [1, 65535].
inline std::optional<UdpmEndpoint> udpm_endpoint(std::string url) {
  if (url.empty()) {
    const char* env = std::getenv("LCM_DEFAULT_URL");
    url = env != nullptr && *env != '\0' ? env : "udpm://239.255.76.67:7667";
  }
  const std::string scheme = "udpm://";
  if (url.compare(0, scheme.size(), scheme) != 0) return std::nullopt;
  std::string rest = url.substr(scheme.size());
  rest = rest.substr(0, rest.find('?'));
  UdpmEndpoint e;
  const std::size_t colon = rest.find(':');
  e.address = rest.substr(0, colon);
  if (e.address.empty()) e.address = "239.255.76.67";
  if (colon != std::string::npos) {
    const std::string p = rest.substr(colon + 1);
    char* end = nullptr;
    const long v = std::strtol(p.c_str(), &end, 10);
    if (p.empty() || *end != '\0' || v < 1 || v > 65535)
      throw std::invalid_argument("LCM URL '" + url + "': port '" + p + "' is not a number in [1, 65535]");
    e.port = static_cast<int>(v);
  }
  return e;
}

//! Empty if LCM can bind the URL's receive port (or the URL is not udpm); otherwise why not.
inline std::string udpm_port_problem(const std::string& url) {
  std::optional<UdpmEndpoint> e;
  try {
    e = udpm_endpoint(url);
  } catch (const std::invalid_argument& ex) {
    return ex.what();
  }
  if (!e) return {};
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) return std::string("cannot create a UDP socket: ") + std::strerror(errno);
  const int one = 1;
  setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_ANY);
  addr.sin_port = htons(static_cast<std::uint16_t>(e->port));
  const int rc = bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr);
  const int err = errno;
  close(fd);
  if (rc == 0) return {};
  std::string why = "LCM URL '" + url + "': UDP port " + std::to_string(e->port) + " cannot be bound for receiving (" +
                    std::strerror(err) + ")";
  if (err == EADDRINUSE)
    why += ": a socket that does not share it holds that port (see 'ss -uanp sport = :" + std::to_string(e->port) +
           "'); LCM would send but never receive there. Choose another port";
  return why;
}

//! Throws std::runtime_error with udpm_port_problem()'s text when it is not empty.
inline void require_udpm_port_free(const std::string& url) {
  const std::string why = udpm_port_problem(url);
  if (!why.empty()) throw std::runtime_error(why);
}

//! The kernel's ephemeral port range (/proc/sys/net/ipv4/ip_local_port_range), or Linux's
//! default 32768-60999 when it cannot be read. Ports in it are handed out to unbound sockets.
inline std::pair<int, int> ephemeral_port_range() {
  std::ifstream in("/proc/sys/net/ipv4/ip_local_port_range");
  int lo = 0, hi = 0;
  if (in >> lo >> hi && lo >= 1 && hi >= lo && hi <= 65535) return {lo, hi};
  return {32768, 60999};
}

}  // namespace ilogmr
