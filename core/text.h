// Numbers and text in files and messages: the three printed forms of a number, a strict parser,
// and the small text helpers every reader uses. Independent of the
// C locale (std::to_chars / std::from_chars), so a locale's decimal comma can change nothing.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace eyeloop {

/// For messages: printf's %g (6 significant digits), e.g. "0.001", "1e+06".
std::string ShortNumber(double value);
/// For files: 17 significant digits, so every double reads back exactly.
std::string RoundTripNumber(double value);
/// The shortest text that reads back to the same double (0.98, not 0.97999999999999998).
std::string ShortestNumber(double value);

enum class NumberStatus { kOk, kNotANumber, kOutOfRange };

/// The whole of `text` as a double: no leading or trailing characters (spaces included), a
/// leading '+' accepted. NaN and Inf parse (callers reject them with their own message).
NumberStatus ParseDouble(std::string_view text, double* value);

/// The whole of `text` as a decimal integer: an optional '+' or '-', then digits only (no spaces,
/// no "0x", no exponent). kOutOfRange when it does not fit a long long.
NumberStatus ParseInteger(std::string_view text, long long* value);

/// `text` as a finite double, or throws InputError "<where>: <what> is empty", "<where>: <what>:
/// '<text>' is not a number", "... is out of the range of a double" or "<where>: <what> is
/// '<text>', not finite".
double ParseFiniteNumber(std::string_view text, const std::string& where, const std::string& what);

/// A piece of the user's input for a message: quoted, cut to 120 bytes, made Printable.
std::string Quote(std::string_view text);

/// `text` safe to print in a message: printable ASCII and well-formed UTF-8 sequences are kept,
/// every other byte (NUL, control characters, a stray byte >= 0x80, the bytes of an invisible
/// byte-order mark U+FEFF or C1 control character) becomes "\xNN".
std::string Printable(std::string_view text);

/// `text` cut at every `separator`: n separators give n + 1 fields, empty ones included, so
/// "1,2," is three fields, the last one empty.
std::vector<std::string_view> Split(std::string_view text, char separator);

/// The UTF-8 byte-order mark (EF BB BF), which some editors put at the start of a text file.
inline constexpr std::string_view kUtf8ByteOrderMark = "\xEF\xBB\xBF";

/// `text` without one leading UTF-8 byte-order mark; readers accept one at the start of a file.
std::string_view WithoutByteOrderMark(std::string_view text);

/// `text` without leading and trailing spaces, tabs and carriage returns.
std::string_view Trim(std::string_view text);

/// Removes one trailing '\r' (a Windows line end read by std::getline).
void StripCarriageReturn(std::string& line);

/// "<path>:<line>", the prefix of a message about one line of a file (1-based).
std::string FileAndLine(const std::string& path, int line);

}  // namespace eyeloop
