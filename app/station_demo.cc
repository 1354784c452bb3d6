#include "app/station_demo.h"

#include "app/estimate_json.h"
#include "app/estimate_summary.h"
#include "calib/kronecker.h"
#include "calib/pipeline.h"
#include "core/pose.h"
#include "io/stations_csv.h"
#include "peers/peer_methods.h"

#include <chrono>
#include <cmath>
#include <iomanip>

namespace eyeloop::app {
namespace {

struct Errors {
  double rotation_deg;
  double translation_mm;
};

Errors ErrorsAgainst(const Eigen::Isometry3d& estimate, const Eigen::Isometry3d& truth) {
  return {Eigen::AngleAxisd(truth.linear().transpose() * estimate.linear()).angle() * 180.0 / M_PI,
          1000.0 * (estimate.translation() - truth.translation()).norm()};
}

}  // namespace

StationDemoResult RunStationDemo(const sim::StationSimulationOptions& simulation,
                                 const std::string& csv_path, const std::string& step,
                                 std::ostream& out) {
  out << step << " simulating " << simulation.station_count << " stations: camera 0.5 m from "
      << "the target, noise " << 1e3 * simulation.camera_translation_noise_m
      << " mm (depth x3) and " << 1e3 * simulation.camera_rotation_noise_rad << " mrad, "
      << std::lround(100 * simulation.outlier_fraction) << " % wrong detections (seed "
      << simulation.seed << ")\n";
  StationDemoResult result;
  result.simulated = sim::SimulateStations(simulation);
  const sim::SimulatedStations& simulated = result.simulated;
  if (!csv_path.empty()) {
    io::WriteStationsCsv(csv_path, simulated.stations);
    out << "      wrote " << csv_path << "\n";
  }

  out << "      calibrating with eyeloop's pipeline (linear, robust, maximum likelihood)\n";
  const auto start = std::chrono::steady_clock::now();
  result.estimate = calib::Calibrate(simulated.stations);
  const calib::HandEyeEstimate& estimate = result.estimate;
  const double elapsed_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  EstimateJsonContext context;
  context.station_count = simulation.station_count;
  PrintSummary(out, estimate, context);

  out << "      comparing with the truth and with the peers on the same stations\n";
  out << "      true wrong stations:";
  for (int i : simulated.outliers) out << " " << i;
  out << (simulated.outliers.empty() ? " none" : "") << "\n";
  nlohmann::ordered_json comparison = nlohmann::ordered_json::array();
  out << "      " << std::left << std::setw(20) << "method" << std::right << std::setw(14)
      << "rotation deg" << std::setw(16) << "translation mm"
      << "\n";
  const auto report = [&](const calib::HandEyeEstimate& result, double milliseconds) {
    out << "      " << std::left << std::setw(20) << result.method << std::right;
    nlohmann::ordered_json row = {{"method", result.method}};
    if (result.IsTranslationUsable()) {
      const Errors errors = ErrorsAgainst(result.eMc, simulated.eMc);
      out << std::fixed << std::setprecision(4) << std::setw(14) << errors.rotation_deg
          << std::setw(16) << errors.translation_mm;
      row["rotation_error_deg"] = errors.rotation_deg;
      row["translation_error_mm"] = errors.translation_mm;
    } else {
      out << "  " << calib::ToString(result.observability) << ": " << result.message;
    }
    if (milliseconds >= 0.0) {
      out << std::setprecision(2) << "   (" << milliseconds << " ms)";
      row["time_ms"] = milliseconds;
    }
    out << "\n";
    comparison.push_back(row);
  };
  report(estimate, elapsed_ms);
  calib::HandEyeEstimate linear = calib::SolveLinear(simulated.stations);
  linear.method = "linear (RR-3507 alone)";
  report(linear, -1.0);
  for (peers::PeerMethod method : peers::AllPeerMethods()) {
    report(peers::CalibrateWithPeer(simulated.stations, method), -1.0);
  }
  const Errors errors = ErrorsAgainst(estimate.eMc, simulated.eMc);
  out << "      eMc within " << std::setprecision(3) << errors.rotation_deg << " deg and "
      << errors.translation_mm << " mm of the simulator's truth; " << estimate.outliers.size()
      << " stations rejected\n";

  nlohmann::ordered_json& json = result.json;
  json["estimate"] = EstimateToJson(estimate, context);
  json["true_eMc"] = {{"translation",
                       {simulated.eMc.translation().x(), simulated.eMc.translation().y(),
                        simulated.eMc.translation().z()}}};
  const Eigen::Vector4d q = eyeloop::QuaternionWxyz(simulated.eMc.linear());
  json["true_eMc"]["quaternion_wxyz"] = {q(0), q(1), q(2), q(3)};
  json["true_outliers"] = simulated.outliers;
  json["comparison"] = comparison;
  return result;
}

}  // namespace eyeloop::app
