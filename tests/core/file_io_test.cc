// core/file_io.h: reading refuses a folder and an input larger than the bound, by name.
#include "core/file_io.h"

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

class FileIoTest : public ::testing::Test {
 protected:
  void SetUp() override { folder_ = test::FreshTestFolder("eyeloop_file_io_test"); }
  void TearDown() override { std::filesystem::remove_all(folder_); }
  std::filesystem::path folder_;
};

TEST_F(FileIoTest, ReadFileTextRefusesAFolder) {
  EXPECT_THAT(InputErrorMessage([&] { ReadFileText(folder_.string()); }),
              HasSubstr(folder_.string() + ": cannot open file: it is a folder"));
  EXPECT_THAT(InputErrorMessage([&] { ReadFileText((folder_ / "none").string()); }),
              HasSubstr("none: cannot open file"));
}

TEST_F(FileIoTest, ReadFileTextRefusesMoreThanItsBound) {
  const std::string path = (folder_ / "text").string();
  std::ofstream(path) << std::string(100000, 'a');
  EXPECT_EQ(ReadFileText(path, 100000).size(), 100000u);  // control: exactly the bound
  EXPECT_THAT(InputErrorMessage([&] { ReadFileText(path, 99999); }),
              HasSubstr(path + ": larger than 99999 bytes"));
  EXPECT_THAT(InputErrorMessage([] { ReadFileText("/dev/zero", 1 << 20); }),
              HasSubstr("/dev/zero: larger than 1048576 bytes"));
}

}  // namespace
}  // namespace eyeloop
