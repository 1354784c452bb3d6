// What a set of motions determines of the hand-eye transform (Andreff et al., RR-3507, Table 3.1,
// 3.2.2).
#pragma once

#include <string>

namespace eyeloop::calib {

/// The verdict on a motion set, from the singular values of the rotation system (3.13) and the
/// translation system (3.14), judged against the noise the data show.
enum class Observability {
  /// Rotations about at least two distinct axes: rotation and translation determined.
  kFull,
  /// Every rotation about one axis: the rotation is determined, the translation only as
  /// t_perp + alpha * n, n the rotation axis (reported in the end-effector frame).
  kTranslationUpToLine,
  /// No rotation (pure translations, at least two independent ones): the rotation only.
  kRotationOnly,
  /// No usable motion: nothing is determined.
  kUnobservable,
  /// The data contradict every rigid hand-eye transform (the rigidity invariants of RR-3507
  /// 3.2.2 fail, or no rotation fits the motions): wrong pairing of robot and camera poses, a
  /// robot pose that is not the one the camera saw, a target that moved. Nothing is determined.
  kInconsistent,
};

/// "full", "translation_up_to_line", "rotation_only", "unobservable", "inconsistent" (the JSON
/// spelling).
std::string ToString(Observability observability);

/// A sentence for people, e.g. "rotation and translation are both determined".
std::string Describe(Observability observability);

}  // namespace eyeloop::calib
