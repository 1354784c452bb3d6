#include "app/estimate_summary.h"

#include "app/estimate_advice.h"
#include "core/pose.h"

#include <cmath>
#include <iomanip>

namespace eyeloop::app {

void PrintSummary(std::ostream& out, const calib::HandEyeEstimate& estimate,
                  const EstimateJsonContext& context) {
  using calib::Observability;
  const char* name = context.eye_to_hand ? "fMc" : "eMc";
  const std::ios::fmtflags flags = out.flags();
  out << std::setprecision(6) << std::fixed;
  out << "method: " << estimate.method << ", " << context.station_count << " stations";
  if (estimate.motion_count > 0) out << ", " << estimate.motion_count << " motions";
  out << "\nverdict: " << calib::ToString(estimate.observability) << ": "
      << calib::Describe(estimate.observability) << "\n";
  if (!estimate.message.empty()) out << "note: " << estimate.message << "\n";
  if (const std::string advice = Advice(estimate, context); !advice.empty()) {
    out << "next: " << advice << "\n";
  }
  if (estimate.IsRotationUsable()) {
    const Eigen::Vector4d q = eyeloop::QuaternionWxyz(estimate.eMc.linear());
    const Eigen::AngleAxisd angle_axis(estimate.eMc.linear());
    const Eigen::Vector3d theta_u = angle_axis.angle() * angle_axis.axis();
    out << name << " rotation: quaternion (w x y z) " << q.transpose() << "\n"
        << std::string(std::string(name).size(), ' ') << "           theta-u (rad) "
        << theta_u.transpose() << "\n";
    if (estimate.observability == Observability::kFull) {
      out << name << " translation (m): " << estimate.eMc.translation().transpose() << "\n";
    } else if (estimate.observability == Observability::kTranslationUpToLine) {
      out << name << " translation (m): " << estimate.eMc.translation().transpose() << " + alpha * "
          << estimate.free_translation_axis->transpose() << "  (alpha unknown)\n";
    } else {
      out << name << " translation: not determined\n";
    }
  }
  if (estimate.covariance) {
    const Eigen::VectorXd sigma = estimate.covariance->diagonal().cwiseSqrt();
    out << std::setprecision(3) << "1-sigma: translation (mm) "
        << (1000.0 * sigma.head(3)).transpose() << ", rotation (deg) "
        << (sigma.tail(3) * 180.0 / M_PI).transpose() << "\n";
  }
  if (context.scale_requested) {
    out << std::setprecision(6);
    if (estimate.scale) out << "scale (metric / input): " << *estimate.scale << "\n";
    if (!estimate.scales.empty()) {
      out << "scales per motion:";
      for (double s : estimate.scales) out << " " << s;
      out << "\n";
    }
    if (!estimate.scale_observable) out << "scale: unobservable\n";
  }
  if (!estimate.outliers.empty()) {
    out << "outlier stations (0-based):";
    for (int i : estimate.outliers) out << " " << i;
    out << "\n";
  }
  out << std::setprecision(4) << "residuals: AX=XB rotation "
      << estimate.rotation_residual_rms * 180.0 / M_PI << " deg, translation "
      << estimate.translation_residual_rms * 1000.0 << " mm (RMS over motions)";
  if (estimate.station_rotation_rms) {
    out << "; target pose " << *estimate.station_rotation_rms * 180.0 / M_PI << " deg, "
        << *estimate.station_translation_rms * 1000.0 << " mm (RMS over stations)";
  }
  out << "\n";
  out.flags(flags);
}

}  // namespace eyeloop::app
