#include "calib/station_window.h"

#include "calib/linear_system.h"
#include "calib/refinement.h"
#include "core/input_error.h"
#include "core/rotation.h"
#include "core/units.h"
#include "sim/station_simulator.h"
#include "test_utilities/eigen_compare.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace eyeloop::calib {
namespace {

using test::PosesNear;

sim::SimulatedStations Simulated(int count, std::uint32_t seed) {
  sim::StationSimulationOptions options;
  options.station_count = count;
  options.seed = seed;
  return sim::SimulateStations(options);
}

std::vector<Keyframe> Keyframes(const std::vector<Station>& stations, std::int64_t first = 0) {
  std::vector<Keyframe> keyframes;
  for (size_t k = 0; k < stations.size(); ++k) {
    const std::int64_t index = first + static_cast<std::int64_t>(k);
    keyframes.push_back(Keyframe{stations[k], 0.1 * static_cast<double>(index), index});
  }
  return keyframes;
}

TEST(StationWindowTest, RefiningTheWindowIsTheBatchRefinementOfItsStations) {
  const sim::SimulatedStations simulated = Simulated(20, 3);
  StationWindow window;
  for (const Keyframe& keyframe : Keyframes(simulated.stations)) {
    EXPECT_EQ(window.Judge(keyframe), WindowEvent::kConsistent);
    window.Add(keyframe);
  }
  window.Refine(simulated.eMc);
  ASSERT_TRUE(window.refinement().valid);
  const RefinementResult batch = RefineMaximumLikelihood(simulated.stations, simulated.eMc);
  EXPECT_TRUE(PosesNear(window.refinement().eMc, batch.eMc, 1e-9, 1e-9));
  EXPECT_EQ(window.refinement().stations, 20);
  // The one-sigma bounds are those of the batch covariance, and honest: the error is within
  // three of them.
  const double rotation_error =
      RotationAngle(simulated.eMc.linear().transpose() * window.refinement().eMc.linear());
  const double translation_error =
      (simulated.eMc.translation() - window.refinement().eMc.translation()).norm();
  EXPECT_GT(window.refinement().RotationSigma(), 0.0);
  EXPECT_LT(rotation_error, 3.0 * window.refinement().RotationSigma());
  EXPECT_LT(translation_error, 3.0 * window.refinement().TranslationSigma());
}

TEST(StationWindowTest, TooFewStationsGiveNoRefinement) {
  const sim::SimulatedStations simulated = Simulated(5, 4);
  StationWindow window;  // min_stations 8
  for (const Keyframe& keyframe : Keyframes(simulated.stations)) window.Add(keyframe);
  window.Refine(simulated.eMc);
  EXPECT_FALSE(window.refinement().valid);
}

TEST(StationWindowTest, AFullWindowKeepsTheDiverseStationsAndDropsTheRepeatedOnes) {
  // Ten diverse stations, then two hundred at (almost) one robot pose: a converged servo.
  const sim::SimulatedStations diverse = Simulated(10, 5);
  std::vector<Station> repeated;
  const Station still = diverse.stations.back();
  for (int k = 0; k < 200; ++k) {
    Station station = still;
    station.fMe.translation() += Eigen::Vector3d(1e-5 * k, 0.0, 0.0);
    repeated.push_back(station);
  }
  StationWindowOptions options;
  options.capacity = 24;
  StationWindow window(options);
  for (const Keyframe& keyframe : Keyframes(diverse.stations)) window.Add(keyframe);
  for (const Keyframe& keyframe : Keyframes(repeated, 10)) window.Add(keyframe);
  ASSERT_EQ(window.stations().size(), 24u);
  // The nine distinct stations survive; the repeated ones share the rest, the newest kept.
  std::vector<std::int64_t> indices;
  for (const Keyframe& keyframe : window.stations()) indices.push_back(keyframe.index);
  for (std::int64_t k = 0; k < 9; ++k) EXPECT_EQ(indices[static_cast<size_t>(k)], k);
  EXPECT_EQ(indices.back(), 209);
}

TEST(StationWindowTest, AKnockedCameraIsDetectedAndTheWindowRestartsFromIt) {
  const sim::SimulatedStations before = Simulated(20, 6);
  Eigen::Isometry3d knocked = before.eMc;
  knocked.linear() =
      knocked.linear() * Eigen::AngleAxisd(5.0 * kDegree, Eigen::Vector3d(0, 1, 1).normalized());
  sim::StationSimulationOptions after_options;
  after_options.station_count = 12;
  after_options.seed = 7;
  const sim::SimulatedStations after = sim::SimulateStations(after_options, knocked, before.fMo);

  StationWindowOptions options;
  options.change_confirmations = 3;
  StationWindow window(options);
  for (const Keyframe& keyframe : Keyframes(before.stations)) window.Add(keyframe);
  window.Refine(before.eMc);
  ASSERT_TRUE(window.refinement().valid);
  const std::vector<Keyframe> later = Keyframes(after.stations, 20);
  EXPECT_EQ(window.Judge(later[0]), WindowEvent::kSuspect);
  EXPECT_EQ(window.Judge(later[1]), WindowEvent::kSuspect);
  EXPECT_EQ(window.Judge(later[2]), WindowEvent::kChanged);
  EXPECT_EQ(window.changes(), 1);
  ASSERT_EQ(window.stations().size(), 3u);
  EXPECT_EQ(window.stations().front().index, 20);
  EXPECT_FALSE(window.refinement().valid);
  for (size_t k = 3; k < later.size(); ++k) window.Add(later[k]);
  window.Refine(knocked);
  ASSERT_TRUE(window.refinement().valid);
  // Nine stations of the new mount: right within the refinement's own uncertainty, which is
  // small (the 3-dimensional error's norm stays within 4 of its largest sigma at 99.9 %).
  const double sigma = LargestSigma(window.refinement().eMc_covariance.bottomRightCorner<3, 3>());
  EXPECT_LT(sigma, 0.1 * kDegree);
  EXPECT_LT(RotationAngle(knocked.linear().transpose() * window.refinement().eMc.linear()),
            4.0 * sigma);
}

TEST(StationWindowTest, OneWrongStationIsHeldBackNotTakenForAChange) {
  const sim::SimulatedStations simulated = Simulated(20, 8);
  StationWindow window;
  std::vector<Keyframe> keyframes = Keyframes(simulated.stations);
  for (size_t k = 0; k < 16; ++k) window.Add(keyframes[k]);
  window.Refine(simulated.eMc);
  Keyframe wrong = keyframes[16];
  wrong.station.cMo.translation() += Eigen::Vector3d(0.0, 0.02, 0.0);
  for (int k = 0; k < window.options().change_confirmations - 1; ++k) {
    EXPECT_EQ(window.Judge(wrong), WindowEvent::kSuspect);
  }
  EXPECT_EQ(window.Judge(keyframes[17]), WindowEvent::kConsistent);
  EXPECT_EQ(window.stations().size(), 16u);
  EXPECT_EQ(window.state().suspects.size(), 0u);
  EXPECT_EQ(window.changes(), 0);
  // A consistent station is close to its prediction.
  EXPECT_LT(window.Distance(keyframes[18]), window.options().change_chi2);
}

TEST(StationWindowTest, ARestoredWindowContinuesTheSame) {
  const sim::SimulatedStations simulated = Simulated(20, 9);
  const std::vector<Keyframe> keyframes = Keyframes(simulated.stations);
  StationWindow window;
  for (size_t k = 0; k < 14; ++k) window.Add(keyframes[k]);
  window.Refine(simulated.eMc);
  StationWindow restored(window.options(), false, window.state());
  for (size_t k = 14; k < keyframes.size(); ++k) {
    EXPECT_EQ(window.Judge(keyframes[k]), restored.Judge(keyframes[k]));
    window.Add(keyframes[k]);
    restored.Add(keyframes[k]);
    window.Refine(simulated.eMc);
    restored.Refine(simulated.eMc);
  }
  EXPECT_TRUE(PosesNear(window.refinement().eMc, restored.refinement().eMc, 0.0, 0.0));
}

// Marginalization: what leaves a full window, and what is absorbed without entering it, still
// counts, so that a window of 12 ends as certain as the refinement of all 40 stations.
TEST(StationWindowTest, StationsThatLeaveAFullWindowKeepTheirInformationInThePrior) {
  const sim::SimulatedStations simulated = Simulated(40, 10);
  const std::vector<Keyframe> keyframes = Keyframes(simulated.stations);
  const RefinementResult batch = RefineMaximumLikelihood(simulated.stations, simulated.eMc);
  ASSERT_TRUE(batch.converged);
  for (const bool marginalize : {true, false}) {
    StationWindowOptions options;
    options.capacity = 12;
    options.marginalize = marginalize;
    StationWindow window(options);
    for (size_t k = 0; k < keyframes.size(); ++k) {
      if (k % 4 == 3) {
        window.Absorb(keyframes[k]);  // a frame between keyframes
      } else {
        window.Add(keyframes[k]);
      }
      window.Refine(simulated.eMc);
    }
    ASSERT_TRUE(window.refinement().valid);
    const double trace_ratio =
        window.refinement().eMc_covariance.trace() / batch.eMc_covariance.trace();
    if (marginalize) {
      // 12 in the window and 28 in the prior (the 2 absorbed before the first refinement
      // waited for it; 4 s of data, forgotten by 13 % at most).
      EXPECT_EQ(window.stations().size(), 12u);
      EXPECT_TRUE(window.state().deferred.empty());
      EXPECT_GT(window.prior().stations, 0.87 * 28.0);
      EXPECT_LE(window.prior().stations, 28.0);
      EXPECT_LT(trace_ratio, 1.3);
      EXPECT_GT(trace_ratio, 0.8);
      EXPECT_TRUE(PosesNear(window.refinement().eMc, batch.eMc, 3e-4, 3e-4));
    } else {
      EXPECT_TRUE(window.prior().empty());
      EXPECT_GT(trace_ratio, 2.0);
    }
  }
}

TEST(StationWindowTest, StationsBeforeTheFirstRefinementWaitForItAndAChangeClearsThePrior) {
  const sim::SimulatedStations simulated = Simulated(30, 11);
  const std::vector<Keyframe> keyframes = Keyframes(simulated.stations);
  StationWindowOptions options;
  options.capacity = 10;
  options.min_stations_to_absorb = 8;
  options.sample_interval_s = 1e9;  // none joins the thin window...
  StationWindow window(options);
  window.Add(keyframes[2]);  // ... once it holds one
  window.Absorb(keyframes[0]);
  Keyframe wrong = keyframes[1];
  wrong.station.cMo.translation() += Eigen::Vector3d(0.0, 0.02, 0.0);  // a wrong detection
  window.Absorb(wrong);
  EXPECT_TRUE(window.prior().empty());  // nothing to linearize at yet
  EXPECT_EQ(window.state().deferred.size(), 2u);
  for (size_t k = 3; k < 10; ++k) window.Add(keyframes[k]);
  window.Refine(simulated.eMc);
  ASSERT_TRUE(window.refinement().valid);
  EXPECT_EQ(window.refinement().stations, 8);
  // The good one absorbed, the wrong one judged against the refinement and left out.
  EXPECT_DOUBLE_EQ(window.prior().stations, 1.0);
  EXPECT_TRUE(window.state().deferred.empty());
  for (size_t k = 10; k < 20; ++k) {
    window.Add(keyframes[k]);
    window.Refine(simulated.eMc);
  }
  EXPECT_GT(window.prior().stations, 0.9 * 9.0);  // and 8 that left the window
  window.RestartFrom(18);
  EXPECT_TRUE(window.prior().empty());
  EXPECT_EQ(window.stations().size(), 2u);
}

TEST(StationWindowTest, ARestoredWindowWithAPriorContinuesTheSame) {
  const sim::SimulatedStations simulated = Simulated(40, 12);
  const std::vector<Keyframe> keyframes = Keyframes(simulated.stations);
  StationWindowOptions options;
  options.capacity = 10;
  StationWindow window(options);
  for (size_t k = 0; k < 25; ++k) {
    window.Add(keyframes[k]);
    window.Refine(simulated.eMc);
  }
  ASSERT_FALSE(window.prior().empty());
  StationWindow restored(window.options(), false, window.state());
  for (size_t k = 25; k < keyframes.size(); ++k) {
    for (StationWindow* w : {&window, &restored}) {
      w->Add(keyframes[k]);
      w->Refine(simulated.eMc);
    }
  }
  EXPECT_TRUE(PosesNear(window.refinement().eMc, restored.refinement().eMc, 0.0, 0.0));
  EXPECT_EQ(window.prior().stations, restored.prior().stations);
}

// Stations one second apart, seen through a mount creeping at 1 deg and 1 mm a minute about and
// along oblique directions (`creeps` false: a fixed mount).
struct Creep {
  std::vector<Keyframe> keyframes;
  std::vector<Eigen::Isometry3d> eMc;  // the mount at each station
  Eigen::Matrix<double, 6, 1> rate;    // v (m/s), w (rad/s)
};

Creep Creeping(int count, std::uint32_t seed, bool creeps) {
  const sim::SimulatedStations simulated = Simulated(count, seed);
  Creep creep;
  creep.rate << 1e-3 / 60.0 * Eigen::Vector3d(1, 2, -1).normalized(),
      kDegree / 60.0 * Eigen::Vector3d(-2, 1, 1).normalized();
  if (!creeps) creep.rate.setZero();
  for (size_t k = 0; k < simulated.stations.size(); ++k) {
    const auto time_s = static_cast<double>(k);
    const Eigen::Isometry3d eMc = DriftedHandEye(simulated.eMc, creep.rate, time_s);
    Station station = simulated.stations[k];
    station.cMo = eMc.inverse() * simulated.eMc * station.cMo;
    creep.keyframes.push_back(Keyframe{station, time_s, static_cast<std::int64_t>(k)});
    creep.eMc.push_back(eMc);
  }
  return creep;
}

TEST(StationWindowTest, AFixedMountIsNotTakenForADrift) {
  for (std::uint32_t seed = 1; seed <= 10; ++seed) {
    const Creep fixed = Creeping(60, seed, false);
    StationWindow window;
    for (const Keyframe& keyframe : fixed.keyframes) {
      window.Add(keyframe);
      window.Refine(fixed.eMc.front());
    }
    ASSERT_TRUE(window.refinement().valid) << "seed " << seed;
    EXPECT_EQ(window.drifts(), 0) << "seed " << seed;
    EXPECT_FALSE(window.refinement().drifting);
    EXPECT_LT(window.refinement().drift_statistic, 40.0) << "seed " << seed;
  }
}

TEST(StationWindowTest, ACreepingMountIsModelledAsADriftAndFollowed) {
  std::vector<double> nees;
  for (std::uint32_t seed = 1; seed <= 10; ++seed) {
    const Creep creep = Creeping(60, seed, true);
    StationWindow window;
    StationWindow fixed_model([] {
      StationWindowOptions options;
      options.detect_drift = false;
      return options;
    }());
    for (const Keyframe& keyframe : creep.keyframes) {
      for (StationWindow* each : {&window, &fixed_model}) {
        each->Add(keyframe);
        each->Refine(creep.eMc.front());
      }
    }
    ASSERT_TRUE(window.refinement().valid) << "seed " << seed;
    EXPECT_EQ(window.drifts(), 1) << "seed " << seed;
    EXPECT_EQ(window.changes(), 0) << "seed " << seed;
    ASSERT_TRUE(window.drifting());
    const WindowRefinement& refined = window.refinement();
    EXPECT_TRUE(refined.drifting);
    // Stations older than the horizon left.
    EXPECT_GE(window.stations().front().time_s, 59.0 - window.options().drift_horizon_s);
    EXPECT_NEAR(refined.DriftRotationRate(), kDegree / 60.0,
                4.0 * refined.DriftRotationRateSigma());
    // The mount now, and honest bounds on it; the fixed model lags it.
    const Eigen::Isometry3d& now = creep.eMc.back();
    const Eigen::Isometry3d estimate = refined.HandEyeAt(59.0);
    Eigen::Matrix<double, 6, 1> error;
    error << now.translation() - estimate.translation(),
        RotationLog(now.linear() * estimate.linear().transpose());
    nees.push_back(error.dot(refined.eMc_covariance.ldlt().solve(error)));
    EXPECT_LT(RotationAngle(now.linear().transpose() * estimate.linear()),
              RotationAngle(now.linear().transpose() * fixed_model.refinement().eMc.linear()))
        << "seed " << seed;
  }
  std::sort(nees.begin(), nees.end());
  EXPECT_LT(nees[nees.size() / 2], 9.0);  // the median of chi-square with 6 degrees: 5.3
}

TEST(StationWindowTest, AThinWindowTakesInAStationEverySampleInterval) {
  const Creep fixed = Creeping(30, 5, false);
  StationWindowOptions options;
  options.sample_interval_s = 3.0;
  StationWindow window(options);
  for (const Keyframe& keyframe : fixed.keyframes) window.Absorb(keyframe);  // 1 s apart
  ASSERT_EQ(window.stations().size(), 10u);
  for (size_t k = 1; k < window.stations().size(); ++k) {
    EXPECT_DOUBLE_EQ(window.stations()[k].time_s - window.stations()[k - 1].time_s, 3.0);
  }
  EXPECT_EQ(window.state().deferred.size(), 20u);  // the others wait for a refinement
}

TEST(StationWindowTest, BadOptionsAndStatesAreRefused) {
  StationWindowOptions options;
  options.min_stations = 2;
  EXPECT_THROW(StationWindow{options}, InputError);
  options = {};
  options.capacity = -1;
  EXPECT_THROW(StationWindow{options}, InputError);
  options = {};
  options.change_confirmations = 0;
  EXPECT_THROW(StationWindow{options}, InputError);
  options = {};
  for (const double memory : {0.0, -1.0, std::nan("")}) {
    options.prior_memory_s = memory;
    EXPECT_THROW(StationWindow{options}, InputError) << memory;
  }
  options = {};
  options.refine_after_absorbed = 0;
  EXPECT_THROW(StationWindow{options}, InputError);
  options = {};
  options.max_deferred = -1;
  EXPECT_THROW(StationWindow{options}, InputError);
  options = {};
  options.min_stations_to_absorb = options.min_stations - 1;
  EXPECT_THROW(StationWindow{options}, InputError);
  options = {};
  options.fixed_chi2 = options.drift_chi2 + 1.0;
  EXPECT_THROW(StationWindow{options}, InputError);
  options = {};
  options.drift_confirmations = 0;
  EXPECT_THROW(StationWindow{options}, InputError);
  for (const double seconds : {-1.0, std::nan("")}) {
    options = {};
    options.drift_horizon_s = seconds;
    EXPECT_THROW(StationWindow{options}, InputError) << seconds;
    options = {};
    options.sample_interval_s = seconds;
    EXPECT_THROW(StationWindow{options}, InputError) << seconds;
  }
  options = {};
  options.capacity = 4;
  StationWindowState state;
  state.stations = Keyframes(Simulated(5, 10).stations);
  EXPECT_THROW(StationWindow(options, false, state), InputError);
  // Capacity 0 turns the stage off: nothing is kept, nothing refined.
  options.capacity = 0;
  StationWindow off(options);
  EXPECT_FALSE(off.enabled());
  off.Add(state.stations[0]);
  EXPECT_TRUE(off.stations().empty());
}

}  // namespace
}  // namespace eyeloop::calib
