// Opening LCM for the nodes: tcpq:// without a hub that answers is refused as bad input before
// LCM 1.3.1 gets to abort the process ("bit out of range 0 - FD_SETSIZE"). The control: with
// something accepting TCP connections at the address, the hub check passes.
#include "app/lcm_connection.h"

#include "core/input_error.h"

#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <sstream>
#include <string>
#include <thread>

namespace eyeloop::app {
namespace {

// The message of the InputError OpenLcm throws for `url`; empty when it throws none.
std::string OpenLcmError(const std::string& url) {
  std::ostringstream err;
  try {
    OpenLcm("servo", url, err);
  } catch (const InputError& error) {
    return error.what();
  }
  return "";
}

TEST(LcmConnectionTest, TcpqWithoutAHubIsRefused) {
  const std::string error = OpenLcmError("tcpq://127.0.0.1:1");
  EXPECT_NE(error.find("--lcm-url 'tcpq://127.0.0.1:1'"), std::string::npos) << error;
  EXPECT_NE(error.find("no LCM TCP hub answers at 127.0.0.1:1"), std::string::npos) << error;
}

// A listener that accepts one connection and closes it: the hub check passes (LCM's own
// handshake then fails, and OpenLcm says so without throwing).
TEST(LcmConnectionTest, TcpqWithAListenerPassesTheHubCheck) {
  const int listener = ::socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(listener, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  address.sin_port = 0;
  ASSERT_EQ(::bind(listener, reinterpret_cast<sockaddr*>(&address), sizeof(address)), 0);
  ASSERT_EQ(::listen(listener, 4), 0);
  socklen_t length = sizeof(address);
  ASSERT_EQ(::getsockname(listener, reinterpret_cast<sockaddr*>(&address), &length), 0);
  const std::string port = std::to_string(ntohs(address.sin_port));
  std::thread acceptor([listener] {
    for (int k = 0; k < 2; ++k) {
      const int connection = ::accept(listener, nullptr, nullptr);
      if (connection < 0) return;
      ::close(connection);
    }
  });
  const std::string error = OpenLcmError("tcpq://127.0.0.1:" + port);
  ::shutdown(listener, SHUT_RDWR);
  ::close(listener);
  acceptor.join();
  EXPECT_EQ(error.find("no LCM TCP hub"), std::string::npos) << error;
}

TEST(LcmConnectionTest, MemqAndUnknownProvidersAreRefused) {
  EXPECT_NE(OpenLcmError("memq://").find("one process"), std::string::npos);
  EXPECT_NE(OpenLcmError("nosuch://x").find("no provider 'nosuch'"), std::string::npos);
}

}  // namespace
}  // namespace eyeloop::app
