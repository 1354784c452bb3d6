#include "servo/decay_fit.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace eyeloop::servo {
namespace {

TEST(DecayFitTest, AnExactExponentialHasItsRateAndNoDeviation) {
  std::vector<double> t, e;
  for (int k = 0; k < 300; ++k) {
    t.push_back(k / 30.0);
    e.push_back(0.2 * std::exp(-1.3 * t.back()));
  }
  const DecayFit fit = FitExponentialDecay(t, e, 1.3);
  EXPECT_GT(fit.samples, 50);
  EXPECT_NEAR(fit.rate_per_s, 1.3, 1e-9);
  EXPECT_LT(fit.relative_rate_error, 1e-9);
  EXPECT_LT(fit.max_log_deviation, 1e-9);
  EXPECT_LT(fit.rms_log_deviation, 1e-9);
}

TEST(DecayFitTest, TheNoiseFloorAndASmoothStartAreOutsideTheWindow) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 1e-5);
  std::vector<double> t, e;
  for (int k = 0; k < 600; ++k) {
    t.push_back(k / 30.0);
    // A smooth start (slow for the first 0.3 s), then exp(-t), then a floor at 1e-5.
    const double start = t.back() < 0.3 ? 1.0 - 0.5 * t.back() : 0.85 * std::exp(-(t.back() - 0.3));
    e.push_back(std::abs(0.1 * start + noise(rng)) + 1e-5);
  }
  const DecayFit fit = FitExponentialDecay(t, e, 1.0);
  EXPECT_LT(fit.relative_rate_error, 0.02);
  EXPECT_LT(fit.max_log_deviation, 0.05);
}

TEST(DecayFitTest, ADecayThatIsNotExponentialShows) {
  std::vector<double> t, e;
  for (int k = 0; k < 300; ++k) {
    t.push_back(k / 30.0);
    e.push_back(std::max(1e-6, 0.1 * (1.0 - t.back() / 5.0)));  // linear
  }
  const DecayFit fit = FitExponentialDecay(t, e, 1.0);
  EXPECT_GT(fit.max_log_deviation, 0.3);
  EXPECT_GT(fit.rms_log_deviation, 0.1);
}

TEST(DecayFitTest, TooFewSamplesGiveNoFit) {
  EXPECT_EQ(FitExponentialDecay({0.0, 1.0}, {1.0, 0.3}, 1.0).samples, 0);
  EXPECT_EQ(FitExponentialDecay({}, {}, 1.0).samples, 0);
}

}  // namespace
}  // namespace eyeloop::servo
