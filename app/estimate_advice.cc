#include "app/estimate_advice.h"

#include <cstdio>

namespace eyeloop::app {

std::string Advice(const calib::HandEyeEstimate& estimate, const EstimateJsonContext& context) {
  using calib::Observability;
  // Eye-to-hand, the motions are solved in eye-in-hand form (calib/station.h): their axes, and
  // the free translation axis of fMc, are in the robot's base frame.
  const std::string flange = context.eye_to_hand ? "the robot's base frame" : "the flange frame";
  switch (estimate.observability) {
    case Observability::kFull:
      return "";
    case Observability::kTranslationUpToLine: {
      char axis[96] = "the axis every motion turned about";
      if (estimate.free_translation_axis) {
        const Eigen::Vector3d& a = *estimate.free_translation_axis;
        std::snprintf(axis, sizeof(axis), "(%.2f, %.2f, %.2f)", a.x(), a.y(), a.z());
      }
      return std::string("rotate about an axis not parallel to ") + axis + " (" + flange +
             ") to determine the translation along it: a turn of 10 degrees or more about a "
             "second axis";
    }
    case Observability::kRotationOnly:
      if (context.scale_requested) {
        return "with the camera's translations known up to scale, the robot must translate too, "
               "not only rotate: add stations that move the flange by several centimetres as "
               "well as turning it";
      }
      return "the translation needs rotations: add stations that turn the flange by 10 degrees "
             "or more, about at least two different axes";
    case Observability::kUnobservable:
      return "take at least 3 stations whose motions turn the flange by 10 degrees or more "
             "about at least two different axes";
    case Observability::kInconsistent:
      return "no rigid transform explains these poses: check that each robot pose is paired "
             "with the camera pose taken there (same order, same instant, the time offset), "
             "that the target did not move, and the frames (fMe, not its inverse; cMo, the "
             "target in the camera)";
  }
  return "";
}

}  // namespace eyeloop::app
