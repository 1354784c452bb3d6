// The exception for bad input from a caller or a file.
#pragma once

#include <stdexcept>
#include <string>

namespace eyeloop {

/// Bad input: the message names what was wrong and where, e.g.
/// "poses.csv:14: quaternion has norm 0". Executables answer it with exit code 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace eyeloop
