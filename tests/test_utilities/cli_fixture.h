// A test fixture that runs build/bin/eyeloop in a fresh temporary folder and captures its exit
// code, standard output and standard error.
#pragma once

#include "test_utilities/test_folder.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

namespace eyeloop::test {

struct CommandResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

inline std::string ReadTextFile(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

/// Single-quotes `text` for the shell.
inline std::string ShellQuote(const std::string& text) {
  std::string quoted = "'";
  for (const char c : text) quoted += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

class CliFixture : public ::testing::Test {
 protected:
  void SetUp() override { directory_ = FreshTestFolder("eyeloop_cli_test"); }
  void TearDown() override { std::filesystem::remove_all(directory_); }

  std::string Path(const std::string& name) const { return (directory_ / name).string(); }

  /// Runs `eyeloop <command> <arguments...>`.
  CommandResult Run(const std::string& command, const std::vector<std::string>& arguments) const {
    std::string line = ShellQuote(std::string(EYELOOP_BINARY_DIR) + "/bin/eyeloop") + " " + command;
    for (const std::string& argument : arguments) line += " " + ShellQuote(argument);
    line += " >" + ShellQuote(Path("stdout.txt")) + " 2>" + ShellQuote(Path("stderr.txt"));
    const int status = std::system(line.c_str());
    CommandResult result;
    result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    result.out = ReadTextFile(Path("stdout.txt"));
    result.err = ReadTextFile(Path("stderr.txt"));
    return result;
  }

  std::filesystem::path directory_;
};

}  // namespace eyeloop::test
