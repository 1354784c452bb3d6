// The fixture of the station-file tests (tests/io/*_test.cc): a fresh folder per test, text
// files written and read back, random stations, CSV lines, and the real data sets' paths.
#pragma once

#include "io/stations_csv.h"
#include "io/visp_pose_yaml.h"

#include "test_utilities/eigen_compare.h"
#include "test_utilities/input_error.h"
#include "test_utilities/random_poses.h"
#include "test_utilities/test_folder.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpPoseVector.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace eyeloop::io {

using calib::Station;

namespace fs = std::filesystem;
using test::MatricesNear;
using test::PosesNear;
using ::testing::AllOf;
using ::testing::HasSubstr;
using test::InputErrorMessage;
using ::testing::Not;

inline const std::string kVispTutorialFolder =
    EYELOOP_SHARED_DATA_DIR "/handeye/visp-3.5-tutorial";
inline const std::string kMoveItSamples =
    EYELOOP_SHARED_DATA_DIR "/handeye/moveit-eye-to-hand/pose_samples.json";

inline std::string ReadText(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  std::stringstream text;
  text << file.rdbuf();
  return text.str();
}

inline void WriteText(const std::string& path, const std::string& text) {
  std::ofstream file(path, std::ios::binary);
  file << text;
  ASSERT_TRUE(file.good()) << path;
}

// aMb from a ViSP theta-u pose vector, computed with Eigen (independently of ViSP).
inline Eigen::Isometry3d PoseFromThetaU(double tx, double ty, double tz, double tux, double tuy,
                                 double tuz) {
  const Eigen::Vector3d theta_u(tux, tuy, tuz);
  Eigen::Isometry3d aMb = Eigen::Isometry3d::Identity();
  aMb.linear() = Eigen::AngleAxisd(theta_u.norm(), theta_u.normalized()).toRotationMatrix();
  aMb.translation() = Eigen::Vector3d(tx, ty, tz);
  return aMb;
}

inline Eigen::Isometry3d PoseFromVisp(const vpHomogeneousMatrix& visp_aMb) {
  Eigen::Isometry3d aMb = Eigen::Isometry3d::Identity();
  for (unsigned r = 0; r < 3; ++r) {
    for (unsigned c = 0; c < 4; ++c) aMb.matrix()(r, c) = visp_aMb[r][c];
  }
  return aMb;
}

inline std::vector<Station> RandomStations(std::mt19937& rng, int count) {
  std::vector<Station> stations(static_cast<size_t>(count));
  for (Station& station : stations) {
    station.fMe = test::RandomPose(rng, M_PI, 1.5);
    station.cMo = test::RandomPose(rng, M_PI, 1.0);
  }
  return stations;
}

// A CSV station line; `fMe_q` and `cMo_q` are (w, x, y, z) written as given.
inline std::string CsvLine(const Eigen::Vector3d& fMe_t, const Eigen::Vector4d& fMe_q,
                    const Eigen::Vector3d& cMo_t, const Eigen::Vector4d& cMo_q) {
  std::string line;
  char buffer[64];
  const auto append = [&](double value) {
    std::snprintf(buffer, sizeof buffer, "%.17g", value);
    line += (line.empty() ? "" : ",") + std::string(buffer);
  };
  for (int i = 0; i < 3; ++i) append(fMe_t[i]);
  for (int i = 0; i < 4; ++i) append(fMe_q[i]);
  for (int i = 0; i < 3; ++i) append(cMo_t[i]);
  for (int i = 0; i < 4; ++i) append(cMo_q[i]);
  return line + "\n";
}

// Distinct valid station lines: station k has fMe translation (k, 0, 0).
inline std::string GoodCsvLine(int k) {
  const Eigen::Vector4d identity(1, 0, 0, 0);
  const Eigen::Vector4d quarter_turn_z(std::sqrt(0.5), 0, 0, std::sqrt(0.5));
  return CsvLine(Eigen::Vector3d(k, 0.25, -0.5), identity, Eigen::Vector3d(0.1, 0.2, 1.0 + k),
                 quarter_turn_z);
}

inline std::string Header() { return std::string(kStationsCsvHeader) + "\n"; }

// Every test works in its own fresh folder under ::testing::TempDir().
class StationIoTest : public ::testing::Test {
 protected:
  void SetUp() override { folder_ = test::FreshTestFolder("eyeloop_station_io"); }
  void TearDown() override { fs::remove_all(folder_); }

  std::string Path(const std::string& name) const { return (folder_ / name).string(); }

  // Writes `text` as poses.csv and returns its path.
  std::string Csv(const std::string& text) const {
    const std::string path = Path("poses.csv");
    WriteText(path, text);
    return path;
  }

  std::string CsvError(const std::string& text) const {
    const std::string path = Csv(text);
    return InputErrorMessage([&] { ReadStationsCsv(path); });
  }

  // Writes pose_<kind>_<index>.yaml in `folder` for every index.
  static void WriteVispFiles(const std::string& folder, const std::string& kind,
                             const std::vector<int>& indices, std::mt19937& rng) {
    for (int index : indices) {
      WriteVispPose(folder + "/pose_" + kind + "_" + std::to_string(index) + ".yaml",
                    test::RandomPose(rng, M_PI, 1.0));
    }
  }

  std::vector<std::string> FolderContents() const {
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(folder_)) {
      names.push_back(entry.path().filename().string());
    }
    std::sort(names.begin(), names.end());
    return names;
  }

  fs::path folder_;
};

}  // namespace eyeloop::io
