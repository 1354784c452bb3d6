// Solve time against the number of stations N, for RR-3507's linear method (SolveLinear on
// stations), eyeloop's default pipeline (Calibrate) and the peers (OpenCV's five methods and
// ViSP, through CalibrateWithPeer).
//
// The stations are simulated once per N (sim::SimulateStations with its default, realistic
// noise: 0.5 mm lateral and 1.5 mm depth camera noise, 1 mrad rotation noise; seed 1), outside
// the timed loop. The peers form a motion from every pair of stations, so their cost grows as
// N^2 (ViSP's faster): each peer is registered only up to the largest N whose single run stays
// within --peer_time_limit_s (2 s of process CPU time by default). Before registering, every
// selected peer is timed once per N, in increasing N; an N whose time, extrapolated
// quadratically from the previous one, exceeds twice the limit is not even tried. The caps are
// printed on standard error. Report the CPU column on a shared machine.
//
// Run on one core, with medians of five repetitions:
//   taskset -c 1 build/bin/bench_solve_time --benchmark_repetitions=5
//       --benchmark_report_aggregates_only=true
//       --benchmark_out=solve_time.json --benchmark_out_format=json
// (one command line).
// Names are solve/<method>/<N>, so --benchmark_filter=solve/linear runs one method.
#include "calib/kronecker.h"
#include "calib/pipeline.h"
#include "calib/station.h"
#include "peers/peer_methods.h"
#include "sim/station_simulator.h"

#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <functional>
#include <map>
#include <regex>
#include <string>
#include <vector>

namespace {

using eyeloop::calib::Station;

const std::vector<int> kStationCounts = {3, 5, 10, 20, 50, 100, 200, 500, 1000};

const std::vector<Station>& StationsFor(int station_count) {
  static std::map<int, std::vector<Station>> cache;
  auto found = cache.find(station_count);
  if (found == cache.end()) {
    eyeloop::sim::StationSimulationOptions options;
    options.station_count = station_count;
    options.seed = 1;
    found = cache.emplace(station_count, eyeloop::sim::SimulateStations(options).stations).first;
  }
  return found->second;
}

using Solver = std::function<eyeloop::calib::HandEyeEstimate(const std::vector<Station>&)>;

struct Method {
  std::string name;
  Solver solve;
  bool quadratic;  // a peer: all pairs of stations, capped by the time limit
};

std::vector<Method> Methods() {
  std::vector<Method> methods;
  methods.push_back({"linear",
                     [](const std::vector<Station>& s) { return eyeloop::calib::SolveLinear(s); },
                     false});
  methods.push_back({"eyeloop",
                     [](const std::vector<Station>& s) { return eyeloop::calib::Calibrate(s); },
                     false});
  for (eyeloop::peers::PeerMethod peer : eyeloop::peers::AllPeerMethods()) {
    methods.push_back({eyeloop::peers::ToString(peer),
                       [peer](const std::vector<Station>& s) {
                         return eyeloop::peers::CalibrateWithPeer(s, peer);
                       },
                       true});
  }
  return methods;
}

// Process CPU time, not wall time: on a shared machine the wall clock counts the other
// processes' share of the core too.
double CpuSeconds() {
  timespec now{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
}

double CpuSecondsOfOneRun(const Solver& solve, const std::vector<Station>& stations) {
  const double start = CpuSeconds();
  const eyeloop::calib::HandEyeEstimate estimate = solve(stations);
  benchmark::DoNotOptimize(estimate);
  return CpuSeconds() - start;
}

// Google Benchmark's --benchmark_filter semantics: a regular expression searched in the name,
// negated by a leading '-'.
bool Selected(const std::string& filter, const std::string& name) {
  if (filter.empty() || filter == "all" || filter == ".") return true;
  if (filter[0] == '-') return !std::regex_search(name, std::regex(filter.substr(1)));
  return std::regex_search(name, std::regex(filter));
}

}  // namespace

int main(int argc, char** argv) {
  double peer_time_limit_s = 2.0;
  std::string filter;
  std::vector<char*> arguments;
  for (int i = 0; i < argc; ++i) {
    const std::string argument = argv[i];
    const std::string limit_flag = "--peer_time_limit_s=";
    const std::string filter_flag = "--benchmark_filter=";
    if (argument.rfind(limit_flag, 0) == 0) {
      peer_time_limit_s = std::atof(argument.c_str() + limit_flag.size());
      continue;  // ours, not Google Benchmark's
    }
    if (argument.rfind(filter_flag, 0) == 0) filter = argument.substr(filter_flag.size());
    arguments.push_back(argv[i]);
  }
  int benchmark_argc = static_cast<int>(arguments.size());
  benchmark::Initialize(&benchmark_argc, arguments.data());
  if (benchmark::ReportUnrecognizedArguments(benchmark_argc, arguments.data())) return 2;

  for (const Method& method : Methods()) {
    double previous_seconds = 0.0;
    int previous_count = 0;
    for (int station_count : kStationCounts) {
      const std::string name = "solve/" + method.name + "/" + std::to_string(station_count);
      if (!Selected(filter, name)) continue;
      const std::vector<Station>& stations = StationsFor(station_count);
      if (method.quadratic) {
        const double ratio = static_cast<double>(station_count) / std::max(previous_count, 1);
        if (previous_count > 0 && previous_seconds * ratio * ratio > 2.0 * peer_time_limit_s) {
          std::fprintf(stderr, "%s: capped at N = %d (N = %d extrapolated to %.1f s > %.1f s)\n",
                       method.name.c_str(), previous_count, station_count,
                       previous_seconds * ratio * ratio, peer_time_limit_s);
          break;
        }
        const double seconds = CpuSecondsOfOneRun(method.solve, stations);
        if (seconds > peer_time_limit_s) {
          std::fprintf(stderr, "%s: capped at N = %d (one run at N = %d took %.2f s > %.1f s)\n",
                       method.name.c_str(), previous_count, station_count, seconds,
                       peer_time_limit_s);
          break;
        }
        previous_seconds = seconds;
        previous_count = station_count;
      }
      const Solver solve = method.solve;
      benchmark::RegisterBenchmark(("solve/" + method.name).c_str(),
                                   [solve, &stations](benchmark::State& state) {
                                     for (auto _ : state) {
                                       benchmark::DoNotOptimize(solve(stations));
                                     }
                                     state.counters["stations"] =
                                         static_cast<double>(stations.size());
                                   })
          ->Arg(station_count)
          ->Unit(benchmark::kMicrosecond);
    }
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
