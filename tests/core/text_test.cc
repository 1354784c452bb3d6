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

}  // namespace
}  // namespace eyeloop
