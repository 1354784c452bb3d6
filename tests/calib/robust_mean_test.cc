#include "calib/robust_mean.h"

#include "test_utilities/eigen_compare.h"
#include "test_utilities/input_error.h"
#include "test_utilities/random_poses.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace eyeloop::calib {
namespace {

using test::MatricesNear;
using test::PosesNear;

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;

constexpr RotationParameterization kParameterizations[] = {RotationParameterization::kRollPitchYaw,
                                                           RotationParameterization::kAxisAngle};
constexpr LocationEstimator kEstimators[] = {LocationEstimator::kMean, LocationEstimator::kMedian,
                                             LocationEstimator::kHuberResidual,
                                             LocationEstimator::kHuberWeight};
constexpr LocationEstimator kRobustEstimators[] = {
    LocationEstimator::kMedian, LocationEstimator::kHuberResidual, LocationEstimator::kHuberWeight};

RobustMeanOptions Options(LocationEstimator estimator,
                          RotationParameterization rotation = RobustMeanOptions().rotation) {
  RobustMeanOptions options;
  options.estimator = estimator;
  options.rotation = rotation;
  return options;
}

std::string Describe(const RobustMeanOptions& options) {
  const char* rotation =
      options.rotation == RotationParameterization::kRollPitchYaw ? "rpy" : "axis-angle";
  const char* estimators[] = {"mean", "median", "huber-newton", "huber-irls"};
  return std::string(rotation) + " / " + estimators[static_cast<int>(options.estimator)];
}

/// |a - b| on the circle, in [0, pi].
double AngularDistance(double a, double b) { return std::abs(std::remainder(a - b, kTwoPi)); }

::testing::AssertionResult AnglesNear(double a, double b, double tolerance) {
  const double distance = AngularDistance(a, b);
  if (distance <= tolerance) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "angles " << a << " and " << b << " are " << distance
                                       << " rad apart on the circle > tolerance " << tolerance;
}

double SortedMedian(std::vector<double> samples) {
  std::sort(samples.begin(), samples.end());
  const size_t n = samples.size();
  return n % 2 == 1 ? samples[n / 2] : 0.5 * (samples[n / 2 - 1] + samples[n / 2]);
}

/// 80 samples N(0, 1) and 20 gross outliers N(50, 1).
std::vector<double> ContaminatedSamples(std::mt19937& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<double> samples;
  for (int i = 0; i < 80; ++i) samples.push_back(normal(rng));
  for (int i = 0; i < 20; ++i) samples.push_back(50.0 + normal(rng));
  std::shuffle(samples.begin(), samples.end(), rng);
  return samples;
}

/// aMb turned and shifted in frame b by seeded noise: a rotation vector with independent
/// N(0, angle_sigma^2) coordinates (rad), a translation with N(0, distance_sigma^2) (m).
Eigen::Isometry3d Perturbed(const Eigen::Isometry3d& aMb, std::mt19937& rng, double angle_sigma,
                            double distance_sigma) {
  std::normal_distribution<double> normal(0.0, 1.0);
  const Eigen::Vector3d rotation_vector{normal(rng), normal(rng), normal(rng)};
  const Eigen::Vector3d shift{normal(rng), normal(rng), normal(rng)};
  Eigen::Isometry3d bMn = Eigen::Isometry3d::Identity();
  const double angle = angle_sigma * rotation_vector.norm();
  bMn.linear() = Eigen::AngleAxisd(angle, rotation_vector.normalized()).toRotationMatrix();
  bMn.translation() = distance_sigma * shift;
  return aMb * bMn;
}

Eigen::Isometry3d FromRotation(const Eigen::Matrix3d& aRb, const Eigen::Vector3d& atb) {
  Eigen::Isometry3d aMb = Eigen::Isometry3d::Identity();
  aMb.linear() = aRb;
  aMb.translation() = atb;
  return aMb;
}

Eigen::Matrix3d RollPitchYawRotation(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// ---------------------------------------------------------------------------------------------
// Scalar location
// ---------------------------------------------------------------------------------------------

TEST(RobustMeanTest, MeanMedianAndScaleOfSmallSamples) {
  const std::vector<double> even = {3.0, 1.0, 2.0, 10.0};
  const LocationEstimate mean = EstimateLocation(even, Options(LocationEstimator::kMean));
  EXPECT_DOUBLE_EQ(mean.location, 4.0);
  EXPECT_EQ(mean.iterations, 0);
  const LocationEstimate median = EstimateLocation(even, Options(LocationEstimator::kMedian));
  EXPECT_DOUBLE_EQ(median.location, 2.5);
  // |x - 2.5| = 0.5, 1.5, 0.5, 7.5: MAD = 1.
  EXPECT_DOUBLE_EQ(median.scale, 1.483);
  EXPECT_DOUBLE_EQ(EstimateLocation({5.0, 1.0, 3.0}, Options(LocationEstimator::kMedian)).location,
                   3.0);
}

TEST(RobustMeanTest, ScaleEstimatesTheStandardDeviationOfNormalSamples) {
  std::mt19937 rng(3);
  std::normal_distribution<double> normal(1.0, 0.3);
  std::vector<double> samples(20000);
  for (double& sample : samples) sample = normal(rng);
  for (LocationEstimator estimator : kEstimators) {
    const LocationEstimate estimate = EstimateLocation(samples, Options(estimator));
    EXPECT_NEAR(estimate.location, 1.0, 0.01);
    EXPECT_NEAR(estimate.scale, 0.3, 0.01);
  }
}

TEST(RobustMeanTest, HuberMethodsAgreeSolveTheEstimatingEquationAndResistOutliers) {
  std::mt19937 rng(5);
  const std::vector<double> samples = ContaminatedSamples(rng);
  const LocationEstimate newton =
      EstimateLocation(samples, Options(LocationEstimator::kHuberResidual));
  const LocationEstimate irls = EstimateLocation(samples, Options(LocationEstimator::kHuberWeight));
  EXPECT_TRUE(newton.converged);
  EXPECT_TRUE(irls.converged);
  EXPECT_GT(irls.iterations, 0);
  // sum psi is piecewise linear in T: Newton's step lands on the root once T is in the right
  // piece, so it takes a few steps (a first step, a landing, a zero step); IRLS converges linearly.
  EXPECT_GT(newton.iterations, 0);
  EXPECT_LE(newton.iterations, 6);
  EXPECT_LT(newton.iterations, irls.iterations);
  EXPECT_NEAR(newton.location, irls.location, 1e-9);

  // Both solve sum psi((x_i - T) / S0) = 0 with S0 = 1.483 MAD around the median (eq. 3.16).
  const double median = SortedMedian(samples);
  std::vector<double> deviations;
  for (double sample : samples) deviations.push_back(std::abs(sample - median));
  const double scale0 = 1.483 * SortedMedian(deviations);
  double sum_psi = 0.0;
  for (double sample : samples)
    sum_psi += std::clamp((sample - irls.location) / scale0, -1.345, 1.345);
  EXPECT_NEAR(sum_psi, 0.0, 1e-9);

  // The mean is dragged to about 10 by the 20% one-sided outliers; Huber's estimate moves by
  // about k S0 * 20 / 80 / (fraction of clean samples inside k S0), some 0.6; the median less.
  const double mean = EstimateLocation(samples, Options(LocationEstimator::kMean)).location;
  EXPECT_GT(mean, 8.0);
  EXPECT_LT(std::abs(irls.location), 1.0);
  EXPECT_LT(std::abs(EstimateLocation(samples, Options(LocationEstimator::kMedian)).location), 0.5);
  // Huber is neither the mean nor the median.
  EXPECT_GT(std::abs(irls.location - median), 1e-3);
}

TEST(RobustMeanTest, ZeroMadReturnsTheMedian) {
  const std::vector<double> equal(7, 2.5);
  // Five of eight equal: MAD = 0 though the samples differ.
  const std::vector<double> mostly_equal = {1.0, 7.0, 1.0, 1.0, -4.0, 1.0, 30.0, 1.0};
  for (LocationEstimator estimator : kRobustEstimators) {
    SCOPED_TRACE(Describe(Options(estimator)));
    const LocationEstimate all = EstimateLocation(equal, Options(estimator));
    EXPECT_EQ(all.location, 2.5);
    EXPECT_EQ(all.scale, 0.0);
    EXPECT_EQ(all.iterations, 0);
    EXPECT_TRUE(all.converged);
    const LocationEstimate most = EstimateLocation(mostly_equal, Options(estimator));
    EXPECT_EQ(most.location, 1.0);
    EXPECT_EQ(most.scale, 0.0);
    EXPECT_TRUE(most.converged);
  }
  EXPECT_DOUBLE_EQ(EstimateLocation(mostly_equal, Options(LocationEstimator::kMean)).location,
                   4.75);
}

TEST(RobustMeanTest, IterationLimitIsReportedAsNotConverged) {
  std::mt19937 rng(8);
  const std::vector<double> samples = ContaminatedSamples(rng);
  for (LocationEstimator estimator :
       {LocationEstimator::kHuberResidual, LocationEstimator::kHuberWeight}) {
    RobustMeanOptions options = Options(estimator);
    options.max_iterations = 1;
    options.tolerance = 0.0;
    const LocationEstimate estimate = EstimateLocation(samples, options);
    EXPECT_FALSE(estimate.converged);
    EXPECT_EQ(estimate.iterations, 1);
  }
}

TEST(RobustMeanTest, BadInputThrows) {
  const RobustMeanOptions options;
  EXPECT_TRUE(eyeloop::test::ThrowsInputErrorMentioning([&] { EstimateLocation({}, options); },
                                                        "no samples"));
  EXPECT_TRUE(eyeloop::test::ThrowsInputErrorMentioning([&] { CircularLocation({}, options); },
                                                        "no samples"));
  EXPECT_TRUE(eyeloop::test::ThrowsInputErrorMentioning([&] { MeanTransform({}, options); },
                                                        "no transforms"));
  const std::vector<double> with_nan = {1.0, 2.0, std::nan("")};
  EXPECT_TRUE(eyeloop::test::ThrowsInputErrorMentioning(
      [&] { EstimateLocation(with_nan, options); }, "sample 2"));
  Eigen::Isometry3d bad = Eigen::Isometry3d::Identity();
  bad.translation().x() = std::numeric_limits<double>::infinity();
  const std::vector<Eigen::Isometry3d> with_infinity = {Eigen::Isometry3d::Identity(), bad};
  EXPECT_TRUE(eyeloop::test::ThrowsInputErrorMentioning(
      [&] { MeanTransform(with_infinity, options); }, "transform 1"));
  RobustMeanOptions no_iterations;
  no_iterations.max_iterations = 0;
  EXPECT_TRUE(eyeloop::test::ThrowsInputErrorMentioning(
      [&] { EstimateLocation({1.0}, no_iterations); }, "max_iterations"));
  RobustMeanOptions zero_k;
  zero_k.huber_k = 0.0;
  EXPECT_TRUE(eyeloop::test::ThrowsInputErrorMentioning([&] { EstimateLocation({1.0}, zero_k); },
                                                        "huber_k"));
}

// ---------------------------------------------------------------------------------------------
// Angles
// ---------------------------------------------------------------------------------------------

/// `count` angles center + N(0, sigma^2), given in [0, 2pi) (`unsigned_range`) or (-pi, pi].
std::vector<double> AngleCluster(std::mt19937& rng, double center, double sigma, int count,
                                 bool unsigned_range) {
  std::normal_distribution<double> normal(0.0, sigma);
  std::vector<double> angles;
  for (int i = 0; i < count; ++i) {
    const double signed_angle = std::remainder(center + normal(rng), kTwoPi);
    angles.push_back(unsigned_range && signed_angle < 0.0 ? signed_angle + kTwoPi : signed_angle);
  }
  return angles;
}

TEST(RobustMeanTest, CircularLocationHandlesClustersSplitByEitherInterval) {
  std::mt19937 rng(13);
  struct Case {
    const char* name;
    double center;
    bool unsigned_range;
  };
  // Near 0 given in [0, 2pi): half the angles just below 2pi. Near pi given in (-pi, pi]: half
  // just above -pi. Near 2pi given in [0, 2pi): not split, must come back as -0.3.
  const Case cases[] = {{"near 0", 0.0, true}, {"near pi", kPi, false}, {"near 2pi", -0.3, true}};
  for (const Case& c : cases) {
    const std::vector<double> angles = AngleCluster(rng, c.center, 0.05, 60, c.unsigned_range);
    for (LocationEstimator estimator : kEstimators) {
      SCOPED_TRACE(std::string(c.name) + ", " + Describe(Options(estimator)));
      const LocationEstimate estimate = CircularLocation(angles, Options(estimator));
      EXPECT_TRUE(AnglesNear(estimate.location, c.center, 0.03));
      EXPECT_GT(estimate.location, -kPi);
      EXPECT_LE(estimate.location, kPi);
      EXPECT_NEAR(estimate.scale, 0.05, 0.03);
    }
  }
  // The same angles shifted by whole turns give the same location.
  std::vector<double> angles = AngleCluster(rng, 0.0, 0.05, 60, true);
  const double location = CircularLocation(angles, RobustMeanOptions()).location;
  for (double& angle : angles) angle += 4.0 * kTwoPi;
  EXPECT_NEAR(CircularLocation(angles, RobustMeanOptions()).location, location, 1e-9);
}

TEST(RobustMeanTest, CircularHuberResistsOneSidedOutliersAcrossTheWrap) {
  std::mt19937 rng(17);
  std::vector<double> angles = AngleCluster(rng, 0.0, 0.02, 80, true);
  std::uniform_real_distribution<double> outlier(1.0, 2.0);
  for (int i = 0; i < 20; ++i) angles.push_back(outlier(rng));
  EXPECT_GT(
      AngularDistance(CircularLocation(angles, Options(LocationEstimator::kMean)).location, 0.0),
      0.2);
  const double newton =
      CircularLocation(angles, Options(LocationEstimator::kHuberResidual)).location;
  const double irls = CircularLocation(angles, Options(LocationEstimator::kHuberWeight)).location;
  EXPECT_NEAR(newton, irls, 1e-9);
  for (LocationEstimator estimator : kRobustEstimators) {
    SCOPED_TRACE(Describe(Options(estimator)));
    EXPECT_TRUE(AnglesNear(CircularLocation(angles, Options(estimator)).location, 0.0, 0.02));
  }
}

// ---------------------------------------------------------------------------------------------
// Transforms
// ---------------------------------------------------------------------------------------------

TEST(RobustMeanTest, IdenticalTransformsReturnThemselves) {
  std::mt19937 rng(19);
  const Eigen::Vector3d atb(0.3, -0.2, 1.1);
  const Eigen::Vector3d axis = Eigen::Vector3d(1.0, -2.0, 0.5).normalized();
  const std::vector<Eigen::Isometry3d> poses = {
      Eigen::Isometry3d::Identity(),
      test::RandomPose(rng, kPi, 1.0),
      test::RandomPose(rng, kPi, 1.0),
      FromRotation(Eigen::AngleAxisd(kPi, axis).toRotationMatrix(), atb),
      FromRotation(RollPitchYawRotation(0.4, kPi / 2.0, -1.0), atb),
      FromRotation(RollPitchYawRotation(-2.0, -kPi / 2.0 + 1e-4, 3.0), atb),
  };
  for (const Eigen::Isometry3d& aMb : poses) {
    const std::vector<Eigen::Isometry3d> copies(5, aMb);
    for (RotationParameterization rotation : kParameterizations) {
      for (LocationEstimator estimator : kEstimators) {
        SCOPED_TRACE(Describe(Options(estimator, rotation)));
        const MeanTransformResult mean = MeanTransform(copies, Options(estimator, rotation));
        EXPECT_TRUE(MatricesNear(mean.aMb.matrix(), aMb.matrix(), 1e-12));
        EXPECT_TRUE(mean.converged);
      }
    }
  }
}

// Rotations whose components straddle the intervals' ends: in roll-pitch-yaw, roll near pi and
// yaw near 0; in axis-angle, angles about one axis near 0 (a rotation of -d about n is (d, -n),
// i.e. 2pi - d about n) and near 2pi.
TEST(RobustMeanTest, MeanRotationHandlesWrapAround) {
  std::mt19937 rng(23);
  std::normal_distribution<double> normal(0.0, 1.0);
  const Eigen::Vector3d axis = Eigen::Vector3d(0.2, -0.5, 1.0).normalized();
  struct Case {
    const char* name;
    std::function<Eigen::Matrix3d()> sample;
    Eigen::Matrix3d truth;
  };
  const std::vector<Case> cases = {
      {"roll near pi, yaw near 0",
       [&] {
         const double roll = kPi + 0.03 * normal(rng);
         return RollPitchYawRotation(roll, 0.3, 0.03 * normal(rng));
       },
       RollPitchYawRotation(kPi, 0.3, 0.0)},
      {"angle near 0",
       [&] { return Eigen::AngleAxisd(0.01 + 0.03 * normal(rng), axis).toRotationMatrix(); },
       Eigen::AngleAxisd(0.01, axis).toRotationMatrix()},
      {"angle near 2pi",
       [&] {
         return Eigen::AngleAxisd(kTwoPi - 0.05 + 0.03 * normal(rng), axis).toRotationMatrix();
       },
       Eigen::AngleAxisd(-0.05, axis).toRotationMatrix()},
  };
  for (const Case& c : cases) {
    std::vector<Eigen::Isometry3d> estimates;
    for (int i = 0; i < 100; ++i)
      estimates.push_back(FromRotation(c.sample(), Eigen::Vector3d::Zero()));
    for (RotationParameterization rotation : kParameterizations) {
      for (LocationEstimator estimator : kEstimators) {
        SCOPED_TRACE(std::string(c.name) + ", " + Describe(Options(estimator, rotation)));
        const MeanTransformResult mean = MeanTransform(estimates, Options(estimator, rotation));
        EXPECT_TRUE(PosesNear(mean.aMb, FromRotation(c.truth, Eigen::Vector3d::Zero()), 0.01, 0.0));
      }
    }
  }
}

// The axis-angle sign ambiguity at pi: (pi - e, n) and (pi - e, -n) = (pi + e, n) are 2e apart
// and their mean is (pi, n). Keeping the folded angles (RR-3507's variance choice) would give
// pi - e, e away.
TEST(RobustMeanTest, AxisAngleResolvesTheSignAmbiguityAtPi) {
  const double e = 0.01;
  const Eigen::Vector3d axis = Eigen::Vector3d(0.6, -0.3, 0.74).normalized();
  std::vector<Eigen::Isometry3d> estimates;
  for (int i = 0; i < 10; ++i) {
    const Eigen::Vector3d signed_axis = i % 2 == 0 ? axis : Eigen::Vector3d(-axis);
    estimates.push_back(FromRotation(Eigen::AngleAxisd(kPi - e, signed_axis).toRotationMatrix(),
                                     Eigen::Vector3d::Zero()));
  }
  const Eigen::Isometry3d truth =
      FromRotation(Eigen::AngleAxisd(kPi, axis).toRotationMatrix(), Eigen::Vector3d::Zero());
  for (LocationEstimator estimator : kEstimators) {
    SCOPED_TRACE(Describe(Options(estimator)));
    EXPECT_TRUE(PosesNear(MeanTransform(estimates, Options(estimator)).aMb, truth, 1e-9, 0.0));
  }
  // Roll-pitch-yaw has no such ambiguity but averages the angles, not the rotations: within e.
  for (LocationEstimator estimator : kEstimators) {
    SCOPED_TRACE(Describe(Options(estimator, RotationParameterization::kRollPitchYaw)));
    EXPECT_TRUE(PosesNear(
        MeanTransform(estimates, Options(estimator, RotationParameterization::kRollPitchYaw)).aMb,
        truth, e, 0.0));
  }
}

// Noisy estimates of a rotation of exactly pi (half of them come out with the axis flipped) and
// of rotations at the roll-pitch-yaw singularity.
TEST(RobustMeanTest, NoisyRotationsAtPiAndAtTheSingularityAverageToTruth) {
  std::mt19937 rng(29);
  const Eigen::Vector3d atb(0.1, 0.2, 0.3);
  const std::vector<Eigen::Isometry3d> truths = {
      FromRotation(
          Eigen::AngleAxisd(kPi, Eigen::Vector3d(1.0, 1.0, -0.5).normalized()).toRotationMatrix(),
          atb),
      FromRotation(RollPitchYawRotation(0.4, kPi / 2.0 - 1e-3, -1.0), atb),
      FromRotation(RollPitchYawRotation(2.5, -kPi / 2.0 + 1e-3, 0.7), atb),
  };
  for (const Eigen::Isometry3d& truth : truths) {
    std::vector<Eigen::Isometry3d> estimates;
    for (int i = 0; i < 200; ++i) estimates.push_back(Perturbed(truth, rng, 0.01, 0.0));
    for (RotationParameterization rotation : kParameterizations) {
      for (LocationEstimator estimator : kEstimators) {
        SCOPED_TRACE(Describe(Options(estimator, rotation)));
        // The mean of 200 samples of 0.01 rad per axis errs by about 0.0012 rad.
        EXPECT_TRUE(PosesNear(MeanTransform(estimates, Options(estimator, rotation)).aMb, truth,
                              0.004, 1e-12));
      }
    }
  }
}

/// A pose whose rotation angle is uniform in [min_angle, pi] about a uniform axis and whose
/// translation has norm up to 1 m.
Eigen::Isometry3d RandomTruth(std::mt19937& rng, double min_angle) {
  std::uniform_real_distribution<double> angle(min_angle, kPi);
  const Eigen::Matrix3d rotation = test::RandomRotation(rng, angle(rng));
  return FromRotation(rotation, test::RandomPose(rng, 0.0, 1.0).translation());
}

// Angles from 0.1 rad up: nearer the identity axis-angle averaging loses accuracy (next test).
TEST(RobustMeanTest, NoisyTransformsAverageToTruth) {
  std::mt19937 rng(31);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::Isometry3d truth = RandomTruth(rng, 0.1);
    std::vector<Eigen::Isometry3d> estimates;
    for (int i = 0; i < 200; ++i) estimates.push_back(Perturbed(truth, rng, 0.01, 0.001));
    for (RotationParameterization rotation : kParameterizations) {
      for (LocationEstimator estimator : kEstimators) {
        SCOPED_TRACE("trial " + std::to_string(trial) + ", " +
                     Describe(Options(estimator, rotation)));
        const MeanTransformResult mean = MeanTransform(estimates, Options(estimator, rotation));
        EXPECT_TRUE(mean.converged);
        // Standard errors: about 0.0012 rad and 0.12 mm; the tolerances are about 3.5 of them.
        EXPECT_TRUE(PosesNear(mean.aMb, truth, 0.004, 0.0004));
      }
    }
  }
}

// A rotation angle comparable to the noise leaves the axis poorly defined, and averaging the
// axis and the angle apart is then biased (the mean of |theta_i| exceeds |mean rotation|): with
// 0.01 rad noise, truths of 0.005 to 0.03 rad err by 0.003 to 0.006 rad on average in
// axis-angle, against 0.0012 in roll-pitch-yaw, whose angles near 0 are nearly linear.
TEST(RobustMeanTest, NearTheIdentityRollPitchYawStaysAccurateAndAxisAngleDegradesBoundedly) {
  std::mt19937 rng(47);
  for (double angle : {0.0, 0.005, 0.015, 0.03}) {
    const Eigen::Isometry3d truth =
        FromRotation(test::RandomRotation(rng, angle), Eigen::Vector3d::Zero());
    std::vector<Eigen::Isometry3d> estimates;
    for (int i = 0; i < 200; ++i) estimates.push_back(Perturbed(truth, rng, 0.01, 0.0));
    for (LocationEstimator estimator : kEstimators) {
      SCOPED_TRACE("angle " + std::to_string(angle) + ", " + Describe(Options(estimator)));
      EXPECT_TRUE(PosesNear(
          MeanTransform(estimates, Options(estimator, RotationParameterization::kRollPitchYaw)).aMb,
          truth, 0.004, 1e-12));
      EXPECT_TRUE(PosesNear(MeanTransform(estimates, Options(estimator)).aMb, truth, 0.015, 1e-12));
    }
  }
}

TEST(RobustMeanTest, RobustEstimatorsResistTwentyPercentGrossOutliers) {
  std::mt19937 rng(37);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::Isometry3d truth = RandomTruth(rng, 0.1);
    std::vector<Eigen::Isometry3d> estimates;
    for (int i = 0; i < 160; ++i) estimates.push_back(Perturbed(truth, rng, 0.01, 0.001));
    // Gross outliers: half anywhere, half a coherent wrong solution 1 rad and 0.2 m away.
    const Eigen::Matrix3d bias_rotation = test::RandomRotation(rng, 1.0);
    const Eigen::Isometry3d bias =
        FromRotation(bias_rotation, test::RandomRotation(rng, kPi) * Eigen::Vector3d(0.2, 0, 0));
    for (int i = 0; i < 20; ++i) estimates.push_back(truth * test::RandomPose(rng, kPi, 0.5));
    for (int i = 0; i < 20; ++i) estimates.push_back(Perturbed(truth * bias, rng, 0.1, 0.02));
    std::shuffle(estimates.begin(), estimates.end(), rng);
    for (RotationParameterization rotation : kParameterizations) {
      SCOPED_TRACE("trial " + std::to_string(trial));
      const MeanTransformResult mean =
          MeanTransform(estimates, Options(LocationEstimator::kMean, rotation));
      EXPECT_FALSE(PosesNear(mean.aMb, truth, 0.05, 0.01));
      const Eigen::Isometry3d newton =
          MeanTransform(estimates, Options(LocationEstimator::kHuberResidual, rotation)).aMb;
      const Eigen::Isometry3d irls =
          MeanTransform(estimates, Options(LocationEstimator::kHuberWeight, rotation)).aMb;
      EXPECT_TRUE(MatricesNear(newton.matrix(), irls.matrix(), 1e-9));
      // One-sided outliers bias Huber by about k S0 times their share: within 0.015 rad, 2 mm.
      for (LocationEstimator estimator : kRobustEstimators) {
        SCOPED_TRACE(Describe(Options(estimator, rotation)));
        EXPECT_TRUE(PosesNear(MeanTransform(estimates, Options(estimator, rotation)).aMb, truth,
                              0.015, 0.002));
      }
    }
  }
}

