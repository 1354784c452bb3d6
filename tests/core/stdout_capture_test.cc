// core/stdout_capture.h: what third-party code prints, through std::cout or printf, is caught
// and not shown; standard output is back as it was afterwards.
#include "core/stdout_capture.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <sstream>
#include <string>

namespace eyeloop {
namespace {

// Everything written to standard output while `action` runs, read through a pipe that stands
// in for the terminal.
template <typename Action>
std::string PrintedToTerminal(Action action) {
  int pipe_fds[2];
  EXPECT_EQ(::pipe(pipe_fds), 0);
  std::cout.flush();
  std::fflush(stdout);
  const int saved = ::dup(STDOUT_FILENO);
  ::dup2(pipe_fds[1], STDOUT_FILENO);
  ::close(pipe_fds[1]);
  action();
  std::cout.flush();
  std::fflush(stdout);
  ::dup2(saved, STDOUT_FILENO);
  ::close(saved);
  std::string text;
  char buffer[256];
  for (ssize_t n; (n = ::read(pipe_fds[0], buffer, sizeof buffer)) > 0;) text.append(buffer, n);
  ::close(pipe_fds[0]);
  return text;
}

TEST(StandardOutputCaptureTest, CatchesStreamsAndStdioAndRestoresTheTerminal) {
  std::string captured;
  const std::string terminal = PrintedToTerminal([&] {
    std::cout << "before\n";
    {
      const StandardOutputCapture capture;
      std::cout << "from cout " << 42 << "\n";
      std::printf("from printf %d\n", 7);
      captured = capture.Text();
    }
    std::cout << "after\n";
  });
  EXPECT_EQ(captured, "from cout 42\nfrom printf 7\n");
  // The control: what is printed outside the capture reaches the terminal, in order.
  EXPECT_EQ(terminal, "before\nafter\n");
}

TEST(StandardOutputCaptureTest, SuccessiveCapturesSeeOnlyTheirOwnText) {
  std::string first, second;
  PrintedToTerminal([&] {
    {
      const StandardOutputCapture capture;
      std::cout << "one";
      first = capture.Text();
    }
    {
      const StandardOutputCapture capture;
      std::cout << "two";
      second = capture.Text();
    }
  });
  EXPECT_EQ(first, "one");
  EXPECT_EQ(second, "two");
}

TEST(StandardOutputCaptureTest, CatchesStreamOutputWhateverBufferStdCoutHas) {
  // A caller (a test, a GUI) that gave std::cout its own buffer sees nothing of the capture's
  // text and gets its buffer back.
  std::ostringstream callers;
  std::streambuf* previous = std::cout.rdbuf(callers.rdbuf());
  std::string captured;
  {
    const StandardOutputCapture capture;
    std::cout << "hidden";
    captured = capture.Text();
  }
  std::cout << "shown";
  std::cout.rdbuf(previous);
  EXPECT_EQ(captured, "hidden");
  EXPECT_EQ(callers.str(), "shown");
}

}  // namespace
}  // namespace eyeloop
