#include "servo/tag_tracker.h"

#include "core/internal_error.h"
#include "core/rotation.h"

namespace eyeloop::servo {

TagTracker::TagTracker(const TagTrackerOptions& options) : options_(options) {}

TrackedTag TagTracker::Choose(const vision::TargetObservation& observation, std::int64_t utime) {
  EYELOOP_DEMAND(observation.detected);
  TrackedTag chosen;
  chosen.cMo = observation.cMo;
  chosen.reprojection_rms_px = observation.reprojection_rms_px;

  const bool has_history =
      previous_ && static_cast<double>(utime - previous_->utime) * 1e-6 <= options_.memory_s &&
      utime >= previous_->utime;
  if (has_history && observation.alternative_cMo) {
    const bool plausible =
        observation.alternative_reprojection_rms_px <=
        options_.ambiguity_ratio * observation.reprojection_rms_px + options_.ambiguity_margin_px;
    const Eigen::Matrix3d& previous_rotation = previous_->cMo.linear();
    const double to_best =
        eyeloop::RotationAngle(previous_rotation.transpose() * observation.cMo.linear());
    const double to_alternative =
        eyeloop::RotationAngle(previous_rotation.transpose() * observation.alternative_cMo->linear());
    const double between = eyeloop::RotationAngle(observation.cMo.linear().transpose() *
                                                observation.alternative_cMo->linear());
    if (plausible && between >= options_.min_flip_rad && to_alternative < to_best) {
      chosen.cMo = *observation.alternative_cMo;
      chosen.reprojection_rms_px = observation.alternative_reprojection_rms_px;
      chosen.took_alternative = true;
      ++alternatives_taken_;
    }
  }
  previous_ = Previous{chosen.cMo, utime};
  return chosen;
}

}  // namespace eyeloop::servo
