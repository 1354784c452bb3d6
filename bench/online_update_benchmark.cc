// Cost of the online hand-eye updater (calib/online_handeye.h): one AddMotion, one Solve, one
// AddStation (the window's judgement, keyframe selection, gating, update and, the stations here
// being diverse enough for every one to be a keyframe, the window's maximum-likelihood
// refinement each time: the worst case), the state's JSON text, against the number of motions
// already added; and the batch SolveLinear on the same motions for comparison.
//
// The motions come from sim::SimulateStations (default noise, seed 1), cycled; the updater is
// filled with `prior` motions outside the timed loop, so that the timings show the cost does
// not depend on what came before (constant time per update) while the batch method's grows
// with the number of motions.
//
// Run on one core, with medians of five repetitions:
//   taskset -c 1 build/bin/bench_online_update --benchmark_repetitions=5
//       --benchmark_report_aggregates_only=true
// Names: online/add_motion/<forgetting>/<prior>, online/solve/<forgetting>/<prior>,
// online/add_station/<prior>, online/change_detector/<capacity> (calib/change_detector.h's
// test per image on a full window), online/to_json, batch/solve_linear/<motions>.
#include "calib/change_detector.h"
#include "calib/kronecker.h"
#include "calib/online_handeye.h"
#include "calib/station.h"
#include "io/online_handeye_state.h"
#include "sim/station_simulator.h"

#include <benchmark/benchmark.h>
#include <Eigen/Geometry>

#include <cstdint>
#include <string>
#include <vector>

namespace {

using eyeloop::calib::Forgetting;
using eyeloop::calib::Motion;
using eyeloop::calib::OnlineHandEye;
using eyeloop::calib::OnlineOptions;
using eyeloop::calib::Station;

const eyeloop::sim::SimulatedStations& Simulated() {
  static const eyeloop::sim::SimulatedStations simulated = [] {
    eyeloop::sim::StationSimulationOptions options;
    options.station_count = 500;
    options.seed = 1;
    return eyeloop::sim::SimulateStations(options);
  }();
  return simulated;
}

const std::vector<Station>& Stations() { return Simulated().stations; }

const Eigen::Isometry3d& TrueHandEye() { return Simulated().eMc; }

const std::vector<Motion>& Motions() {
  static const std::vector<Motion> motions =
      eyeloop::calib::MotionsFromStations(Stations(), eyeloop::calib::PairSelection::kConsecutive);
  return motions;
}

OnlineOptions Options(Forgetting forgetting) {
  OnlineOptions options;
  options.forgetting = forgetting;
  options.keyframes.camera_rotation_noise_rad = 1e-3;
  options.keyframes.camera_translation_noise_m = 1.5e-3;
  return options;
}

OnlineHandEye Filled(Forgetting forgetting, int prior) {
  OnlineHandEye updater(Options(forgetting));
  const std::vector<Motion>& motions = Motions();
  for (int k = 0; k < prior; ++k) updater.AddMotion(motions[k % motions.size()]);
  return updater;
}

Forgetting ForgettingOf(int index) { return static_cast<Forgetting>(index); }

void AddMotion(benchmark::State& state) {
  OnlineHandEye updater = Filled(ForgettingOf(state.range(0)), static_cast<int>(state.range(1)));
  const std::vector<Motion>& motions = Motions();
  size_t k = 0;
  for (auto _ : state) {
    updater.AddMotion(motions[k]);
    k = (k + 1) % motions.size();
  }
  state.SetLabel(ToString(ForgettingOf(state.range(0))));
}

void Solve(benchmark::State& state) {
  const OnlineHandEye updater =
      Filled(ForgettingOf(state.range(0)), static_cast<int>(state.range(1)));
  for (auto _ : state) benchmark::DoNotOptimize(updater.Solve());
  state.SetLabel(ToString(ForgettingOf(state.range(0))));
}

void AddStation(benchmark::State& state) {
  OnlineHandEye updater = Filled(Forgetting::kDirectional, static_cast<int>(state.range(0)));
  const std::vector<Station>& stations = Stations();
  size_t k = 0;
  double time = 0.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(updater.AddStation(stations[k], time += 0.1));
    k = (k + 1) % stations.size();
  }
}

// The same after `range(0)` stations went through AddStation first (the window full, the rest
// marginalized into its prior): the cost stays flat in the mission's length.
void AddStationAfterStations(benchmark::State& state) {
  OnlineHandEye updater(Options(Forgetting::kDirectional));
  const std::vector<Station>& stations = Stations();
  double time = 0.0;
  size_t k = 0;
  for (std::int64_t n = 0; n < state.range(0); ++n) {
    updater.AddStation(stations[k], time += 0.1);
    k = (k + 1) % stations.size();
  }
  for (auto _ : state) {
    benchmark::DoNotOptimize(updater.AddStation(stations[k], time += 0.1));
    k = (k + 1) % stations.size();
  }
  state.counters["prior_stations"] = updater.window().prior().stations;
}

// The change detector's test on a full window (its capacity, 60 by default) of stations that one
// eMc explains: the cost it adds to every image with the tag.
void ChangeDetectorAdd(benchmark::State& state) {
  eyeloop::calib::ChangeDetectorOptions options;
  options.capacity = static_cast<int>(state.range(0));
  eyeloop::calib::ChangeDetector detector(options);
  const std::vector<Station>& stations = Stations();
  const Eigen::Isometry3d eMc = TrueHandEye();
  std::int64_t index = 0;
  for (; index < options.capacity; ++index) {
    detector.Add(stations[static_cast<size_t>(index) % stations.size()], index, 0.1 * index, eMc);
  }
  for (auto _ : state) {
    benchmark::DoNotOptimize(detector.Add(stations[static_cast<size_t>(index) % stations.size()],
                                          index, 0.1 * index, eMc));
    ++index;
  }
}

void ToJson(benchmark::State& state) {
  const OnlineHandEye updater = Filled(Forgetting::kDirectional, 1000);
  for (auto _ : state) benchmark::DoNotOptimize(eyeloop::io::OnlineHandEyeToJson(updater.state()));
}

void BatchSolveLinear(benchmark::State& state) {
  std::vector<Motion> motions;
  for (int k = 0; k < state.range(0); ++k) motions.push_back(Motions()[k % Motions().size()]);
  for (auto _ : state) benchmark::DoNotOptimize(eyeloop::calib::SolveLinear(motions));
}

void ForgettingAndPrior(benchmark::internal::Benchmark* benchmark) {
  benchmark->ArgNames({"forgetting", "prior"});
  for (int forgetting = 0; forgetting < 3; ++forgetting) {
    for (int prior : {10, 1000, 100000}) benchmark->Args({forgetting, prior});
  }
}

BENCHMARK(AddMotion)->Name("online/add_motion")->Apply(ForgettingAndPrior);
BENCHMARK(Solve)->Name("online/solve")->Apply(ForgettingAndPrior);
BENCHMARK(AddStation)->Name("online/add_station")->ArgName("prior")->Arg(10)->Arg(100000);
BENCHMARK(AddStationAfterStations)
    ->Name("online/add_station_after")
    ->ArgName("stations")
    ->Arg(100)
    ->Arg(3000);
BENCHMARK(ChangeDetectorAdd)->Name("online/change_detector")->ArgName("capacity")->Arg(30)->Arg(60);
BENCHMARK(ToJson)->Name("online/to_json");
BENCHMARK(BatchSolveLinear)
    ->Name("batch/solve_linear")
    ->ArgName("motions")
    ->Arg(10)
    ->Arg(100)
    ->Arg(1000);

}  // namespace

BENCHMARK_MAIN();
