// A check that a call throws eyeloop::InputError with a message that says the expected thing.
#pragma once

#include "core/input_error.h"

#include <gtest/gtest.h>

#include <functional>
#include <string>

namespace eyeloop::test {

/// Success when `call` throws InputError and its message contains `expected`.
inline ::testing::AssertionResult ThrowsInputErrorMentioning(const std::function<void()>& call,
                                                             const std::string& expected) {
  try {
    call();
  } catch (const InputError& error) {
    if (std::string(error.what()).find(expected) != std::string::npos) {
      return ::testing::AssertionSuccess();
    }
    return ::testing::AssertionFailure()
           << "message \"" << error.what() << "\" does not mention \"" << expected << "\"";
  }
  return ::testing::AssertionFailure() << "no InputError thrown";
}

/// The message of the InputError that `call` throws; a test failure (and "<no InputError>") if
/// it throws none.
inline std::string InputErrorMessage(const std::function<void()>& call) {
  try {
    call();
  } catch (const InputError& error) {
    return error.what();
  }
  ADD_FAILURE() << "no InputError was thrown";
  return "<no InputError>";
}

}  // namespace eyeloop::test
