#include "peers/peer_methods.h"

#include "core/input_error.h"
#include "test_utilities/eigen_compare.h"
#include "test_utilities/random_poses.h"
#include "test_utilities/station_fixture.h"

#include <gtest/gtest.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/vision/vpHandEyeCalibration.h>

#include <random>
#include <set>
#include <string>
#include <vector>

namespace eyeloop::peers {
namespace {

using calib::HandEyeEstimate;
using calib::Observability;
using calib::Station;

using test::Pose;
using test::Rot;

using test::PosesNear;

class PeerMethodsTest : public test::StationFixture {
 protected:
  PeerMethodsTest()
      : StationFixture(1234, Pose(Rot(1.4, {0.1, -0.3, 1.0}), {0.05, -0.02, 0.07}),
                       Pose(Rot(0.6, {1, 0.5, 0}), {0.6, 0.2, -0.1})) {}
};

// On exact data (10 stations, rotations up to 1 rad) every peer, OpenCV's five and ViSP's, is
// exact to round-off: the largest errors seen are 1.3e-15 rad and 8.9e-16 m (opencv-andreff).
// 1e-12 leaves room for other BLAS/LAPACK builds while still catching any approximation.
constexpr double kExactTolerance = 1e-12;

TEST_F(PeerMethodsTest, EveryPeerRecoversEMcFromExactStations) {
  ASSERT_EQ(AllPeerMethods().size(), 6u);
  for (int trial = 0; trial < 5; ++trial) {
    const std::vector<Station> stations = RandomStations(10);
    for (PeerMethod method : AllPeerMethods()) {
      const HandEyeEstimate estimate = CalibrateWithPeer(stations, method);
      const std::string name = ToString(method);
      ASSERT_EQ(estimate.observability, Observability::kFull) << name << ": " << estimate.message;
      EXPECT_EQ(estimate.method, name);
      EXPECT_TRUE(PosesNear(estimate.eMc, eMc_, kExactTolerance, kExactTolerance))
          << name << ", trial " << trial;
    }
  }
}

TEST_F(PeerMethodsTest, EyeToHandStationsInEyeInHandFormGiveFMc) {
  const Eigen::Isometry3d fMc = Pose(Rot(2.2, {1, -1, 0.3}), {1.1, 0.3, 0.8});
  const Eigen::Isometry3d eMo = Pose(Rot(0.4, {0, 0, 1}), {0.01, 0.0, 0.1});
  std::vector<Station> eye_to_hand;
  for (int i = 0; i < 8; ++i) {
    Station station;
    station.fMe = test::RandomPose(rng_, 1.0, 0.5);
    station.cMo = fMc.inverse() * station.fMe * eMo;
    eye_to_hand.push_back(station);
  }
  for (PeerMethod method : AllPeerMethods()) {
    const HandEyeEstimate estimate = CalibrateWithPeer(ToEyeInHandForm(eye_to_hand), method);
    ASSERT_EQ(estimate.observability, Observability::kFull)
        << ToString(method) << ": " << estimate.message;
    EXPECT_TRUE(PosesNear(estimate.eMc, fMc, kExactTolerance, kExactTolerance)) << ToString(method);
  }
}

TEST_F(PeerMethodsTest, TooFewStationsAreAFailureNotAnException) {
  const std::vector<Station> stations = RandomStations(2);
  for (PeerMethod method : AllPeerMethods()) {
    HandEyeEstimate estimate;
    ASSERT_NO_THROW(estimate = CalibrateWithPeer(stations, method)) << ToString(method);
    EXPECT_EQ(estimate.observability, Observability::kUnobservable) << ToString(method);
    EXPECT_NE(estimate.message.find(ToString(method)), std::string::npos)
        << ToString(method) << ": " << estimate.message;
  }
}

// Near-identical stations (the robot did not move): OpenCV's tsai, horaud and daniilidis used
// to answer with a translation of about 100 km, reported as determined.
TEST_F(PeerMethodsTest, StationsWithoutMotionAreNotDeterminedWhateverThePeerAnswers) {
  std::vector<Station> stations(6, RandomStations(1).front());
  std::mt19937 noise(5);
  for (Station& station : stations) {
    station.cMo = station.cMo * test::RandomPose(noise, 1e-4, 1e-5);
  }
  for (PeerMethod method : AllPeerMethods()) {
    const HandEyeEstimate estimate = CalibrateWithPeer(stations, method);
    EXPECT_FALSE(estimate.IsTranslationUsable()) << ToString(method);
    EXPECT_NE(estimate.message.find(ToString(method)), std::string::npos) << estimate.message;
  }
  // Control: stations that move are determined by every peer.
  for (PeerMethod method : AllPeerMethods()) {
    EXPECT_TRUE(CalibrateWithPeer(RandomStations(6), method).IsTranslationUsable());
  }
}

// Every motion about one axis: the peers' translation is known only up to that line, as
// eyeloop's own verdict says; the reported one is the peer's, off the free axis.
TEST_F(PeerMethodsTest, RotationsAboutOneAxisGiveTheTranslationUpToALine) {
  const Eigen::Isometry3d start = test::RandomPose(rng_, 1.0, 0.5);
  const Eigen::Vector3d axis_e = Eigen::Vector3d(0.2, -0.4, 1.0).normalized();
  std::vector<Eigen::Isometry3d> fMe;
  for (int i = 0; i < 6; ++i) {
    fMe.push_back(start * Pose(Rot(0.3 * i, axis_e), {0.02 * i, 0.0, 0.01 * i}));
  }
  const std::vector<Station> stations = test::StationsFromRobotPoses(fMe, eMc_, fMo_);
  int answered = 0;
  for (PeerMethod method : AllPeerMethods()) {
    const HandEyeEstimate estimate = CalibrateWithPeer(stations, method);
    // Some peers fail on such data (a non-rigid answer); none may call the translation known.
    EXPECT_FALSE(estimate.IsTranslationUsable()) << ToString(method);
    if (estimate.observability != Observability::kTranslationUpToLine) continue;
    ++answered;
    const Eigen::Vector3d free = estimate.free_translation_axis.value();
    EXPECT_NEAR(std::abs(free.dot(axis_e)), 1.0, 1e-6);
    EXPECT_NEAR(free.dot(estimate.eMc.translation()), 0.0, 1e-12);
  }
  EXPECT_GE(answered, 3);
}

TEST_F(PeerMethodsTest, DataNoRigidEMcExplainsAreInconsistentForThePeersToo) {
  std::vector<Station> stations = RandomStations(8);
  for (Station& station : stations) station.fMe.linear() = stations.front().fMe.linear();
  for (PeerMethod method : AllPeerMethods()) {
    const HandEyeEstimate estimate = CalibrateWithPeer(stations, method);
    EXPECT_EQ(estimate.observability, Observability::kInconsistent)
        << ToString(method) << ": " << estimate.message;
  }
}

TEST_F(PeerMethodsTest, ThePeersResidualsAreMeasuredOnTheMotions) {
  std::vector<Station> stations = RandomStations(8);
  for (PeerMethod method : AllPeerMethods()) {
    const HandEyeEstimate exact = CalibrateWithPeer(stations, method);
    EXPECT_LT(exact.rotation_residual_rms, 1e-9) << ToString(method);
    EXPECT_GT(exact.motion_count, 0) << ToString(method);
  }
  std::mt19937 noise(9);
  for (Station& station : stations) station.cMo = station.cMo * test::RandomPose(noise, 0.01, 0.002);
  for (PeerMethod method : AllPeerMethods()) {
    const HandEyeEstimate noisy = CalibrateWithPeer(stations, method);
    EXPECT_GT(noisy.rotation_residual_rms, 1e-4) << ToString(method);
    EXPECT_GT(noisy.translation_residual_rms, 1e-5) << ToString(method);
  }
}

TEST_F(PeerMethodsTest, NonFiniteStationsAreBadInput) {
  std::vector<Station> stations = RandomStations(6);
  stations[2].fMe.translation().y() = 1e200;
  for (PeerMethod method : AllPeerMethods()) {
    EXPECT_THROW(CalibrateWithPeer(stations, method), InputError) << ToString(method);
  }
}

TEST(PeerMethodNamesTest, NamesRoundTrip) {
  std::set<std::string> names;
  for (PeerMethod method : AllPeerMethods()) {
    const std::string name = ToString(method);
    EXPECT_EQ(ParsePeerMethod(name), method) << name;
    names.insert(name);
  }
  EXPECT_EQ(names, (std::set<std::string>{"opencv-tsai", "opencv-park", "opencv-horaud",
                                          "opencv-andreff", "opencv-daniilidis", "visp"}));
}

TEST(PeerMethodNamesTest, UnknownNameThrowsListingTheValidOnes) {
  for (const std::string name : {"opencv", "Visp", "", "tsai"}) {
    try {
      ParsePeerMethod(name);
      ADD_FAILURE() << "'" << name << "' was accepted";
    } catch (const InputError& error) {
      const std::string message = error.what();
      EXPECT_NE(message.find("'" + name + "'"), std::string::npos) << message;
      for (PeerMethod method : AllPeerMethods()) {
        EXPECT_NE(message.find(ToString(method)), std::string::npos) << message;
      }
    }
  }
}

vpHomogeneousMatrix ToVisp(const Eigen::Isometry3d& pose) {
  vpHomogeneousMatrix m;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 4; ++j) m[i][j] = pose.matrix()(i, j);
  }
  return m;
}

