#include "servo/control_law.h"

#include "core/input_error.h"
#include "core/internal_error.h"
#include "core/numerical_error.h"
#include "core/rotation.h"
#include "servo/interaction_matrix.h"
#include "test_utilities/eigen_compare.h"
#include "test_utilities/random_poses.h"

#include <gtest/gtest.h>
#include <visp3/core/vpColVector.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/visual_features/vpFeatureThetaU.h>
#include <visp3/visual_features/vpFeatureTranslation.h>
#include <visp3/vs/vpAdaptiveGain.h>
#include <visp3/vs/vpServo.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace eyeloop::servo {
namespace {

using test::MatricesNear;
using test::Pose;
using test::Rot;

constexpr double kInfinity = std::numeric_limits<double>::infinity();

vpHomogeneousMatrix ToVisp(const Eigen::Isometry3d& aMb) {
  vpHomogeneousMatrix out;
  for (unsigned i = 0; i < 4; ++i) {
    for (unsigned j = 0; j < 4; ++j) out[i][j] = aMb.matrix()(i, j);
  }
  return out;
}

Vector6d FromVisp(const vpColVector& v) {
  Vector6d out;
  for (unsigned i = 0; i < 6; ++i) out(i) = v[i];
  return out;
}

ControlLawOptions Unsaturated(double lambda) {
  ControlLawOptions options;
  options.gain.lambda = lambda;
  options.max_linear_velocity_m_s = kInfinity;
  options.max_angular_velocity_rad_s = kInfinity;
  return options;
}

const Eigen::Isometry3d& DesiredPose() {
  static const Eigen::Isometry3d cdMo = Pose(Eigen::Matrix3d::Identity(), {0.0, 0.0, 0.5});
  return cdMo;
}

// A current pose far from the desired one: 0.9 rad and 0.3 m off.
Eigen::Isometry3d FarPose() { return Pose(Rot(0.9, {0.2, -0.5, 1.0}), {0.12, -0.18, 0.75}); }

// The camera pose after moving for dt with the twist (v, w) in frame c held constant, to first
// order: the target seen from the new camera c' is c'Mo = inv(cMc') * cMo.
Eigen::Isometry3d MoveCamera(const Eigen::Isometry3d& cMo, const Vector6d& c_twist, double dt) {
  const Eigen::Isometry3d cMc_next =
      Pose(eyeloop::RotationExp(dt * c_twist.tail<3>()), dt * c_twist.head<3>());
  return cMc_next.inverse() * cMo;
}

// ViSP's PBVS task on the same features: vpFeatureTranslation(cMo) regulated to cdMo and
// vpFeatureThetaU(cdRc) regulated to zero, eye-in-hand, L at the current features, L^+.
struct VispPbvs {
  vpFeatureTranslation translation{vpFeatureTranslation::cMo};
  vpFeatureTranslation desired_translation{vpFeatureTranslation::cMo};
  vpFeatureThetaU thetau{vpFeatureThetaU::cdRc};
  vpServo task;

