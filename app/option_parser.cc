#include "app/option_parser.h"

#include "core/input_error.h"
#include "core/text.h"

#include <cmath>
#include <sstream>
#include <string_view>

namespace eyeloop::app {

namespace {

// An argument that is an option, not a value: "--name", "-h", but not "-0.5" or "-1,2" (a
// negative number or list, which the option's own parser accepts or refuses) nor "-".
bool LooksLikeOption(const std::string& argument) {
  if (argument.size() < 2 || argument[0] != '-') return false;
  const char next = argument[1];
  return !((next >= '0' && next <= '9') || next == '.');
}

}  // namespace

OptionParser::OptionParser(std::string usage, std::string description)
    : usage_(std::move(usage)), description_(std::move(description)) {}

void OptionParser::AddFlag(const std::string& name, const std::string& help, bool* value) {
  options_.push_back({name, "", help, value, nullptr});
}

void OptionParser::AddOption(const std::string& name, const std::string& metavar,
                             const std::string& help, std::string* value) {
  options_.push_back({name, metavar, help, nullptr, value});
}

void OptionParser::AddRepeatedOption(const std::string& name, const std::string& metavar,
                                     const std::string& help, std::vector<std::string>* values) {
  options_.push_back({name, metavar, help, nullptr, nullptr, values});
}

void OptionParser::AddPositionals(const std::string& metavar, const std::string& help,
                                  std::vector<std::string>* values, size_t min_count) {
  positional_metavar_ = metavar;
  positional_help_ = help;
  positionals_ = values;
  min_positionals_ = min_count;
}

std::string OptionParser::Help() const {
  std::ostringstream help;
  help << "usage: eyeloop " << usage_ << "\n\n" << description_ << "\n";
  if (positionals_ != nullptr) {
    help << "\narguments:\n  " << positional_metavar_ << "\n      " << positional_help_ << "\n";
  }
  help << "\noptions:\n";
  for (const Option& option : options_) {
    help << "  --" << option.name;
    if (!option.metavar.empty()) help << " " << option.metavar;
    help << "\n      " << option.help;
    // The value's default, unless the help states it already.
    if (option.value != nullptr && !option.value->empty() &&
        option.help.find("(default") == std::string::npos) {
      help << " (default: " << *option.value << ")";
    }
    help << "\n";
  }
  help << "  --help\n      show this help and exit\n";
  return help.str();
}

std::optional<int> OptionParser::Parse(const Arguments& arguments, std::ostream& out,
                                       std::ostream& err) const {
  const auto usage_error = [&](const std::string& message) {
    err << "eyeloop " << usage_.substr(0, usage_.find(' ')) << ": " << message
        << "\n(see --help)\n";
    return std::optional<int>(kExitBadInput);
  };
  for (size_t i = 0; i < arguments.size(); ++i) {
    const std::string& argument = arguments[i];
    if (argument == "--help" || argument == "-h") {
      out << Help();
      return kExitOk;
    }
    if (argument.rfind("--", 0) != 0 || argument == "--") {
      if (positionals_ == nullptr) return usage_error("unexpected argument " + Quote(argument));
      positionals_->push_back(argument);
      continue;
    }
    std::string name = argument.substr(2);
    std::optional<std::string> inline_value;
    if (const size_t equals = name.find('='); equals != std::string::npos) {
      inline_value = name.substr(equals + 1);
      name = name.substr(0, equals);
    }
    const Option* match = nullptr;
    for (const Option& option : options_) {
      if (option.name == name) match = &option;
    }
    if (match == nullptr) return usage_error("unknown option --" + Printable(name));
    if (match->flag != nullptr) {
      if (inline_value) return usage_error("--" + name + " takes no value");
      *match->flag = true;
      continue;
    }
    const auto take = [match](const std::string& value) {
      if (match->values != nullptr) {
        match->values->push_back(value);
      } else {
        *match->value = value;
      }
    };
    if (inline_value) {
      if (inline_value->empty()) return usage_error("--" + name + "=: the value is empty");
      take(*inline_value);
    } else if (i + 1 < arguments.size() && !LooksLikeOption(arguments[i + 1])) {
      if (arguments[i + 1].empty()) return usage_error("--" + name + ": the value is empty");
      take(arguments[++i]);
    } else {
      return usage_error(
          "--" + name + " needs a value " + match->metavar +
          (i + 1 < arguments.size()
               ? ", found the option " + Quote(arguments[i + 1]) + " (write --" + name +
                     "=VALUE for a value that starts with '-')"
               : std::string()));
    }
  }
  if (positionals_ != nullptr && positionals_->size() < min_positionals_) {
    return usage_error("expected at least " + std::to_string(min_positionals_) + " " +
                       positional_metavar_ + " argument(s)");
  }
  return std::nullopt;
}

double ParseNumber(const std::string& name, const std::string& text) {
  double value = 0.0;
  if (ParseDouble(text, &value) != NumberStatus::kOk || !std::isfinite(value)) {
    throw InputError("--" + name + ": " + Quote(text) + " is not a finite number");
  }
  return value;
}

std::pair<int, int> ParseIntegerPair(const std::string& name, const std::string& text,
                                     const std::string& form, int maximum) {
  const size_t x = text.find_first_of("xX");
  const auto bad = [&] {
    return InputError("--" + name + ": expected " + form + ", got " + Quote(text));
  };
  if (x == std::string::npos) throw bad();
  long long first = 0, second = 0;
  if (eyeloop::ParseInteger(text.substr(0, x), &first) != NumberStatus::kOk ||
      eyeloop::ParseInteger(text.substr(x + 1), &second) != NumberStatus::kOk || first <= 0 ||
      second <= 0) {
    throw bad();
  }
  if (first > maximum || second > maximum) {
    throw InputError("--" + name + ": " + Quote(text) + ": each at most " +
                     std::to_string(maximum));
  }
  return {static_cast<int>(first), static_cast<int>(second)};
}

double ParseNumberInRange(const std::string& name, const std::string& text, double minimum,
                          double maximum, const std::string& unit) {
  const double value = ParseNumber(name, text);
  if (!(value >= minimum && value <= maximum)) {
    throw InputError("--" + name + ": " + Quote(text) + " is outside [" + ShortNumber(minimum) +
                     ", " + ShortNumber(maximum) + "]" + (unit.empty() ? "" : " " + unit));
  }
  return value;
}

long long ParseInteger(const std::string& name, const std::string& text, long long minimum,
                       long long maximum, const std::string& meaning) {
  long long value = 0;
  const NumberStatus status = eyeloop::ParseInteger(text, &value);
  if (status == NumberStatus::kNotANumber) {
    throw InputError("--" + name + ": " + Quote(text) + " is not an integer");
  }
  if (status == NumberStatus::kOutOfRange || value < minimum || value > maximum) {
    throw InputError("--" + name + ": " + Quote(text) + " is outside " + std::to_string(minimum) +
                     ".." + std::to_string(maximum) + (meaning.empty() ? "" : " " + meaning));
  }
  return value;
}

std::vector<double> ParseNumberList(const std::string& name, const std::string& text,
                                    size_t count) {
  const std::vector<std::string_view> items = Split(text, ',');
  if (items.size() != count) {
    throw InputError("--" + name + ": expected " + std::to_string(count) +
                     " comma-separated numbers, got " + Quote(text));
  }
  std::vector<double> values;
  for (std::string_view item : items) values.push_back(ParseNumber(name, std::string(item)));
  return values;
}

}  // namespace eyeloop::app
