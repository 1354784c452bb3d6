#include "app/lcm_connection.h"

#include "core/input_error.h"

#include <fcntl.h>
#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdlib>
#include <cstring>

namespace eyeloop::app {
namespace {

// LCM 1.3.1's providers (lcm.c); an unknown one would only make LCM print "provider not found".
constexpr std::array<const char*, 5> kProviders = {"udpm", "mpudpm", "tcpq", "file", "memq"};

// How long a tcpq:// hub has to accept a connection.
constexpr int kTcpqConnectTimeoutMs = 500;

// Whether a TCP connection to host:port is accepted within `timeout_ms`; the reason when not.
std::string TcpConnectError(const std::string& host, const std::string& port, int timeout_ms) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* addresses = nullptr;
  if (const int error = ::getaddrinfo(host.c_str(), port.c_str(), &hints, &addresses)) {
    return std::string("cannot resolve it: ") + ::gai_strerror(error);
  }
  std::string reason = "no address";
  for (const addrinfo* address = addresses; address != nullptr; address = address->ai_next) {
    const int fd = ::socket(address->ai_family, address->ai_socktype | SOCK_NONBLOCK,
                            address->ai_protocol);
    if (fd < 0) {
      reason = std::strerror(errno);
      continue;
    }
    int error = 0;
    if (::connect(fd, address->ai_addr, address->ai_addrlen) != 0) {
      error = errno;
      if (error == EINPROGRESS) {
        pollfd descriptor{fd, POLLOUT, 0};
        const int ready = ::poll(&descriptor, 1, timeout_ms);
        socklen_t length = sizeof(error);
        if (ready == 0) {
          error = ETIMEDOUT;
        } else if (ready < 0 || ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &error, &length) != 0) {
          error = errno;
        }
      }
    }
    ::close(fd);
    if (error == 0) {
      ::freeaddrinfo(addresses);
      return "";
    }
    reason = std::strerror(error);
  }
  ::freeaddrinfo(addresses);
  return reason;
}

// LCM 1.3.1's tcpq:// aborts the process ("bit out of range 0 - FD_SETSIZE") when its hub does
// not answer: the hub is tried first. The address is tcpq://HOST:PORT (LCM's defaults:
// localhost, 7700), options after '?'.
void CheckTcpqHub(const std::string& where, const std::string& address) {
  const std::string host_port = address.substr(0, address.find('?'));
  const size_t colon = host_port.rfind(':');
  std::string host = colon == std::string::npos ? host_port : host_port.substr(0, colon);
  std::string port = colon == std::string::npos ? "" : host_port.substr(colon + 1);
  if (host.empty()) host = "localhost";
  if (port.empty()) port = "7700";
  const std::string error = TcpConnectError(host, port, kTcpqConnectTimeoutMs);
  if (!error.empty()) {
    throw InputError(where + ": no LCM TCP hub answers at " + host + ":" + port + " (" + error +
                     "): tcpq:// needs one running (LCM's Java lcm.tcpq.TCPService); start it, "
                     "or use udpm://");
  }
}

}  // namespace

std::string EffectiveLcmUrl(const std::string& url) {
  if (!url.empty()) return url;
  const char* environment = std::getenv("LCM_DEFAULT_URL");
  if (environment != nullptr && environment[0] != '\0') return environment;
  return "udpm://239.255.76.67:7667?ttl=0";
}

std::unique_ptr<lcm::LCM> OpenLcm(const std::string& command, const std::string& url,
                                  std::ostream& err) {
  const std::string effective = EffectiveLcmUrl(url);
  // Named as the user gave it: the option, or the environment variable behind the default.
  const std::string where =
      url.empty() ? "$LCM_DEFAULT_URL '" + effective + "'" : "--lcm-url '" + effective + "'";
  const size_t separator = effective.find("://");
  if (separator == std::string::npos || separator == 0) {
    throw InputError(where +
                     ": not an LCM URL (expected provider://address, e.g. "
                     "udpm://239.255.76.67:7667?ttl=0)");
  }
  const std::string provider = effective.substr(0, separator);
  if (std::find(kProviders.begin(), kProviders.end(), provider) == kProviders.end()) {
    throw InputError(where + ": LCM has no provider '" + provider +
                     "' (udpm, mpudpm, tcpq, file, memq)");
  }
  if (provider == "memq") {
    throw InputError(where + ": memq:// delivers only within one process, and eyeloop " + command +
                     " talks to other processes: use udpm:// (eyeloop demo runs the servo and "
                     "the simulator in one process on memq://)");
  }
  if (provider == "tcpq") CheckTcpqHub(where, effective.substr(separator + 3));
  auto lcm = std::make_unique<lcm::LCM>(effective);
  if (lcm->good()) return lcm;
  err << "eyeloop " << command << ": cannot open LCM '" << effective << "'"
      << (provider == "udpm" || provider == "mpudpm"
              ? ": LCM's reason is above (usually no multicast route; keeping the traffic on "
                "this machine takes ttl=0 and a route of 224.0.0.0/4 to lo)"
              : ": LCM's reason is above");
  err << "\n";
  return nullptr;
}

}  // namespace eyeloop::app
