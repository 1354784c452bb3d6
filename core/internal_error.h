// The exception for a broken internal invariant: a bug in eyeloop, never the user's input.
#pragma once

#include <stdexcept>
#include <string>

namespace eyeloop {

/// A violated invariant (a bug). Executables answer it with exit code 1 and "this is a bug".
/// Bad input is InputError instead (core/input_error.h).
class InternalError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

namespace internal {
[[noreturn]] void ThrowInternalError(const char* condition, const char* file, int line);
}  // namespace internal

}  // namespace eyeloop

/// Checks an invariant in every build type (a plain assert vanishes in Release): throws
/// eyeloop::InternalError "file:line: internal check failed: <condition>" when it is false.
/// Only for states no input can reach; input is checked with InputError.
#define EYELOOP_DEMAND(condition)                                                  \
  do {                                                                             \
    if (!(condition)) ::eyeloop::internal::ThrowInternalError(#condition, __FILE__, __LINE__); \
  } while (false)
