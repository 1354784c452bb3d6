// A fresh folder for the running test: under the system's temporary folder, named after the
// process and the test, so that tests run in parallel (ctest -j) never share one.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>

#include <unistd.h>

namespace eyeloop::test {

/// <temp>/<prefix>_<pid>_<suite>_<test>, emptied and created; a parameterized test's '/' is
/// replaced ("Name/0": one folder, not a folder in a folder).
inline std::filesystem::path FreshTestFolder(const std::string& prefix) {
  const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = std::string(info->test_suite_name()) + "_" + info->name();
  std::replace(name.begin(), name.end(), '/', '_');
  const std::filesystem::path folder = std::filesystem::temp_directory_path() /
                                       (prefix + "_" + std::to_string(::getpid()) + "_" + name);
  std::filesystem::remove_all(folder);
  std::filesystem::create_directories(folder);
  return folder;
}

}  // namespace eyeloop::test
