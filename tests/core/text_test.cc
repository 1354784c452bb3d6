// core/text.h: numbers printed and parsed exactly, whatever the C locale, and the messages of
// ParseFiniteNumber.
#include "core/text.h"

#include "test_utilities/input_error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace eyeloop {
namespace {

using test::ThrowsInputErrorMentioning;

TEST(TextTest, RoundTripAndShortestNumbersReadBackExactly) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> exponent(-300.0, 300.0);
  for (int trial = 0; trial < 1000; ++trial) {
    const double value = std::pow(10.0, exponent(rng)) * (trial % 2 ? -1.0 : 1.0);
    for (const std::string& text : {RoundTripNumber(value), ShortestNumber(value)}) {
      double parsed = 0.0;
      ASSERT_EQ(ParseDouble(text, &parsed), NumberStatus::kOk) << text;
      EXPECT_EQ(parsed, value) << text;
    }
  }
  EXPECT_EQ(ShortestNumber(0.98), "0.98");
  EXPECT_EQ(RoundTripNumber(0.98), "0.97999999999999998");
  EXPECT_EQ(ShortNumber(1e-3), "0.001");
}

TEST(TextTest, ParseDoubleTakesTheWholeTextOrNothing) {
  double value = 0.0;
  EXPECT_EQ(ParseDouble("+1.5", &value), NumberStatus::kOk);
  EXPECT_EQ(value, 1.5);
  EXPECT_EQ(ParseDouble("-2e3", &value), NumberStatus::kOk);
  EXPECT_EQ(value, -2000.0);
  for (const char* bad : {"", "+", "++1", "+-1", "1.5x", " 1", "1 ", "0x10", "1,5", "abc"}) {
    EXPECT_EQ(ParseDouble(bad, &value), NumberStatus::kNotANumber) << "'" << bad << "'";
  }
  EXPECT_EQ(ParseDouble("1e999", &value), NumberStatus::kOutOfRange);
}

TEST(TextTest, ParseFiniteNumberNamesWhereAndWhat) {
  EXPECT_EQ(ParseFiniteNumber("0.25", "f.csv:3", "column x"), 0.25);
  EXPECT_TRUE(ThrowsInputErrorMentioning([] { ParseFiniteNumber("", "f.csv:3", "column x"); },
                                         "f.csv:3: column x is empty"));
  EXPECT_TRUE(ThrowsInputErrorMentioning([] { ParseFiniteNumber("5abc", "f.csv:3", "column x"); },
                                         "f.csv:3: column x: '5abc' is not a number"));
  EXPECT_TRUE(ThrowsInputErrorMentioning([] { ParseFiniteNumber("nan", "f.csv:3", "column x"); },
                                         "not finite"));
  EXPECT_TRUE(ThrowsInputErrorMentioning([] { ParseFiniteNumber("1e400", "f.csv:3", "x"); },
                                         "out of the range of a double"));
}

TEST(TextTest, TrimQuoteAndLineEnds) {
  EXPECT_EQ(Trim(" \t a b \r"), "a b");
  EXPECT_EQ(Quote("x"), "'x'");
  EXPECT_EQ(Quote(std::string(200, 'y')), "'" + std::string(120, 'y') + "...'");
  std::string line = "a,b\r";
  StripCarriageReturn(line);
  EXPECT_EQ(line, "a,b");
  EXPECT_EQ(FileAndLine("poses.csv", 14), "poses.csv:14");
}

TEST(TextTest, ParseIntegerTakesDecimalDigitsOnlyAndNeverWraps) {
  long long value = 0;
  EXPECT_EQ(ParseInteger("4294967296", &value), NumberStatus::kOk);
  EXPECT_EQ(value, 4294967296LL);
  EXPECT_EQ(ParseInteger("-12", &value), NumberStatus::kOk);
  EXPECT_EQ(value, -12);
  EXPECT_EQ(ParseInteger("+7", &value), NumberStatus::kOk);
  EXPECT_EQ(value, 7);
  for (const char* bad : {"", "+", "-", "+-1", "0x10", "1e3", "1.0", " 1", "1 ", "5abc", "1,"}) {
    EXPECT_EQ(ParseInteger(bad, &value), NumberStatus::kNotANumber) << "'" << bad << "'";
  }
  EXPECT_EQ(ParseInteger("99999999999999999999", &value), NumberStatus::kOutOfRange);
  EXPECT_EQ(ParseInteger("-99999999999999999999", &value), NumberStatus::kOutOfRange);
}

TEST(TextTest, PrintableEscapesWhatATerminalWouldHideOrCut) {
  EXPECT_EQ(Printable(std::string("a\0b", 3)), "a\\x00b");
  EXPECT_EQ(Printable("tab\there\n"), "tab\\x09here\\x0A");
  EXPECT_EQ(Printable("caf\xC3\xA9"), "caf\xC3\xA9");  // control: UTF-8 is kept
  EXPECT_EQ(Printable("x\xFFy"), "x\\xFFy");          // a stray byte
  EXPECT_EQ(Printable("\xC3"), "\\xC3");              // a cut sequence
  EXPECT_EQ(Printable("\xEF\xBB\xBFid"), "\\xEF\\xBB\\xBFid");  // the invisible BOM
  EXPECT_EQ(Quote(std::string("a\0b", 3)), "'a\\x00b'");
}

TEST(TextTest, SplitKeepsEmptyFields) {
  EXPECT_EQ(Split("1,2,", ','), (std::vector<std::string_view>{"1", "2", ""}));
  EXPECT_EQ(Split("", ','), (std::vector<std::string_view>{""}));
  EXPECT_EQ(Split("a;b", ';'), (std::vector<std::string_view>{"a", "b"}));
}

TEST(TextTest, WithoutByteOrderMarkRemovesOneAtTheStart) {
  EXPECT_EQ(WithoutByteOrderMark("\xEF\xBB\xBFx"), "x");
  EXPECT_EQ(WithoutByteOrderMark("x\xEF\xBB\xBF"), "x\xEF\xBB\xBF");
  EXPECT_EQ(WithoutByteOrderMark("\xEF\xBB"), "\xEF\xBB");
}

}  // namespace
}  // namespace eyeloop
