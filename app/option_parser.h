// A small command-line parser for eyeloop's subcommands: --name VALUE, --name=VALUE, flags,
// positionals, and a generated --help.
#pragma once

#include "app/command.h"

#include <functional>
#include <optional>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

namespace eyeloop::app {

class OptionParser {
 public:
  /// `usage` is the line after "usage: eyeloop "; `description` a paragraph for --help.
  OptionParser(std::string usage, std::string description);

  /// A boolean switch; present means true.
  void AddFlag(const std::string& name, const std::string& help, bool* value);
  /// An option taking one value; `*value` keeps its default when the option is absent.
  void AddOption(const std::string& name, const std::string& metavar, const std::string& help,
                 std::string* value);
  /// An option that may be given several times, each value appended to `*values` in order.
  void AddRepeatedOption(const std::string& name, const std::string& metavar,
                         const std::string& help, std::vector<std::string>* values);
  /// Positional arguments, at least `min_count` of them.
  void AddPositionals(const std::string& metavar, const std::string& help,
                      std::vector<std::string>* values, size_t min_count);

  /// Parses `arguments`. Returns an exit code when the command must stop now (after --help:
  /// kExitOk, with the help on `out`; on a usage error: kExitBadInput, with the message on
  /// `err`), or nothing when the command should run.
  std::optional<int> Parse(const Arguments& arguments, std::ostream& out, std::ostream& err) const;

  std::string Help() const;

 private:
  struct Option {
    std::string name;
    std::string metavar;  // empty for a flag
    std::string help;
    bool* flag = nullptr;
    std::string* value = nullptr;
    std::vector<std::string>* values = nullptr;  // a repeated option
  };
  std::string usage_;
  std::string description_;
  std::vector<Option> options_;
  std::string positional_metavar_;
  std::string positional_help_;
  std::vector<std::string>* positionals_ = nullptr;
  size_t min_positionals_ = 0;
};

// The values of options, parsed strictly: the whole text ("5abc", " 5", "0x10" and "1,2," are
// refused), within a stated range, never wrapped around. Every message starts "--<name>: ".

/// The finite number given to option `name`.
/// @throws InputError "--<name>: '<text>' is not a finite number".
double ParseNumber(const std::string& name, const std::string& text);

/// The number given to option `name`, in [minimum, maximum]; `unit` (e.g. "seconds") follows
/// the range in the message.
/// @throws InputError as ParseNumber, or "--<name>: <value> is outside [<minimum>, <maximum>]
///         <unit>".
double ParseNumberInRange(const std::string& name, const std::string& text, double minimum,
                          double maximum, const std::string& unit = "");

/// The integer given to option `name`, in minimum..maximum; `meaning` (e.g. "AprilTag 36h11
/// ids") follows the range in the message.
/// @throws InputError "--<name>: '<text>' is not an integer" or "--<name>: '<text>' is outside
///         <minimum>..<maximum> <meaning>" (also when it does not fit a long long).
long long ParseInteger(const std::string& name, const std::string& text, long long minimum,
                       long long maximum, const std::string& meaning = "");

/// "AxB" (or "AXB") as two integers in 1..`maximum` for option `name`; `form` (e.g. "WIDTHxHEIGHT,
/// e.g. 640x480") names what is expected in the message.
/// @throws InputError "--<name>: expected <form>, got '<text>'" or "...: each at most <maximum>".
std::pair<int, int> ParseIntegerPair(const std::string& name, const std::string& text,
                                     const std::string& form, int maximum);

/// "a,b,c" as exactly `count` finite numbers for option `name` (an empty item, as in "1,2," or
/// "1,,2", is refused).
/// @throws InputError as ParseNumber, or "--<name>: expected <count> comma-separated numbers,
///         got '<text>'".
std::vector<double> ParseNumberList(const std::string& name, const std::string& text, size_t count);

}  // namespace eyeloop::app
