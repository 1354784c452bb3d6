// Opening LCM for the commands that are LCM nodes (`eyeloop servo`, `eyeloop simrobot`), with
// a clear error when the URL cannot work or LCM cannot open it.
#pragma once

#include <lcm/lcm-cpp.hpp>

#include <memory>
#include <ostream>
#include <string>

namespace eyeloop::app {

/// The URL LCM opens for `url`: `url` itself, or when it is empty LCM's default, the
/// environment's $LCM_DEFAULT_URL, else udpm://239.255.76.67:7667?ttl=0 (LCM 1.3.1).
std::string EffectiveLcmUrl(const std::string& url);

/// An LCM instance on `url` (empty: EffectiveLcmUrl's default) for the node `command` ("servo",
/// "simrobot"), which must reach other processes.
/// @throws InputError "--lcm-url 'URL': ..." when the URL cannot be right: not
///         "provider://...", a provider LCM 1.3.1 does not have (udpm, mpudpm, tcpq, file,
///         memq), memq://, which delivers only within one process, or tcpq://HOST:PORT whose
///         hub does not accept a TCP connection within 0.5 s (LCM 1.3.1 aborts the process
///         then).
/// @return nullptr when LCM cannot open a well-formed URL, after writing to `err` one line
///         "eyeloop COMMAND: cannot open LCM 'URL': ..." with the likely cause (for udpm://, no
///         multicast route); LCM itself writes its own reason to standard error before it.
///         The command then exits with kExitFailure.
std::unique_ptr<lcm::LCM> OpenLcm(const std::string& command, const std::string& url,
                                  std::ostream& err);

}  // namespace eyeloop::app