TEST(RobustMeanTest, MoreThanHalfIdenticalTransformsAreReturnedByRobustEstimators) {
  std::mt19937 rng(41);
  const Eigen::Isometry3d repeated = test::RandomPose(rng, kPi, 1.0);
  std::vector<Eigen::Isometry3d> estimates(6, repeated);
  for (int i = 0; i < 3; ++i) estimates.push_back(repeated * test::RandomPose(rng, 1.0, 0.5));
  for (RotationParameterization rotation : kParameterizations) {
    for (LocationEstimator estimator : kRobustEstimators) {
      SCOPED_TRACE(Describe(Options(estimator, rotation)));
      EXPECT_TRUE(MatricesNear(MeanTransform(estimates, Options(estimator, rotation)).aMb.matrix(),
                               repeated.matrix(), 1e-12));
    }
    EXPECT_FALSE(
        PosesNear(MeanTransform(estimates, Options(LocationEstimator::kMean, rotation)).aMb,
                  repeated, 1e-3, 1e-3));
  }
}

TEST(RobustMeanTest, IterationLimitMakesTheTransformNotConverged) {
  std::mt19937 rng(43);
  const Eigen::Isometry3d truth = test::RandomPose(rng, kPi, 1.0);
  std::vector<Eigen::Isometry3d> estimates;
  for (int i = 0; i < 50; ++i) estimates.push_back(Perturbed(truth, rng, 0.01, 0.001));
  RobustMeanOptions options = Options(LocationEstimator::kHuberWeight);
  options.max_iterations = 1;
  options.tolerance = 0.0;
  EXPECT_FALSE(MeanTransform(estimates, options).converged);
}

