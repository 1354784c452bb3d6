#include "core/internal_error.h"

namespace eyeloop::internal {

void ThrowInternalError(const char* condition, const char* file, int line) {
  throw InternalError(std::string(file) + ":" + std::to_string(line) +
                      ": internal check failed: " + condition);
}

}  // namespace eyeloop::internal
