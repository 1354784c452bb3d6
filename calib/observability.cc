#include "calib/observability.h"

namespace eyeloop::calib {

std::string ToString(Observability observability) {
  switch (observability) {
    case Observability::kFull:
      return "full";
    case Observability::kTranslationUpToLine:
      return "translation_up_to_line";
    case Observability::kRotationOnly:
      return "rotation_only";
    case Observability::kUnobservable:
      return "unobservable";
    case Observability::kInconsistent:
      return "inconsistent";
  }
  return "unobservable";
}

std::string Describe(Observability observability) {
  switch (observability) {
    case Observability::kFull:
      return "rotation and translation are both determined (rotations about two or more axes)";
    case Observability::kTranslationUpToLine:
      return "the rotation is determined, the translation only up to a line along the single "
             "rotation axis (every motion rotates about one axis)";
    case Observability::kRotationOnly:
      return "only the rotation is determined; the translation is not (the motions do not rotate, "
             "or the scale is unknown and the robot only rotates)";
    case Observability::kUnobservable:
      return "nothing is determined: the motions carry no usable information";
    case Observability::kInconsistent:
      return "nothing is determined: no rigid hand-eye transform explains the data";
  }
  return "unknown";
}

}  // namespace eyeloop::calib
