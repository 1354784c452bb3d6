// core/json_file.h: one document and nothing after it, nesting bounded, messages that name the
// file and the position, and reports written as valid UTF-8.
#include "core/json_file.h"

#include "test_utilities/input_error.h"
#include "test_utilities/test_folder.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace eyeloop {
namespace {

using test::InputErrorMessage;
using ::testing::HasSubstr;
using ::testing::Not;

std::string Nested(int depth) { return std::string(depth, '[') + "1" + std::string(depth, ']'); }

TEST(JsonFileTest, TrailingGarbageIsRefusedWithItsPosition) {
  EXPECT_EQ(ParseJsonText("{\"a\": 1}\n  \n", "f.json")["a"], 1);  // control: white space
  EXPECT_THAT(InputErrorMessage([] { ParseJsonText("{\"a\": 1}\n x", "f.json"); }),
              HasSubstr("f.json: not valid JSON at line 2, column 2: syntax error"));
  EXPECT_THAT(InputErrorMessage([] { ParseJsonText("[1, 2] [3]", "f.json"); }),
              HasSubstr("f.json: not valid JSON at line 1, column 8"));
}

TEST(JsonFileTest, DeepNestingIsRefusedBeforeAnythingRecursesIntoIt) {
  EXPECT_EQ(ParseJsonText(Nested(kMaxJsonDepth), "f.json").dump().size(),
            2u * kMaxJsonDepth + 1);  // control: the deepest allowed
  EXPECT_THAT(InputErrorMessage([] { ParseJsonText(Nested(kMaxJsonDepth + 1), "f.json"); }),
              HasSubstr("f.json: line 1, column 65: JSON nested deeper than 64 arrays and "
                        "objects"));
  EXPECT_THAT(InputErrorMessage([] { ParseJsonText(Nested(100000), "f.json"); }),
              HasSubstr("nested deeper than 64"));
  // Brackets inside strings do not count.
  EXPECT_EQ(ParseJsonText("[\"" + std::string(1000, '[') + "\\\"\"]", "f.json").size(), 1u);
}

TEST(JsonFileTest, ByteOrderMarkIsSkippedAndBadBytesAreEscaped) {
  EXPECT_EQ(ParseJsonText("\xEF\xBB\xBF[7]", "f.json")[0], 7);
  const std::string message =
      InputErrorMessage([] { ParseJsonText(std::string("[\"a\0b\"]", 7), "f.json"); });
  EXPECT_THAT(message, HasSubstr("f.json: not valid JSON at line 1, column 4"));
  EXPECT_EQ(message.find('\0'), std::string::npos);
  // A long token in nlohmann's "last read" is cut.
  const std::string long_message =
      InputErrorMessage([] { ParseJsonText("[\"" + std::string(100000, 'x') + "\x01\"]", "f"); });
  EXPECT_LT(long_message.size(), 300u);
}

TEST(JsonFileTest, NumberBeyondADoubleIsRefused) {
  EXPECT_THAT(InputErrorMessage([] { ParseJsonText("[1e400]", "f.json"); }),
              HasSubstr("f.json: not valid JSON"));
  EXPECT_EQ(ParseJsonText("[1e300]", "f.json")[0], 1e300);  // control
}

TEST(JsonFileTest, ReadJsonFileNamesTheFileAndRefusesAFolder) {
  const std::filesystem::path folder = test::FreshTestFolder("eyeloop_json_file_test");
  const std::string path = (folder / "doc.json").string();
  std::ofstream(path) << "{\"k\": [1, 2]}";
  EXPECT_EQ(ReadJsonFile(path)["k"][1], 2);  // control
  EXPECT_THAT(InputErrorMessage([&] { ReadJsonFile(folder.string()); }),
              HasSubstr(folder.string() + ": cannot open file: it is a folder"));
  std::ofstream(path) << "{\"k\": [1, 2]} x";
  EXPECT_THAT(InputErrorMessage([&] { ReadJsonFile(path); }),
              HasSubstr(path + ": not valid JSON at line 1, column 15"));
  std::filesystem::remove_all(folder);
}

TEST(JsonFileTest, ReportsReplaceInvalidUtf8InsteadOfThrowing) {
  const nlohmann::ordered_json report = {{"file", "images/caf\xE9.png"}};
  EXPECT_THROW((void)report.dump(2), nlohmann::json::type_error);  // control: dump's default
  const std::string text = JsonFileText(report);
  EXPECT_THAT(text, HasSubstr("\"images/caf\xEF\xBF\xBD.png\""));  // U+FFFD
  EXPECT_EQ(text.back(), '\n');
  EXPECT_EQ(ParseJsonText(text, "report.json")["file"], "images/caf\xEF\xBF\xBD.png");
}

TEST(JsonFileTest, ExcerptIsShortAndPrintable) {
  EXPECT_EQ(JsonExcerpt(nlohmann::json("x")), "\"x\"");
  const std::string excerpt = JsonExcerpt(nlohmann::json(std::string(10000, 'y')));
  EXPECT_EQ(excerpt.size(), 63u);
  EXPECT_THAT(excerpt, Not(HasSubstr("yyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyyy")));
}

}  // namespace
}  // namespace eyeloop
