// eyeloop demo: the embedded main job. Until the servo lands it calibrates simulated stations:
// it makes its own data (a simulated arm, camera and target with pose noise and wrong
// detections), runs eyeloop's pipeline and the peers on it, and compares them with the truth.
#include "app/command.h"
#include "app/estimate_json.h"
#include "app/estimate_summary.h"
#include "app/option_parser.h"
#include "calib/input_error.h"
#include "calib/kronecker.h"
#include "calib/peer_methods.h"
#include "calib/pipeline.h"
#include "calib/station_io.h"
#include "sim/station_simulator.h"

#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>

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

int RunDemo(const Arguments& arguments) {
  std::string stations = "20", outliers = "0.15", noise = "0.5,1.0", seed = "1", json_path,
              csv_path;
  OptionParser parser(
      "demo [options]",
      "The embedded demo: simulates an arm with an eye-in-hand camera looking at a target from\n"
      "several stations (camera-pose noise, some wrong detections), calibrates eMc with\n"
      "eyeloop's pipeline, and compares it and OpenCV's and ViSP's methods with the truth.");
  parser.AddOption("stations", "N", "number of simulated stations", &stations);
  parser.AddOption("outliers", "FRACTION", "fraction of stations with a wrong target pose",
                   &outliers);
  parser.AddOption("noise", "MM,MRAD",
                   "camera-pose noise: lateral translation sigma (mm; depth gets 3x) and rotation "
                   "sigma (mrad)",
                   &noise);
  parser.AddOption("seed", "S", "seed of the simulation", &seed);
  parser.AddOption("json", "FILE", "write the result and the comparison as JSON", &json_path);
  parser.AddOption("csv", "FILE", "write the simulated stations as an interchange CSV", &csv_path);
  if (const auto stop = parser.Parse(arguments, std::cout, std::cerr)) return *stop;

  sim::StationSimulationOptions simulation;
  simulation.station_count = static_cast<int>(ParseCount("stations", stations));
  if (simulation.station_count < 3) throw InputError("--stations: at least 3");
  simulation.outlier_fraction = ParseNumber("outliers", outliers);
  if (simulation.outlier_fraction < 0.0 || simulation.outlier_fraction > 0.5) {
    throw InputError("--outliers: a fraction in [0, 0.5]");
  }
  const std::vector<double> sigmas = ParseNumberList("noise", noise, 2);
  simulation.camera_translation_noise_m = 1e-3 * sigmas[0];
  simulation.camera_rotation_noise_rad = 1e-3 * sigmas[1];
  simulation.seed = static_cast<std::uint32_t>(ParseCount("seed", seed));

  std::cout << "[1/3] simulating " << simulation.station_count << " stations: camera 0.5 m from "
            << "the target, noise " << sigmas[0] << " mm (depth x3) and " << sigmas[1] << " mrad, "
            << std::lround(100 * simulation.outlier_fraction) << " % wrong detections (seed "
            << simulation.seed << ")\n";
  const sim::SimulatedStations simulated = sim::SimulateStations(simulation);
  if (!csv_path.empty()) {
    calib::WriteStationsCsv(csv_path, simulated.stations);
    std::cout << "      wrote " << csv_path << "\n";
  }

  std::cout << "[2/3] calibrating with eyeloop's pipeline (linear, robust, maximum likelihood)\n";
  const auto start = std::chrono::steady_clock::now();
  const calib::HandEyeEstimate estimate = calib::Calibrate(simulated.stations);
  const double elapsed_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  EstimateJsonContext context;
  context.station_count = simulation.station_count;
  PrintSummary(std::cout, estimate, context);

  std::cout << "[3/3] comparing with the truth and with the peers on the same stations\n";
  std::cout << "      true wrong stations:";
  for (int i : simulated.outliers) std::cout << " " << i;
  std::cout << (simulated.outliers.empty() ? " none" : "") << "\n";
  nlohmann::ordered_json comparison = nlohmann::ordered_json::array();
  std::cout << "      " << std::left << std::setw(20) << "method" << std::right << std::setw(14)
            << "rotation deg" << std::setw(16) << "translation mm"
            << "\n";
  const auto report = [&](const calib::HandEyeEstimate& result, double milliseconds) {
    std::cout << "      " << std::left << std::setw(20) << result.method << std::right;
    nlohmann::ordered_json row = {{"method", result.method}};
    if (result.IsTranslationUsable()) {
      const Errors errors = ErrorsAgainst(result.eMc, simulated.eMc);
      std::cout << std::fixed << std::setprecision(4) << std::setw(14) << errors.rotation_deg
                << std::setw(16) << errors.translation_mm;
      row["rotation_error_deg"] = errors.rotation_deg;
      row["translation_error_mm"] = errors.translation_mm;
    } else {
      std::cout << "  " << calib::ToString(result.observability) << ": " << result.message;
    }
    if (milliseconds >= 0.0) {
      std::cout << std::setprecision(2) << "   (" << milliseconds << " ms)";
      row["time_ms"] = milliseconds;
    }
    std::cout << "\n";
    comparison.push_back(row);
  };
  report(estimate, elapsed_ms);
  calib::HandEyeEstimate linear = calib::SolveLinear(simulated.stations);
  linear.method = "linear (seed alone)";
  report(linear, -1.0);
  for (calib::PeerMethod method : calib::AllPeerMethods()) {
    report(calib::CalibrateWithPeer(simulated.stations, method), -1.0);
  }
  const Errors errors = ErrorsAgainst(estimate.eMc, simulated.eMc);
  std::cout << "result: eMc within " << std::setprecision(3) << errors.rotation_deg << " deg and "
            << errors.translation_mm << " mm of the simulator's truth; " << estimate.outliers.size()
            << " stations rejected\n";

  if (!json_path.empty()) {
    nlohmann::ordered_json json;
    json["estimate"] = EstimateToJson(estimate, context);
    json["true_eMc"] = {{"translation",
                         {simulated.eMc.translation().x(), simulated.eMc.translation().y(),
                          simulated.eMc.translation().z()}}};
    const Eigen::Vector4d q = calib::QuaternionWxyz(simulated.eMc.linear());
    json["true_eMc"]["quaternion_wxyz"] = {q(0), q(1), q(2), q(3)};
    json["true_outliers"] = simulated.outliers;
    json["comparison"] = comparison;
    calib::WriteFileAtomically(json_path, json.dump(2) + "\n");
    std::cout << "wrote " << json_path << "\n";
  }
  return estimate.IsTranslationUsable() ? kExitOk : kExitUndetermined;
}

}  // namespace eyeloop::app
