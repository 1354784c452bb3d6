// Running processes that talk LCM over udpm:// inside a private network namespace, so that no
// multicast packet can leave the machine (CONVENTIONS.md, "LCM on these machines").
#pragma once

#include "test_utilities/cli_fixture.h"

#include <cstdlib>
#include <optional>
#include <string>

#include <sys/wait.h>

namespace eyeloop::test {

/// The shell commands that make a fresh network namespace usable for udpm://: loopback up and
/// the multicast range routed to it.
inline constexpr char kPrivateNetworkSetup[] =
    "ip link set lo up && ip route add 224.0.0.0/4 dev lo";

/// An LCM URL for processes in one private network namespace: multicast that does not leave
/// the host (ttl=0), with a receive buffer large enough for a 640x480 image stream.
inline constexpr char kPrivateLcmUrl[] = "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304";

/// How to make a private network namespace here: `unshare -n` (root), else `unshare -r -n`
/// (an unprivileged user namespace mapped to root), else why neither works.
struct PrivateNetwork {
  std::string unshare;             ///< the command prefix that works; empty when none does
  std::string unavailable_reason;  ///< why none works; empty when one does
  bool available() const { return !unshare.empty(); }
};

/// Tries `unshare -n`, then `unshare -r -n`, each running kPrivateNetworkSetup.
inline PrivateNetwork ProbePrivateNetwork() {
  for (const char* unshare : {"unshare -n", "unshare -r -n"}) {
    const std::string probe =
        std::string(unshare) + " sh -c " + ShellQuote(kPrivateNetworkSetup) + " >/dev/null 2>&1";
    const int status = std::system(probe.c_str());
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return {unshare, ""};
  }
  return {"", std::string("network namespaces are not permitted here (`unshare -n` and `unshare "
                          "-r -n` with `") +
                  kPrivateNetworkSetup +
                  "` failed): the multi-process LCM tests need one to keep udpm:// multicast "
                  "off the host's network"};
}

/// Runs the bash script at `script_path` in a new network namespace made by `network`, after
/// kPrivateNetworkSetup, its standard output and error to `output_path`. Returns the script's
/// exit code, or -1 when it did not exit normally.
inline int RunInPrivateNetwork(const PrivateNetwork& network, const std::string& script_path,
                               const std::string& output_path) {
  const std::string command =
      network.unshare + " bash -c " +
      ShellQuote(std::string(kPrivateNetworkSetup) + " && . " + ShellQuote(script_path)) + " >" +
      ShellQuote(output_path) + " 2>&1";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace eyeloop::test
