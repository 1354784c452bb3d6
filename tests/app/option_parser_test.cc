// app/option_parser.h: an option's value is never taken from the next option, and numbers are
// read whole, in range, never wrapped around.
#include "app/option_parser.h"

#include "test_utilities/input_error.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

namespace eyeloop::app {
namespace {

using test::InputErrorMessage;
using ::testing::HasSubstr;

struct ParsedOptions {
  std::optional<int> stop;
  std::string json, offset, err;
  bool keep_outliers = false;
};

ParsedOptions ParseCalibrateLike(const Arguments& arguments) {
  ParsedOptions parsed;
  OptionParser parser("calibrate [options]", "a test");
  parser.AddOption("json", "FILE", "write JSON", &parsed.json);
  parser.AddOption("time-offset", "S", "an offset", &parsed.offset);
  parser.AddFlag("keep-outliers", "keep them", &parsed.keep_outliers);
  std::ostringstream out, err;
  parsed.stop = parser.Parse(arguments, out, err);
  parsed.err = err.str();
  return parsed;
}

TEST(OptionParserTest, AValueIsNeverTakenFromTheNextOption) {
  const ParsedOptions swallowed = ParseCalibrateLike({"--json", "--keep-outliers"});
  EXPECT_EQ(swallowed.stop, kExitBadInput);
  EXPECT_THAT(swallowed.err, HasSubstr("--json needs a value FILE, found the option "
                                       "'--keep-outliers' (write --json=VALUE"));
  EXPECT_TRUE(swallowed.json.empty());
  EXPECT_EQ(ParseCalibrateLike({"--json", "-h"}).stop, kExitBadInput);
  EXPECT_EQ(ParseCalibrateLike({"--json"}).stop, kExitBadInput);
  EXPECT_EQ(ParseCalibrateLike({"--json", ""}).stop, kExitBadInput);
  EXPECT_EQ(ParseCalibrateLike({"--json="}).stop, kExitBadInput);
  // Controls: a separate value, a negative number, and a value given with '='.
  const ParsedOptions good = ParseCalibrateLike({"--json", "out.json", "--keep-outliers"});
  EXPECT_EQ(good.stop, std::nullopt);
  EXPECT_EQ(good.json, "out.json");
  EXPECT_TRUE(good.keep_outliers);
  EXPECT_EQ(ParseCalibrateLike({"--time-offset", "-0.25"}).offset, "-0.25");
  EXPECT_EQ(ParseCalibrateLike({"--time-offset", "-.5"}).offset, "-.5");
  EXPECT_EQ(ParseCalibrateLike({"--json=--odd-name"}).json, "--odd-name");
}

TEST(OptionParserTest, ARepeatedOptionKeepsEveryValueInOrder) {
  std::vector<std::string> exports;
  std::string json;
  OptionParser parser("calibrate [options]", "a test");
  parser.AddRepeatedOption("export", "FORMAT[=FILE]", "an export", &exports);
  parser.AddOption("json", "FILE", "write JSON", &json);
  std::ostringstream out, err;
  EXPECT_EQ(
      parser.Parse({"--export", "urdf", "--json", "a.json", "--export=matrix=m.txt"}, out, err),
      std::nullopt);
  EXPECT_EQ(exports, (std::vector<std::string>{"urdf", "matrix=m.txt"}));
  EXPECT_EQ(parser.Parse({"--export"}, out, err), kExitBadInput);
  EXPECT_THAT(parser.Help(), HasSubstr("--export FORMAT[=FILE]"));
}

TEST(OptionParserTest, UnknownArgumentsAreShownEscaped) {
  const ParsedOptions parsed = ParseCalibrateLike({std::string("a\x01z")});
  EXPECT_EQ(parsed.stop, kExitBadInput);
  EXPECT_THAT(parsed.err, HasSubstr("unexpected argument 'a\\x01z'"));
}

TEST(OptionParserTest, NumbersAreReadWhole) {
  EXPECT_EQ(ParseNumber("gain", "-1.5e-3"), -1.5e-3);  // control
  for (const char* bad : {"0x10", "5abc", " 5", "5 ", "", "inf", "nan", "1e400", "1,"}) {
    EXPECT_THAT(InputErrorMessage([&] { ParseNumber("gain", bad); }),
                HasSubstr("--gain: '" + std::string(bad) + "' is not a finite number"));
  }
}

TEST(OptionParserTest, IntegersAreCheckedAgainstTheirRangeNeverWrapped) {
  EXPECT_EQ(ParseInteger("subsets", "30", 2, 100000), 30);  // control
  EXPECT_THAT(InputErrorMessage([] { ParseInteger("tag-id", "4294967296", 0, 586); }),
              HasSubstr("--tag-id: '4294967296' is outside 0..586"));
  EXPECT_THAT(InputErrorMessage([] { ParseInteger("seed", "99999999999999999999", 0, 5); }),
              HasSubstr("is outside 0..5"));
  EXPECT_THAT(InputErrorMessage([] { ParseInteger("subsets", "1", 2, 100000); }),
              HasSubstr("--subsets: '1' is outside 2..100000"));
  EXPECT_THAT(InputErrorMessage([] { ParseInteger("samples", "-1", 1, 256); }),
              HasSubstr("is outside 1..256"));
  for (const char* bad : {"0x10", "1e3", "2.0", "+-1", "7 "}) {
    EXPECT_THAT(InputErrorMessage([&] { ParseInteger("n", bad, 0, 1000); }),
                HasSubstr("is not an integer"))
        << bad;
  }
}

TEST(OptionParserTest, NumberInRangeNamesTheRange) {
  EXPECT_EQ(ParseNumberInRange("latency", "0.5", 0.0, 1.0, "s"), 0.5);  // control
  EXPECT_THAT(InputErrorMessage([] { ParseNumberInRange("latency", "1e300", 0.0, 1.0, "s"); }),
              HasSubstr("--latency: '1e300' is outside [0, 1] s"));
}

TEST(OptionParserTest, ListsRefuseEmptyItemsAndTrailingCommas) {
  EXPECT_EQ(ParseNumberList("noise", "0.5,-1", 2), (std::vector<double>{0.5, -1.0}));  // control
  EXPECT_THAT(InputErrorMessage([] { ParseNumberList("intrinsics", "600,600,320,240,", 4); }),
              HasSubstr("--intrinsics: expected 4 comma-separated numbers, got "
                        "'600,600,320,240,'"));
  EXPECT_THAT(InputErrorMessage([] { ParseNumberList("noise", "1,,2", 3); }),
              HasSubstr("--noise: '' is not a finite number"));
  EXPECT_THAT(InputErrorMessage([] { ParseNumberList("noise", "0x1,2", 2); }),
              HasSubstr("--noise: '0x1' is not a finite number"));
}

}  // namespace
}  // namespace eyeloop::app