  explicit VispPbvs(const Eigen::Isometry3d& cdMo) {
    desired_translation.buildFrom(ToVisp(cdMo));
    task.setServo(vpServo::EYEINHAND_CAMERA);
    task.setInteractionMatrixType(vpServo::CURRENT, vpServo::PSEUDO_INVERSE);
    task.addFeature(translation, desired_translation);
    task.addFeature(thetau);
  }
  void Update(const Eigen::Isometry3d& cMo, const Eigen::Isometry3d& cdMo) {
    translation.buildFrom(ToVisp(cMo));
    thetau.buildFrom(ToVisp(cdMo * cMo.inverse()));
  }
};

TEST(ControlLawTest, PbvsStepMatchesVispServo) {
  std::mt19937 rng(31);
  for (int trial = 0; trial < 6; ++trial) {
    const Eigen::Isometry3d cMo = test::RandomPose(rng, 2.0, 0.3) * DesiredPose();
    VispPbvs visp(DesiredPose());
    visp.task.setLambda(0.7);
    visp.Update(cMo, DesiredPose());
    const Vector6d expected = FromVisp(visp.task.computeControlLaw());

    TaskFunctionLaw law(Unsaturated(0.7));
    const PoseFeatures features = ComputePoseFeatures(cMo, DesiredPose());
    const TaskFunctionLaw::Output output = law.Compute(features.error, features.interaction, 0.0);
    EXPECT_TRUE(MatricesNear(output.camera_twist, expected, 1e-12)) << "trial " << trial;
    EXPECT_EQ(output.task_rank, 6);
    EXPECT_EQ(output.gain, 0.7);
    EXPECT_FALSE(output.saturated);
  }
}

TEST(ControlLawTest, AdaptiveGainMatchesVispAdaptiveGain) {
  for (const auto& [zero, infinity, slope] :
       {std::tuple{4.0, 0.4, 30.0}, std::tuple{2.0, 0.5, 1.0}, std::tuple{1.5, 1.5, 5.0}}) {
    GainOptions options;
    options.adaptive = true;
    options.lambda_zero = zero;
    options.lambda_infinity = infinity;
    options.slope_at_zero = slope;
    const vpAdaptiveGain visp(zero, infinity, slope);
    for (const double x : {0.0, 1e-4, 0.01, 0.05, 0.1, 0.5, 1.0, 10.0, 1e3}) {
      EXPECT_NEAR(Gain(options, x), visp.value_const(x), 1e-14) << "x " << x;
    }
    EXPECT_NEAR(Gain(options, 0.0), zero, 1e-15);
    EXPECT_NEAR(Gain(options, 1e6), infinity, 1e-15);
  }
  GainOptions constant;
  constant.lambda = 0.8;
  EXPECT_EQ(Gain(constant, 123.0), 0.8);
}

// vpServo evaluates the adaptive gain at ||L^+ e||_inf, not at ||e||_inf. In the pose below
// ||e||_inf = 0.15 (translation along x) and ||L^+ e||_inf = 0.2 (the rotation about y adds its
// lever arm to v_x), so the two gains differ by 0.35 1/s.
TEST(ControlLawTest, AdaptiveStepMatchesVispServoWhichEvaluatesTheGainAtLPlusE) {
  const Eigen::Isometry3d cMo = Pose(Rot(0.1, {0.0, 1.0, 0.0}), {-0.15, 0.0, 0.5});
  VispPbvs visp(DesiredPose());
  visp.task.setLambda(vpAdaptiveGain(4.0, 0.4, 30.0));
  visp.Update(cMo, DesiredPose());
  const Vector6d expected = FromVisp(visp.task.computeControlLaw());

  ControlLawOptions options = Unsaturated(1.0);
  options.gain.adaptive = true;
  TaskFunctionLaw law(options);
  const PoseFeatures features = ComputePoseFeatures(cMo, DesiredPose());
  const TaskFunctionLaw::Output output = law.Compute(features.error, features.interaction, 0.0);
  EXPECT_TRUE(MatricesNear(output.camera_twist, expected, 1e-12));

  const Vector6d direction = features.interaction.inverse() * features.error;
  EXPECT_NEAR(output.gain, Gain(options.gain, direction.lpNorm<Eigen::Infinity>()), 1e-15);
  const double gain_at_error = Gain(options.gain, features.error.lpNorm<Eigen::Infinity>());
  EXPECT_GT(std::abs(output.gain - gain_at_error), 0.3);
}

// vpServo::computeControlLaw(t) with mu = 1 / tau: the initial term is stored at t = 0.
TEST(ControlLawTest, SmoothStartMatchesVispServoWithMu) {
  constexpr double tau = 0.3;
  VispPbvs visp(DesiredPose());
  visp.task.setLambda(0.9);
  visp.task.setMu(1.0 / tau);
  ControlLawOptions options = Unsaturated(0.9);
  options.smooth_start_s = tau;
  TaskFunctionLaw law(options);

  Eigen::Isometry3d cMo = FarPose();
  for (const double t : {0.0, 0.05, 0.2, 0.6}) {
    visp.Update(cMo, DesiredPose());
    const Vector6d expected = FromVisp(visp.task.computeControlLaw(t));
    const PoseFeatures features = ComputePoseFeatures(cMo, DesiredPose());
    const Vector6d twist = law.Compute(features.error, features.interaction, t).camera_twist;
    EXPECT_TRUE(MatricesNear(twist, expected, 1e-12)) << "t " << t;
    cMo = MoveCamera(cMo, expected + Vector6d::Constant(0.05), 0.1);  // any motion will do
  }
}

TEST(ControlLawTest, SmoothStartBeginsAtZeroAndTendsToThePlainLaw) {
  constexpr double tau = 0.5;
  ControlLawOptions options = Unsaturated(1.2);
  options.smooth_start_s = tau;
  TaskFunctionLaw smooth(options);
  TaskFunctionLaw plain(Unsaturated(1.2));
  const PoseFeatures features = ComputePoseFeatures(FarPose(), DesiredPose());
  const Vector6d plain_twist =
      plain.Compute(features.error, features.interaction, 0.0).camera_twist;
  ASSERT_GT(plain_twist.norm(), 0.1);

  // Started at t0 = 2 s: zero there, then (1 - exp(-(t - t0) / tau)) of the plain law while the
  // features stay put.
  EXPECT_TRUE(MatricesNear(smooth.Compute(features.error, features.interaction, 2.0).camera_twist,
                           Vector6d::Zero(), 1e-15));
  for (const double elapsed : {0.1, 0.5, 1.0, 5.0}) {
    const Vector6d twist =
        smooth.Compute(features.error, features.interaction, 2.0 + elapsed).camera_twist;
    EXPECT_TRUE(MatricesNear(twist, (1.0 - std::exp(-elapsed / tau)) * plain_twist, 1e-14))
        << "elapsed " << elapsed;
  }
  const Vector6d late =
      smooth.Compute(features.error, features.interaction, 2.0 + 20 * tau).camera_twist;
  EXPECT_LT((late - plain_twist).norm(), 1e-8 * plain_twist.norm());
  EXPECT_THROW(smooth.Compute(features.error, features.interaction, 1.0), InputError);

  // Reset: a new goal starts from zero again, whatever the clock says.
  smooth.Reset();
  EXPECT_TRUE(MatricesNear(smooth.Compute(features.error, features.interaction, 0.0).camera_twist,
                           Vector6d::Zero(), 1e-15));
}

// Twists far beyond the limits are scaled by one factor: both norms within their limits, at least
// one of them at its limit, and the direction unchanged.
TEST(ControlLawTest, SaturationKeepsTheDirectionAndTheBounds) {
  constexpr double max_linear = 0.25, max_angular = 0.75;
  Vector6d fast_linear, fast_angular, both, slow;
  fast_linear << 1.0, -2.0, 0.5, 0.1, 0.2, -0.1;
  fast_angular << 0.01, 0.02, -0.01, 3.0, -1.0, 2.0;
  both << 2.0, 0.0, 1.0, 0.0, -4.0, 1.0;
  slow << 0.1, -0.1, 0.05, 0.2, 0.3, -0.1;
  for (const Vector6d& twist : {fast_linear, fast_angular, both}) {
    const Vector6d saturated = SaturateTwist(twist, max_linear, max_angular);
    EXPECT_LE(saturated.head<3>().norm(), max_linear * (1 + 1e-15));
    EXPECT_LE(saturated.tail<3>().norm(), max_angular * (1 + 1e-15));
    const double at_limit =
        std::max(saturated.head<3>().norm() / max_linear, saturated.tail<3>().norm() / max_angular);
    EXPECT_NEAR(at_limit, 1.0, 1e-15);
    EXPECT_NEAR(saturated.normalized().dot(twist.normalized()), 1.0, 1e-15);
    EXPECT_LT(saturated.norm(), twist.norm());
  }
  EXPECT_TRUE(MatricesNear(SaturateTwist(slow, max_linear, max_angular), slow, 0.0));
  EXPECT_TRUE(MatricesNear(SaturateTwist(both, kInfinity, kInfinity), both, 0.0));
  EXPECT_THROW(SaturateTwist(slow, 0.0, max_angular), InputError);
  EXPECT_THROW(SaturateTwist(slow, max_linear, std::nan("")), InputError);

  // The law reports it, and saturates the twist it would have sent.
  ControlLawOptions options;
  options.gain.lambda = 2.0;
  TaskFunctionLaw law(options);
  TaskFunctionLaw unlimited(Unsaturated(2.0));
  const PoseFeatures features = ComputePoseFeatures(FarPose(), DesiredPose());
  const TaskFunctionLaw::Output output = law.Compute(features.error, features.interaction, 0.0);
  const Vector6d raw = unlimited.Compute(features.error, features.interaction, 0.0).camera_twist;
  EXPECT_TRUE(output.saturated);
  EXPECT_TRUE(MatricesNear(
      output.camera_twist,
      SaturateTwist(raw, options.max_linear_velocity_m_s, options.max_angular_velocity_rad_s),
      1e-15));
}

// PBVS with L = dE/dt exactly: the closed loop is e_dot = -lambda e, so e(t) = e(0) exp(-lambda t).
// Simulated with a camera twist held for dt = 1 ms (zero-order hold, like the real loop).
TEST(ControlLawTest, PbvsClosedLoopErrorDecaysExponentially) {
  constexpr double lambda = 1.5, dt = 1e-3;
  TaskFunctionLaw law(Unsaturated(lambda));
  Eigen::Isometry3d cMo = FarPose();
  const Vector6d e0 = PoseError(cMo, DesiredPose());
  int checked = 0;
  for (int step = 0; step <= 4000; ++step) {
    const double t = step * dt;
    const PoseFeatures features = ComputePoseFeatures(cMo, DesiredPose());
    if (step % 500 == 0) {
      const Vector6d expected = e0 * std::exp(-lambda * t);
      EXPECT_NEAR(features.error.norm(), expected.norm(), 0.01 * expected.norm()) << "t " << t;
      EXPECT_LT((features.error - expected).norm(), 0.01 * expected.norm()) << "t " << t;
      ++checked;
    }
    cMo = MoveCamera(cMo, law.Compute(features.error, features.interaction, t).camera_twist, dt);
  }
  EXPECT_EQ(checked, 9);
}

// The 4 corners of a 10 cm tag in its frame o (plane z = 0).
std::vector<Eigen::Vector3d> TagCorners() {
  return {{-0.05, -0.05, 0.0}, {0.05, -0.05, 0.0}, {0.05, 0.05, 0.0}, {-0.05, 0.05, 0.0}};
}

std::vector<Eigen::Vector3d> InCamera(const Eigen::Isometry3d& cMo,
                                      const std::vector<Eigen::Vector3d>& o_points) {
  std::vector<Eigen::Vector3d> c_points;
  for (const Eigen::Vector3d& o_p : o_points) c_points.push_back(cMo * o_p);
  return c_points;
}

TEST(ControlLawTest, IbvsWithFourPointsConvergesToTheDesiredPose) {
  PixelIntrinsics intrinsics;
  intrinsics.alpha_u = 800.0;
  intrinsics.alpha_v = 790.0;
  intrinsics.u0 = 320.0;
  intrinsics.v0 = 240.0;
  const std::vector<Eigen::Vector2d> desired =
      ProjectPoints(intrinsics, InCamera(DesiredPose(), TagCorners()));
  ControlLawOptions options;  // default limits: 0.25 m/s, 0.75 rad/s
  options.gain.lambda = 1.0;
  TaskFunctionLaw law(options);

  Eigen::Isometry3d cMo = Pose(Rot(0.4, {0.3, -0.2, 1.0}), {0.04, -0.03, 0.65});
  constexpr double dt = 0.01;
  double initial_error = 0.0, final_error = 0.0;
  for (int step = 0; step < 1500; ++step) {
    const std::vector<Eigen::Vector3d> c_points = InCamera(cMo, TagCorners());
    const Eigen::VectorXd error = PointsError(ProjectPoints(intrinsics, c_points), desired);
    if (step == 0) initial_error = error.norm();
    final_error = error.norm();
    const TaskFunctionLaw::Output output =
        law.Compute(error, PointsInteraction(intrinsics, c_points), step * dt);
    ASSERT_EQ(output.task_rank, 6) << "step " << step;
    cMo = MoveCamera(cMo, output.camera_twist, dt);
  }
  EXPECT_GT(initial_error, 100.0);  // pixels
  EXPECT_LT(final_error, 1e-3);
  EXPECT_TRUE(test::PosesNear(cMo, DesiredPose(), 1e-5, 1e-6));
}

// Two points fix 4 of the 6 degrees of freedom: L is 4 x 6 of rank 4 and L^+ e is the
// minimum-norm twist that still gives e_dot = L c_twist = -lambda e.
TEST(ControlLawTest, TwoPointsGiveRankFourAndTheMinimumNormTwist) {
  PixelIntrinsics intrinsics;
  intrinsics.alpha_u = intrinsics.alpha_v = 800.0;
  intrinsics.u0 = 320.0;
  intrinsics.v0 = 240.0;
  const std::vector<Eigen::Vector3d> o_points = {TagCorners()[0], TagCorners()[2]};
  const std::vector<Eigen::Vector3d> c_points = InCamera(FarPose(), o_points);
  const Eigen::VectorXd error =
      PointsError(ProjectPoints(intrinsics, c_points),
                  ProjectPoints(intrinsics, InCamera(DesiredPose(), o_points)));
  const Eigen::MatrixXd L = PointsInteraction(intrinsics, c_points);
  TaskFunctionLaw law(Unsaturated(0.5));
  const TaskFunctionLaw::Output output = law.Compute(error, L, 0.0);
  EXPECT_EQ(output.task_rank, 4);
  ASSERT_TRUE(output.camera_twist.allFinite());
  EXPECT_TRUE(MatricesNear(L * output.camera_twist, -0.5 * error, 1e-9 * error.norm()));
  const Vector6d minimum_norm = -0.5 * L.transpose() * (L * L.transpose()).ldlt().solve(error);
  EXPECT_TRUE(MatricesNear(output.camera_twist, minimum_norm, 1e-12));
}

TEST(ControlLawTest, SingularInteractionReportsItsRankWithoutNaN) {
  PixelIntrinsics intrinsics;
  intrinsics.alpha_u = intrinsics.alpha_v = 800.0;
  intrinsics.u0 = 320.0;
  intrinsics.v0 = 240.0;
  // Three points, two of them the same: 6 rows of rank 4.
  const std::vector<Eigen::Vector3d> c_points = {
      {0.1, 0.05, 0.6}, {-0.1, 0.05, 0.7}, {-0.1, 0.05, 0.7}};
  Eigen::VectorXd error(6);
  error << 3.0, -2.0, 1.0, 4.0, 1.0, 4.0;
  TaskFunctionLaw law(Unsaturated(1.0));
  const TaskFunctionLaw::Output output =
      law.Compute(error, PointsInteraction(intrinsics, c_points), 0.0);
  EXPECT_EQ(output.task_rank, 4);
  EXPECT_TRUE(output.camera_twist.allFinite());
  EXPECT_GT(output.camera_twist.norm(), 0.0);

  const TaskFunctionLaw::Output zero = law.Compute(error, Eigen::MatrixXd::Zero(6, 6), 0.0);
  EXPECT_EQ(zero.task_rank, 0);
  EXPECT_TRUE(MatricesNear(zero.camera_twist, Vector6d::Zero(), 0.0));
}

TEST(ControlLawTest, BadInputsAreRefused) {
  TaskFunctionLaw law(ControlLawOptions{});
  const Eigen::VectorXd error = Eigen::VectorXd::Ones(6);
  const Eigen::MatrixXd L = Eigen::MatrixXd::Identity(6, 6);
  EXPECT_NO_THROW(law.Compute(error, L, 0.0));
  // Mismatched shapes are the caller's bug; non-finite values a numerical failure of the loop.
  EXPECT_THROW(law.Compute(Eigen::VectorXd::Ones(4), L, 0.0), InternalError);
  EXPECT_THROW(law.Compute(error, Eigen::MatrixXd::Identity(6, 5), 0.0), InternalError);
  EXPECT_THROW(law.Compute(Eigen::VectorXd(0), Eigen::MatrixXd(0, 6), 0.0), InternalError);
  Eigen::VectorXd nan_error = error;
  nan_error(2) = std::nan("");
  EXPECT_THROW(law.Compute(nan_error, L, 0.0), NumericalError);
  Eigen::MatrixXd infinite_L = L;
  infinite_L(1, 4) = kInfinity;
  EXPECT_THROW(law.Compute(error, infinite_L, 0.0), NumericalError);
  EXPECT_THROW(law.Compute(error, L, -1.0), InputError);
  EXPECT_THROW(law.Compute(error, L, std::nan("")), InputError);
  EXPECT_THROW(Gain(GainOptions{}, -1.0), InputError);
}

TEST(ControlLawTest, InvalidOptionsAreRefused) {
  const auto refused = [](auto change) {
    ControlLawOptions options;
    change(options);
    try {
      TaskFunctionLaw law(options);
    } catch (const InputError&) {
      return true;
    }
    return false;
  };
  EXPECT_FALSE(refused([](ControlLawOptions&) {}));
  EXPECT_TRUE(refused([](ControlLawOptions& o) { o.gain.lambda = 0.0; }));
  EXPECT_TRUE(refused([](ControlLawOptions& o) { o.gain.lambda = std::nan(""); }));
  EXPECT_TRUE(refused([](ControlLawOptions& o) {
    o.gain.adaptive = true;
    o.gain.lambda_zero = 0.3;  // below lambda_infinity = 0.4
  }));
  EXPECT_TRUE(refused([](ControlLawOptions& o) {
    o.gain.adaptive = true;
    o.gain.lambda_infinity = 0.0;
  }));
  EXPECT_TRUE(refused([](ControlLawOptions& o) {
    o.gain.adaptive = true;
    o.gain.slope_at_zero = -1.0;
  }));
  EXPECT_TRUE(refused([](ControlLawOptions& o) { o.max_linear_velocity_m_s = 0.0; }));
  EXPECT_TRUE(refused([](ControlLawOptions& o) { o.max_angular_velocity_rad_s = std::nan(""); }));
  EXPECT_TRUE(refused([](ControlLawOptions& o) { o.smooth_start_s = -0.1; }));
  EXPECT_TRUE(refused([](ControlLawOptions& o) { o.singular_value_threshold = 0.0; }));
  EXPECT_TRUE(refused([](ControlLawOptions& o) { o.singular_value_threshold = 1.0; }));
}

// The end-effector twist moves the camera, rigidly mounted at eMc, with the camera twist: with
// fMe(h) = fMe * exp(h e_twist) and fMc(h) = fMe(h) * eMc, inv(fMc(0)) * fMc(h) ~ h c_twist.
TEST(ControlLawTest, EndEffectorTwistMovesTheCameraWithTheCameraTwist) {
  Vector6d c_twist;
  c_twist << 0.05, -0.02, 0.1, 0.3, -0.2, 0.1;
  const Eigen::Isometry3d eMc = Pose(Rot(2.0, {1.0, 1.0, 0.2}), {0.05, -0.1, 0.12});
  const Eigen::Isometry3d fMe = Pose(Rot(0.7, {0.0, 1.0, 0.3}), {0.4, 0.2, 0.6});
  const Vector6d e_twist = EndEffectorTwist(c_twist, eMc);
  EXPECT_TRUE(MatricesNear(e_twist, TwistTransform(eMc) * c_twist, 0.0));
  const auto fMc = [&](double h) {
    return fMe * Pose(eyeloop::RotationExp(h * e_twist.tail<3>()), h * e_twist.head<3>()) * eMc;
  };
  constexpr double h = 1e-6;
  const Eigen::Isometry3d plus = fMc(0.0).inverse() * fMc(h);
  const Eigen::Isometry3d minus = fMc(0.0).inverse() * fMc(-h);
  Vector6d numeric;
  numeric << (plus.translation() - minus.translation()) / (2 * h),
      (eyeloop::RotationLog(plus.linear()) - eyeloop::RotationLog(minus.linear())) / (2 * h);
  EXPECT_TRUE(MatricesNear(numeric, c_twist, 1e-8));
}

}  // namespace
}  // namespace eyeloop::servo
