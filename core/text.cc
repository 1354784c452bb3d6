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

NumberStatus ParseInteger(std::string_view text, long long* value) {
  const bool plus = !text.empty() && text.front() == '+';
  if (plus) text.remove_prefix(1);
  const size_t digits_from = !plus && !text.empty() && text.front() == '-' ? 1 : 0;
  if (text.size() == digits_from) return NumberStatus::kNotANumber;
  for (size_t k = digits_from; k < text.size(); ++k) {
    if (text[k] < '0' || text[k] > '9') return NumberStatus::kNotANumber;
  }
  const std::from_chars_result result =
      std::from_chars(text.data(), text.data() + text.size(), *value);
  if (result.ec == std::errc::result_out_of_range) return NumberStatus::kOutOfRange;
  if (result.ec != std::errc() || result.ptr != text.data() + text.size()) {
    return NumberStatus::kNotANumber;
  }
  return NumberStatus::kOk;
}

std::string Quote(std::string_view text) {
  constexpr size_t kMaxLength = 120;
  if (text.size() <= kMaxLength) return "'" + Printable(text) + "'";
  return "'" + Printable(text.substr(0, kMaxLength)) + "...'";
}

namespace {

// The length of the well-formed UTF-8 sequence of 2 to 4 bytes at the start of `text`, or 0.
size_t Utf8SequenceLength(std::string_view text) {
  const auto byte = [&](size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char lead = byte(0);
  size_t length = 0;
  unsigned char second_min = 0x80, second_max = 0xBF;
  if (lead >= 0xC2 && lead <= 0xDF) {
    length = 2;
  } else if (lead >= 0xE0 && lead <= 0xEF) {
    length = 3;
    if (lead == 0xE0) second_min = 0xA0;  // no overlong form
    if (lead == 0xED) second_max = 0x9F;  // no UTF-16 surrogate
  } else if (lead >= 0xF0 && lead <= 0xF4) {
    length = 4;
    if (lead == 0xF0) second_min = 0x90;
    if (lead == 0xF4) second_max = 0x8F;  // at most U+10FFFF
  } else {
    return 0;
  }
  if (text.size() < length || byte(1) < second_min || byte(1) > second_max) return 0;
  for (size_t k = 2; k < length; ++k) {
    if (byte(k) < 0x80 || byte(k) > 0xBF) return 0;
  }
  return length;
}

}  // namespace

std::string Printable(std::string_view text) {
  std::string printable;
  printable.reserve(text.size());
  for (size_t k = 0; k < text.size();) {
    const unsigned char c = static_cast<unsigned char>(text[k]);
    if (c >= 0x20 && c < 0x7F) {
      printable += static_cast<char>(c);
      ++k;
      continue;
    }
    // Well-formed UTF-8 is kept, but for the invisible byte-order mark U+FEFF and the C1
    // control characters U+0080..U+009F.
    const size_t length = c >= 0x80 ? Utf8SequenceLength(text.substr(k)) : 0;
    const bool invisible = text.substr(k, length) == kUtf8ByteOrderMark ||
                           (length == 2 && c == 0xC2 && static_cast<unsigned char>(text[k + 1]) < 0xA0);
    if (length > 0 && !invisible) {
      printable.append(text.substr(k, length));
      k += length;
      continue;
    }
    static const char kHex[] = "0123456789ABCDEF";
    printable += "\\x";
    printable += kHex[c >> 4];
    printable += kHex[c & 0xF];
    ++k;
  }
  return printable;
}

std::vector<std::string_view> Split(std::string_view text, char separator) {
  std::vector<std::string_view> fields;
  size_t start = 0;
  while (true) {
    const size_t at = text.find(separator, start);
    if (at == std::string_view::npos) {
      fields.push_back(text.substr(start));
      return fields;
    }
    fields.push_back(text.substr(start, at - start));
    start = at + 1;
  }
}

std::string_view WithoutByteOrderMark(std::string_view text) {
  if (text.substr(0, kUtf8ByteOrderMark.size()) == kUtf8ByteOrderMark) {
    text.remove_prefix(kUtf8ByteOrderMark.size());
  }
  return text;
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
