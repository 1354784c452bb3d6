// The exception for a numerical failure on valid input: a computation whose intermediate values
// are not finite (a degenerate detection, a singular system). It is neither the caller's bad
// input (core/input_error.h) nor a bug (core/internal_error.h): a running loop catches it,
// commands zero velocity, counts it, and gives up after a bounded number in a row.
#pragma once

#include <stdexcept>
#include <string>

namespace eyeloop {

/// A numerical failure; the message says which value and where, e.g.
/// "TaskFunctionLaw::Compute: the interaction matrix is not finite".
class NumericalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace eyeloop