// ViSP 3.5's vpHandEyeCalibration::calibrate prints its intermediate results with printf; the
// library silences standard output at the file-descriptor level around the call. Capturing fd 1
// (gtest's CaptureStdout dup2s it to a file) sees what reaches the process's stdout.
TEST_F(PeerMethodsTest, VispPeerWritesNothingToStandardOutput) {
  const std::vector<Station> stations = RandomStations(6);

  // The control: ViSP called directly does print, so the capture below can see it.
  std::vector<vpHomogeneousMatrix> cMo, rMe;
  for (const Station& station : stations) {
    cMo.push_back(ToVisp(station.cMo));
    rMe.push_back(ToVisp(station.fMe));
  }
  vpHomogeneousMatrix eMc;
  ::testing::internal::CaptureStdout();
  const int status = vpHandEyeCalibration::calibrate(cMo, rMe, eMc);
  const std::string direct = ::testing::internal::GetCapturedStdout();
  ASSERT_EQ(status, 0);
  ASSERT_FALSE(direct.empty()) << "ViSP no longer prints: this test has no control";

  ::testing::internal::CaptureStdout();
  const HandEyeEstimate estimate = CalibrateWithPeer(stations, PeerMethod::kVisp);
  std::printf("after\n");  // standard output works again once the peer has returned
  const std::string captured = ::testing::internal::GetCapturedStdout();
  EXPECT_EQ(captured, "after\n");
  EXPECT_EQ(estimate.observability, Observability::kFull) << estimate.message;
  EXPECT_TRUE(PosesNear(estimate.eMc, eMc_, kExactTolerance, kExactTolerance));
}

TEST_F(PeerMethodsTest, OpenCvPeersWriteNothingToStandardOutput) {
  const std::vector<Station> stations = RandomStations(6);
  for (PeerMethod method : AllPeerMethods()) {
    if (method == PeerMethod::kVisp) continue;
    ::testing::internal::CaptureStdout();
    CalibrateWithPeer(stations, method);
    EXPECT_EQ(::testing::internal::GetCapturedStdout(), "") << ToString(method);
  }
}

}  // namespace
}  // namespace eyeloop::peers
