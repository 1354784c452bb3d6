// Online recalibration against knocks at any moment: the demo's mission (app/mission_demo.h:
// the simulated Viper 850 and its rendered AprilTag, eyeloop's servo and online updater in
// lockstep simulated time) with the camera knocked once at a swept time, and knock-free
// missions for the false alarms. The servo starts 10 deg / 50 mm off the true eMc.
//
// Per case, one CSV row: detected or not, the detection latency, false alarms, the servo's final
// eMc against the current mount (the simulator's truth), and batch maximum likelihood on every
// station of the current mount, with the ratio of the two errors.
//
//   build/bin/bench_online_knocks --out knocks.csv [--step 0.5] [--last 28] [--seeds 5]
//       [--first-seed 1] [--free 50] [--shard 0/2] [--verbose]
// Two shards in parallel use both cores; docs/online_recalibration.md has the figures and
// bench/plot_online_knocks.py the plot.
#include "app/mission_demo.h"
#include "app/option_parser.h"
#include "app/servo_options.h"
#include "core/input_error.h"
#include "core/units.h"
#include "sim/sim_robot.h"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace {

using eyeloop::app::MissionDemoOptions;
using eyeloop::app::MissionDemoResult;

struct Case {
  bool knock = false;
  std::uint32_t seed = 1;
  double time_s = 0.0;
  double degrees = 0.0;
  double millimetres = 0.0;
};

std::string Row(const Case& c, const MissionDemoResult& r, double wall_s) {
  int detected = 0, false_alarms = 0;
  double latency = -1.0;
  for (const eyeloop::app::ChangeReport& change : r.changes) {
    if (change.latency_s < 0.0) {
      ++false_alarms;
    } else if (!detected) {
      detected = 1;
      latency = change.latency_s;
    }
  }
  const bool knocked = !r.knocks.empty();
  std::ostringstream row;
  row.precision(6);
  row << (c.knock ? "knock" : "free") << "," << c.seed << "," << c.degrees << "," << c.millimetres
      << "," << c.time_s << "," << (knocked ? 1 : 0) << "," << detected << "," << latency << ","
      << false_alarms << "," << r.final_handeye_error.rotation_deg << ","
      << 1e3 * r.final_handeye_error.translation_m << ","
      << (r.has_batch ? r.batch_error.rotation_deg : -1.0) << ","
      << (r.has_batch ? 1e3 * r.batch_error.translation_m : -1.0) << "," << r.current_mount_stations
      << "," << (r.handeye_within_target ? 1 : 0) << "," << (r.mission_complete ? 1 : 0) << ","
      << wall_s;
  return row.str();
}

}  // namespace

namespace {

int Run(int argc, char** argv) {
  std::string out_path, step = "0.5", last = "28", seeds = "5", first_seed = "1", free = "50",
                        shard = "0/1";
  bool verbose = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw eyeloop::InputError(arg + " needs a value");
      return argv[++i];
    };
    if (arg == "--out")
      out_path = value();
    else if (arg == "--step")
      step = value();
    else if (arg == "--last")
      last = value();
    else if (arg == "--seeds")
      seeds = value();
    else if (arg == "--first-seed")
      first_seed = value();
    else if (arg == "--free")
      free = value();
    else if (arg == "--shard")
      shard = value();
    else if (arg == "--verbose")
      verbose = true;
    else if (arg == "--help") {
      std::cout << "usage: bench_online_knocks --out FILE.csv [--step S] [--last S] [--seeds N] "
                   "[--first-seed K] [--free N] [--shard I/N] [--verbose]\n"
                   "  knocks at STEP, 2 STEP, ... LAST s, seeds K..K+N-1, 1 deg / 3 mm and 5 deg / "
                   "20 mm;\n  then N knock-free missions, seeds 100 K, 100 K + 1, ...\n"
                   "  --verbose: each mission's progress on stderr\n";
      return 0;
    } else {
      std::cerr << "bench_online_knocks: unknown option " << arg << "\n";
      return 2;
    }
  }
  if (out_path.empty()) {
    std::cerr << "bench_online_knocks: --out FILE.csv is required\n";
    return 2;
  }
  using eyeloop::app::ParseInteger;
  using eyeloop::app::ParseNumberInRange;
  const double step_s = ParseNumberInRange("step", step, 0.05, 100.0, "s");
  const double last_s = ParseNumberInRange("last", last, 0.0, 1000.0, "s");
  const int seed_count = static_cast<int>(ParseInteger("seeds", seeds, 1, 1000));
  const int seed_first = static_cast<int>(ParseInteger("first-seed", first_seed, 1, 1000));
  const int free_count = static_cast<int>(ParseInteger("free", free, 0, 10000));
  const size_t slash = shard.find('/');
  if (slash == std::string::npos) throw eyeloop::InputError("--shard: I/N");
  const long shard_count = ParseInteger("shard", shard.substr(slash + 1), 1, 64);
  const long shard_index = ParseInteger("shard", shard.substr(0, slash), 0, shard_count - 1);

  std::vector<Case> cases;
  for (const auto& [degrees, mm] : {std::pair{1.0, 3.0}, std::pair{5.0, 20.0}}) {
    for (int seed = seed_first; seed < seed_first + seed_count; ++seed) {
      for (double t = step_s; t <= last_s + 1e-9; t += step_s) {
        cases.push_back(Case{true, static_cast<std::uint32_t>(seed), t, degrees, mm});
      }
    }
  }
  for (int k = 0; k < free_count; ++k) {
    cases.push_back(Case{false, static_cast<std::uint32_t>(100 * seed_first + k), 0.0, 0.0, 0.0});
  }

  std::ofstream out(out_path);
  if (!out) throw eyeloop::InputError("--out: cannot write " + out_path);
  out << "kind,seed,knock_deg,knock_mm,knock_time_s,knocked,detected,latency_s,false_alarms,"
         "final_rotation_deg,final_translation_mm,batch_rotation_deg,batch_translation_mm,"
         "current_mount_stations,within_target,mission_complete,wall_s\n";
  std::ostringstream sink;
  for (size_t i = 0; i < cases.size(); ++i) {
    if (static_cast<long>(i % static_cast<size_t>(shard_count)) != shard_index) continue;
    const Case& c = cases[i];
    MissionDemoOptions options = eyeloop::app::DemoMissionOptions(
        eyeloop::app::MakeServoNodeOptions(eyeloop::app::ServoOptionText{}), true, c.seed);
    options.servo.eMc = eyeloop::app::DisplacedHandEye(options.robot.eMc, 10.0, 50.0, c.seed);
    if (c.knock) {
      options.robot.camera_bumps = {eyeloop::sim::RandomCameraBump(
          c.time_s, c.degrees * eyeloop::kDegree, 1e-3 * c.millimetres, c.seed)};
    }
    const auto start = std::chrono::steady_clock::now();
    sink.str("");
    const MissionDemoResult result =
        eyeloop::app::RunMissionDemo(options, "", verbose ? std::cerr : sink);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    out << Row(c, result, wall) << "\n" << std::flush;
    std::cerr << "case " << i + 1 << "/" << cases.size() << ": " << Row(c, result, wall) << "\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return Run(argc, argv);
  } catch (const eyeloop::InputError& error) {
    std::cerr << "bench_online_knocks: " << error.what() << "\n";
    return 2;
  }
}