TEST(RobustMeanTest, AxesSpreadOverTheSphereThrow) {
  std::vector<Eigen::Isometry3d> estimates;
  for (int j = 0; j < 3; ++j) {
    estimates.push_back(
        FromRotation(Eigen::AngleAxisd(1.0, Eigen::Vector3d::Unit(j)).toRotationMatrix(),
                     Eigen::Vector3d::Zero()));
  }
  EXPECT_TRUE(eyeloop::test::ThrowsInputErrorMentioning(
      [&] { MeanTransform(estimates, Options(LocationEstimator::kMedian)); }, "axis is zero"));
}

TEST(RobustMeanTest, ParsesCommandLineNames) {
  EXPECT_EQ(ParseRotationParameterization("rpy"), RotationParameterization::kRollPitchYaw);
  EXPECT_EQ(ParseRotationParameterization("axis-angle"), RotationParameterization::kAxisAngle);
  EXPECT_EQ(ParseLocationEstimator("mean"), LocationEstimator::kMean);
  EXPECT_EQ(ParseLocationEstimator("median"), LocationEstimator::kMedian);
  EXPECT_EQ(ParseLocationEstimator("huber-newton"), LocationEstimator::kHuberResidual);
  EXPECT_EQ(ParseLocationEstimator("huber-irls"), LocationEstimator::kHuberWeight);
  EXPECT_TRUE(
      eyeloop::test::ThrowsInputErrorMentioning([] { ParseRotationParameterization("quaternion"); },
                                                "\"quaternion\" (valid choices: rpy, axis-angle)"));
  EXPECT_TRUE(eyeloop::test::ThrowsInputErrorMentioning(
      [] { ParseLocationEstimator("Mean"); },
      "\"Mean\" (valid choices: mean, median, huber-newton, huber-irls)"));
}

}  // namespace
}  // namespace eyeloop::calib
