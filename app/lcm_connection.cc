#include "app/lcm_connection.h"

#include "core/input_error.h"

#include <algorithm>
#include <array>
#include <cstdlib>

namespace eyeloop::app {
namespace {

// LCM 1.3.1's providers (lcm.c); an unknown one would only make LCM print "provider not found".
constexpr std::array<const char*, 5> kProviders = {"udpm", "mpudpm", "tcpq", "file", "memq"};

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
