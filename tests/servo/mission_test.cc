#include "servo/mission.h"

#include "test_utilities/test_folder.h"

#include "core/input_error.h"
#include "test_utilities/eigen_compare.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

namespace eyeloop::servo {
namespace {

class MissionTest : public ::testing::Test {
 protected:
  std::string Write(const std::string& text) {
    // The test's own folder: ctest runs this file's tests in parallel.
    path_ = (test::FreshTestFolder("eyeloop_mission") / "mission.json").string();
    std::ofstream(path_) << text;
    return path_;
  }
  void TearDown() override { std::remove(path_.c_str()); }

  // The message of the InputError LoadMission throws on `text`.
  std::string ErrorOf(const std::string& text) {
    try {
      LoadMission(Write(text));
    } catch (const InputError& error) {
      return error.what();
    }
    return "no error";
  }

  std::string path_;
};

TEST_F(MissionTest, ReadsGoalsInOrderWithTheirPoses) {
  const std::vector<Goal> goals = LoadMission(Write(R"({"goals": [
      {"name": "centre", "cdMo": {"translation": [0, 0, 0.5], "quaternion_wxyz": [0, 1, 0, 0]}},
      {"cdMo": {"translation": [0.1, -0.02, 0.4], "quaternion_wxyz": [1, 0, 0, 0]}}]})"));
  ASSERT_EQ(goals.size(), 2u);
  EXPECT_EQ(goals[0].name, "centre");
  EXPECT_EQ(goals[1].name, "goal 2");
  EXPECT_TRUE(test::MatricesNear(goals[0].cdMo.linear(),
                                 Eigen::Matrix3d(Eigen::Vector3d(1, -1, -1).asDiagonal()), 1e-12));
  EXPECT_TRUE(
      test::MatricesNear(goals[1].cdMo.translation(), Eigen::Vector3d(0.1, -0.02, 0.4), 1e-15));
}

TEST_F(MissionTest, BadFilesAreRefusedNamingTheGoalAndTheProblem) {
  EXPECT_NE(ErrorOf("not json").find("not valid JSON at line 1, column 2"), std::string::npos);
  EXPECT_NE(ErrorOf(R"({"goals": []})").find("at least one goal"), std::string::npos);
  EXPECT_NE(ErrorOf(R"({"goals": [{"name": "a"}]})").find("goal 1"), std::string::npos);
  const std::string bad_quaternion = ErrorOf(
      R"({"goals": [{"cdMo": {"translation": [0, 0, 0.5], "quaternion_wxyz": [0, 1, 0, 0]}},
                    {"cdMo": {"translation": [0, 0, 0.5], "quaternion_wxyz": [0, 0, 0, 0]}}]})");
  EXPECT_NE(bad_quaternion.find("goal 2"), std::string::npos) << bad_quaternion;
  EXPECT_NE(bad_quaternion.find("norm"), std::string::npos) << bad_quaternion;
  EXPECT_NE(ErrorOf(R"({"goals": [{"cdMo": {"translation": [0, 0, -0.5],
                                   "quaternion_wxyz": [0, 1, 0, 0]}}]})")
                .find("not in front"),
            std::string::npos);
  EXPECT_NE(
      ErrorOf(R"({"goals": [{"cdMo": {"translation": [0, 0], "quaternion_wxyz": [0, 1, 0, 0]}}]})")
          .find("3 numbers"),
      std::string::npos);
  EXPECT_THROW(LoadMission(::testing::TempDir() + "/no_such_mission.json"), InputError);
}

TEST(ParseGoalTest, ReadsSevenNumbersAndRefusesOthers) {
  const Goal goal = ParseGoal("--goal", "0.01,0,0.5,0,1,0,0");
  EXPECT_EQ(goal.name, "--goal");
  EXPECT_DOUBLE_EQ(goal.cdMo.translation().x(), 0.01);
  EXPECT_THROW(ParseGoal("--goal", "0,0,0.5,0,1,0"), InputError);
  EXPECT_THROW(ParseGoal("--goal", "0,0,0.5,0,1,0,x"), InputError);
  EXPECT_THROW(ParseGoal("--goal", "0,0,0,0,1,0,0"), InputError);
}

TEST_F(MissionTest, TrailingGarbageFoldersAndLooseGoalNumbersAreRefused) {
  const std::string good =
      R"({"goals": [{"cdMo": {"translation": [0, 0, 0.5], "quaternion_wxyz": [0, 1, 0, 0]}}]})";
  EXPECT_EQ(LoadMission(Write(good)).size(), 1u);  // control
  EXPECT_NE(ErrorOf(good + "\n{}").find("mission.json: not valid JSON at line 2, column 1"),
            std::string::npos)
      << ErrorOf(good + "\n{}");
  EXPECT_NE(ErrorOf(R"({"goals": [{"cdMo": {"translation": [0, 0, 1e155],
                        "quaternion_wxyz": [0, 1, 0, 0]}}]})")
                .find("goal 1: translation z: 1e+155 m is beyond the bound"),
            std::string::npos);
  try {
    LoadMission(::testing::TempDir());
    FAIL() << "expected InputError";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("cannot open file: it is a folder"),
              std::string::npos)
        << error.what();
  }
  EXPECT_EQ(ParseGoal("--goal", "0,0,0.5,0,1,0,0").cdMo.translation().z(), 0.5);  // control
  for (const char* bad : {"0x0,0,0.5,0,1,0,0", "0,0,0.5,0,1,0,0,", " 0,0,0.5,0,1,0,0"}) {
    EXPECT_THROW(ParseGoal("--goal", bad), InputError) << bad;
  }
}

}  // namespace
}  // namespace eyeloop::servo
