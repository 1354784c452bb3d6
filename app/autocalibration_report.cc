#include "app/autocalibration_report.h"

#include "app/ply_file.h"
#include "core/units.h"

#include <cmath>
#include <iomanip>

namespace eyeloop::app {
namespace {

const char* ScaleModelName(calib::ScaleModel model) {
  return model == calib::ScaleModel::kPerMotion ? "per-motion" : "common";
}

nlohmann::ordered_json FiniteOrNull(double value) {
  return std::isfinite(value) ? nlohmann::ordered_json(value) : nlohmann::ordered_json();
}

}  // namespace

void PrintAutocalibrationReport(std::ostream& out, const autocalib::AutocalibrationResult& result,
                                const std::vector<std::string>& image_names) {
  const autocalib::SceneReconstruction& reconstruction = result.reconstruction;
  out << "image pairs (model chosen per pair, Lingrand, RR-3682 section 6 and Torr's GRIC):\n";
  for (const autocalib::PairReport& pair : reconstruction.pairs) {
    out << "  " << image_names[pair.from] << " -> " << image_names[pair.to] << ": "
        << autocalib::TwoViewModelName(pair.motion.model) << ", " << pair.motion.inliers.size()
        << " of " << pair.matches << " matches, " << (pair.chained ? "chained" : "NOT chained")
        << "; " << pair.motion.reason << "\n";
  }
  for (size_t i = 0; i < reconstruction.images.size(); ++i) {
    if (!reconstruction.cMw[i]) {
      out << "  " << image_names[i] << ": " << reconstruction.images[i].how << "\n";
    }
  }
  const std::ios::fmtflags flags = out.flags();
  out << "reconstruction: " << reconstruction.PlacedImages() << " of " << image_names.size()
      << " images placed in " << reconstruction.segment_count << " segment(s), "
      << reconstruction.points.size() << " scene points, reprojection RMS " << std::fixed
      << std::setprecision(3) << reconstruction.rms_px << " px\n";
  out.flags(flags);
  out << "scale model: " << ScaleModelName(result.scale_model)
      << (result.scale_model == calib::ScaleModel::kCommon
              ? " (one scale for the whole sequence, RR-3507 eq. 4.3)"
              : " (one scale per motion, RR-3507 eq. 4.4)")
      << "\n";
  for (const std::string& rejected : result.rejected_motions) {
    out << "motion left out: " << rejected << "\n";
  }
  if (!result.notes.empty()) out << "notes: " << result.notes << "\n";
  out << "determined (one-sigma bound within the --max-*-sigma options):\n";
  const auto line = [&out](const char* name, const autocalib::ComponentVerdict& verdict,
                           double unit, const char* unit_name) {
    out << "  " << name << ": ";
    if (verdict.determined) {
      out << "yes, 1-sigma " << std::setprecision(3) << verdict.sigma / unit << " " << unit_name;
    } else {
      out << "NOT determined";
      if (std::isfinite(verdict.sigma)) {
        out << " (1-sigma " << std::setprecision(3) << verdict.sigma / unit << " " << unit_name
            << ")";
      }
      out << ": " << verdict.reason;
    }
    out << "\n";
  };
  const std::streamsize precision = out.precision();
  line("eMc rotation", result.rotation, kDegree, "deg");
  line("eMc translation", result.translation, 1e-3, "mm");
  line("lambda", result.scale, 1e-2, "%");
  out.precision(precision);
}

int WriteScenePly(const std::string& path, const autocalib::AutocalibrationResult& result,
                  const std::vector<std::string>& image_names, const std::string& title) {
  std::vector<Eigen::Vector3d> points = result.reconstruction.points;
  std::string unit = "unit: the reconstruction's (first two cameras 1 apart); lambda unknown";
  if (result.estimate.scale && result.scale_model == calib::ScaleModel::kCommon) {
    for (Eigen::Vector3d& point : points) point *= *result.estimate.scale;
    unit = "unit: metres (reconstruction scaled by lambda = " +
           std::to_string(*result.estimate.scale) + ")";
  }
  std::string frame = "frame: w of each point's segment, the camera frame of";
  for (const int origin : result.reconstruction.segment_origin) frame += " " + image_names[origin];
  WritePointsPly(path, points, result.reconstruction.point_segment, {title, frame, unit});
  return static_cast<int>(points.size());
}

nlohmann::ordered_json AutocalibrationToJson(const autocalib::AutocalibrationResult& result,
                                             const std::vector<std::string>& image_names) {
  const autocalib::SceneReconstruction& reconstruction = result.reconstruction;
  nlohmann::ordered_json images = nlohmann::ordered_json::array();
  for (size_t i = 0; i < reconstruction.images.size(); ++i) {
    const autocalib::ImageReport& image = reconstruction.images[i];
    images.push_back(
        {{"name", image_names[i]},
         {"keypoints", i < result.keypoints.size() ? nlohmann::ordered_json(result.keypoints[i])
                                                   : nlohmann::ordered_json()},
         {"placed", reconstruction.cMw[i].has_value()},
         {"segment",
          image.segment >= 0 ? nlohmann::ordered_json(image.segment) : nlohmann::ordered_json()},
         {"observations", image.observations},
         {"how", image.how}});
  }
  nlohmann::ordered_json pairs = nlohmann::ordered_json::array();
  for (const autocalib::PairReport& pair : reconstruction.pairs) {
    const autocalib::TwoViewMotion& motion = pair.motion;
    pairs.push_back({{"from", pair.from},
                     {"to", pair.to},
                     {"matches", pair.matches},
                     {"model", autocalib::TwoViewModelName(motion.model)},
                     {"inliers", motion.inliers.size()},
                     {"chained", pair.chained},
                     {"rms_px", motion.rms_px},
                     {"median_parallax_px", motion.median_parallax_px},
                     {"gric",
                      {{"essential", FiniteOrNull(motion.gric_essential)},
                       {"homography", FiniteOrNull(motion.gric_homography)},
                       {"rotation", FiniteOrNull(motion.gric_rotation)}}},
                     {"reason", motion.reason}});
  }
  nlohmann::ordered_json motions = nlohmann::ordered_json::array();
  for (size_t k = 0; k < result.scaled_motions.size(); ++k) {
    motions.push_back({{"from", result.scaled_motions[k].first},
                       {"to", result.scaled_motions[k].second},
                       {"scale", k < result.estimate.scales.size()
                                     ? nlohmann::ordered_json(result.estimate.scales[k])
                                     : nlohmann::ordered_json()}});
  }
  const auto verdict = [](const autocalib::ComponentVerdict& component, const char* sigma_name,
                          double unit) {
    return nlohmann::ordered_json{
        {"determined", component.determined},
        {sigma_name, FiniteOrNull(component.sigma / unit)},
        {"reason", component.reason.empty() ? nlohmann::ordered_json()
                                            : nlohmann::ordered_json(component.reason)}};
  };
  const nlohmann::ordered_json determination = {
      {"rotation", verdict(result.rotation, "sigma_deg", kDegree)},
      {"translation", verdict(result.translation, "sigma_m", 1.0)},
      {"lambda", verdict(result.scale, "relative_sigma", 1.0)}};
  return {{"scale_model", ScaleModelName(result.scale_model)},
          {"determination", determination},
          {"rejected_motions", result.rejected_motions},
          {"segments", reconstruction.segment_count},
          {"reprojection_rms_px", reconstruction.rms_px},
          {"points", reconstruction.points.size()},
          {"images_used", result.images_used},
          {"images", images},
          {"pairs", pairs},
          {"scaled_motions", motions},
          {"notes", result.notes}};
}

}  // namespace eyeloop::app
