#include "core/text.h"

#include "core/input_error.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <system_error>

namespace eyeloop {

std::string ShortNumber(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", value);
  return buffer;
}

std::string RoundTripNumber(double value) {
  char buffer[32];
  const std::to_chars_result result =
      std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::general, 17);
  return std::string(buffer, result.ptr);
}

std::string ShortestNumber(double value) {
  char buffer[32];
  const std::to_chars_result result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

NumberStatus ParseDouble(std::string_view text, double* value) {
  if (!text.empty() && text.front() == '+') {
    text.remove_prefix(1);
    if (!text.empty() && (text.front() == '+' || text.front() == '-')) {
      return NumberStatus::kNotANumber;
    }
  }
  if (text.empty()) return NumberStatus::kNotANumber;
  const char* end = text.data() + text.size();
  const std::from_chars_result result = std::from_chars(text.data(), end, *value);
  if (result.ec == std::errc::result_out_of_range && result.ptr == end) {
    return NumberStatus::kOutOfRange;
  }
  if (result.ec != std::errc() || result.ptr != end) return NumberStatus::kNotANumber;
  return NumberStatus::kOk;
}

std::string Quote(std::string_view text) {
  constexpr size_t kMaxLength = 120;
  if (text.size() <= kMaxLength) return "'" + std::string(text) + "'";
  return "'" + std::string(text.substr(0, kMaxLength)) + "...'";
}

std::string_view Trim(std::string_view text) {
  const auto is_blank = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
  while (!text.empty() && is_blank(text.front())) text.remove_prefix(1);
  while (!text.empty() && is_blank(text.back())) text.remove_suffix(1);
  return text;
}

double ParseFiniteNumber(std::string_view text, const std::string& where, const std::string& what) {
  const auto fail = [](const std::string& message) { throw InputError(message); };
  double value = 0.0;
  if (text.empty()) fail(where + ": " + what + " is empty");
  switch (ParseDouble(text, &value)) {
    case NumberStatus::kNotANumber:
      fail(where + ": " + what + ": " + Quote(text) + " is not a number");
      break;
    case NumberStatus::kOutOfRange:
      fail(where + ": " + what + ": " + Quote(text) + " is out of the range of a double");
      break;
    case NumberStatus::kOk:
      break;
  }
  if (!std::isfinite(value)) fail(where + ": " + what + " is " + Quote(text) + ", not finite");
  return value;
}

void StripCarriageReturn(std::string& line) {
  if (!line.empty() && line.back() == '\r') line.pop_back();
}

std::string FileAndLine(const std::string& path, int line) {
  return path + ":" + std::to_string(line);
}

}  // namespace eyeloop
