#include "io/online_handeye_state.h"

#include "io/online_handeye_plausibility.h"

#include "core/file_io.h"
#include "core/json_file.h"
#include "core/pose.h"
#include "core/text.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

namespace eyeloop::io {
namespace {

using Json = nlohmann::json;

using calib::Forgetting;
using calib::Keyframe;
using calib::KeyframeCounts;
using calib::KeyframeOptions;
using calib::KeyframeState;
using calib::LinearSystem;
using calib::Motion;
using calib::OnlineOptions;
using calib::RobotNoise;
using calib::ScaleModel;
using calib::Station;
using calib::StationWindowOptions;
using calib::StationWindowState;
using calib::WindowRefinement;

constexpr const char* kFormat = "eyeloop.online_handeye";
constexpr int kVersion = 6;

// ---------------------------------------------------------------------------------------------
// Writing
// ---------------------------------------------------------------------------------------------

template <typename Derived>
Json MatrixJson(const Eigen::MatrixBase<Derived>& matrix) {
  Json rows = Json::array();
  for (Eigen::Index i = 0; i < matrix.rows(); ++i) {
    Json row = Json::array();
    for (Eigen::Index j = 0; j < matrix.cols(); ++j) row.push_back(matrix(i, j));
    rows.push_back(row);
  }
  return rows;
}

Json KeyframeOptionsJson(const KeyframeOptions& options) {
  return Json{{"min_rotation_rad", options.min_rotation_rad},
              {"min_translation_m", options.min_translation_m},
              {"min_motion_to_noise", options.min_motion_to_noise},
              {"camera_rotation_noise_rad", options.camera_rotation_noise_rad},
              {"camera_translation_noise_m", options.camera_translation_noise_m},
              {"robot_rotation_noise_rad", options.robot_rotation_noise_rad},
              {"robot_translation_noise_m", options.robot_translation_noise_m},
              {"gate_sigmas", options.gate_sigmas},
              {"check_pitch", options.check_pitch},
              {"min_pitch_angle_rad", options.min_pitch_angle_rad},
              {"noise_window", options.noise_window},
              {"max_consecutive_rejections", options.max_consecutive_rejections},
              {"max_keyframe_age_s", options.max_keyframe_age_s}};
}

Json WindowOptionsJson(const StationWindowOptions& options) {
  return Json{{"capacity", options.capacity},
              {"pose_length_m", options.pose_length_m},
              {"min_stations", options.min_stations},
              {"change_chi2", options.change_chi2},
              {"change_confirmations", options.change_confirmations},
              {"min_stations_to_judge", options.min_stations_to_judge},
              {"marginalize", options.marginalize},
              {"prior_memory_s", options.prior_memory_s},
              {"refine_after_absorbed", options.refine_after_absorbed},
              {"min_stations_to_absorb", options.min_stations_to_absorb},
              {"max_deferred", options.max_deferred},
              {"detect_drift", options.detect_drift},
              {"drift_chi2", options.drift_chi2},
              {"fixed_chi2", options.fixed_chi2},
              {"drift_confirmations", options.drift_confirmations},
              {"drift_horizon_s", options.drift_horizon_s},
              {"sample_interval_s", options.sample_interval_s}};
}

Json OptionsJson(const OnlineOptions& options) {
  return Json{{"scale", ToString(options.linear.scale)},
              {"determinacy_factor", options.linear.determinacy_factor},
              {"forgetting", ToString(options.forgetting)},
              {"forgetting_factor", options.forgetting_factor},
              {"noise_window", options.noise_window},
              {"max_rotation_sigma_rad", options.max_rotation_sigma_rad},
              {"max_translation_sigma_m", options.max_translation_sigma_m},
              {"keyframes", KeyframeOptionsJson(options.keyframes)},
              {"window", WindowOptionsJson(options.window)}};
}

Json SystemJson(const LinearSystem& system) {
  return Json{
      {"motion_count", system.motion_count},
      {"motion_weight", system.motion_weight},
      {"rotation_normal", MatrixJson(system.rotation_normal)},
      {"translation_gram", MatrixJson(system.translation_gram)},
      {"projected_translation_gram", MatrixJson(system.projected_translation_gram)},
      {"camera_axis_moment", MatrixJson(system.camera_axis_moment)},
      {"robot_axis_moment", MatrixJson(system.robot_axis_moment)},
      {"cross_axis_moment", MatrixJson(system.cross_axis_moment)},
      {"rotation_noise_count", MatrixJson(system.rotation_noise_count)},
      {"translation_noise_count", MatrixJson(system.translation_noise_count)},
      {"projected_translation_noise_count", MatrixJson(system.projected_translation_noise_count)}};
}

Json KeyframeJson(const std::optional<Keyframe>& keyframe) {
  if (!keyframe) return Json();  // null
  return Json{{"fMe", MatrixJson(keyframe->station.fMe.matrix())},
              {"cMo", MatrixJson(keyframe->station.cMo.matrix())},
              {"time_s", keyframe->time_s},
              {"index", keyframe->index}};
}

Json WindowStateJson(const StationWindowState& state) {
  Json stations = Json::array(), suspects = Json::array(), deferred = Json::array();
  for (const Keyframe& keyframe : state.stations) stations.push_back(KeyframeJson(keyframe));
  for (const Keyframe& keyframe : state.suspects) suspects.push_back(KeyframeJson(keyframe));
  for (const Keyframe& keyframe : state.deferred) deferred.push_back(KeyframeJson(keyframe));
  Json refinement;  // null
  if (state.refinement.valid) {
    const WindowRefinement& r = state.refinement;
    refinement = Json{
        {"stations", r.stations},
        {"eMc", MatrixJson(r.eMc.matrix())},
        {"fMo", MatrixJson(r.fMo.matrix())},
        {"scale", r.scale},
        {"eMc_covariance", MatrixJson(r.eMc_covariance)},
        {"noise_covariance", MatrixJson(r.noise_covariance)},
        {"robot_noise", Json::array({r.robot_noise.translation_m, r.robot_noise.rotation_rad})},
        {"time_s", r.time_s},
        {"drifting", r.drifting},
        {"drift_rate", MatrixJson(r.drift_rate)},
        {"drift_covariance", MatrixJson(r.drift_covariance)},
        {"drift_statistic", r.drift_statistic}};
  }
  Json prior;  // null
  if (!state.prior.empty()) {
    const calib::RefinementPrior& p = state.prior;
    prior = Json{{"eMc", MatrixJson(p.eMc.matrix())},
                 {"fMo", MatrixJson(p.fMo.matrix())},
                 {"scale", p.scale},
                 {"information", MatrixJson(p.information)},
                 {"gradient", MatrixJson(p.gradient)},
                 {"cost", p.cost},
                 {"stations", p.stations},
                 {"time_s", state.prior_time_s}};
  }
  return Json{{"stations", stations},
              {"suspects", suspects},
              {"changes", state.changes},
              {"refinement", refinement},
              {"prior", prior},
              {"deferred", deferred},
              {"drifting", state.drifting},
              {"drift_votes", state.drift_votes},
              // null before the first vote
              {"drift_vote_time_s",
               std::isfinite(state.drift_vote_time_s) ? Json(state.drift_vote_time_s) : Json()},
              {"drifts", state.drifts}};
}

Json KeyframeStateJson(const KeyframeState& state) {
  const KeyframeCounts& counts = state.counts;
  return Json{{"keyframe", KeyframeJson(state.keyframe)},
              {"pending", KeyframeJson(state.pending)},
              {"pending_motion",
               {{"A", MatrixJson(state.pending_motion.A.matrix())},
                {"B", MatrixJson(state.pending_motion.B.matrix())},
                {"from", state.pending_motion.from},
                {"to", state.pending_motion.to}}},
              {"last_time_s", state.last_time_s},
              {"consecutive_rejections", state.consecutive_rejections},
              {"pending_failures", state.pending_failures},
              {"counts",
               {{"stations", counts.stations},
                {"accepted", counts.accepted},
                {"too_close", counts.too_close},
                {"rejected_angle", counts.rejected_angle},
                {"rejected_pitch", counts.rejected_pitch},
                {"replaced", counts.replaced},
                {"restarts", counts.restarts}}},
              {"normalized_differences", state.normalized_differences}};
}

// ---------------------------------------------------------------------------------------------
// Reading: every failure names the file and the field.
// ---------------------------------------------------------------------------------------------

class Reader {
 public:
  explicit Reader(std::string name) : name_(std::move(name)) {}

  [[noreturn]] void Fail(const std::string& field, const std::string& problem) const {
    throw InputError(name_ + ": " + (field.empty() ? problem : field + ": " + problem));
  }

  const Json& Field(const Json& object, const std::string& key, const std::string& path) const {
    const std::string field = path.empty() ? key : path + "." + key;
    if (!object.is_object()) Fail(path, "expected an object");
    const auto found = object.find(key);
    if (found == object.end()) Fail(field, "missing");
    return *found;
  }

  static std::string Join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }

  double Real(const Json& object, const std::string& key, const std::string& path) const {
    const Json& value = Field(object, key, path);
    if (!value.is_number()) Fail(Join(path, key), "expected a number");
    const double number = value.get<double>();
    if (!std::isfinite(number)) Fail(Join(path, key), "not finite");
    return number;
  }

  std::int64_t Integer(const Json& object, const std::string& key, const std::string& path,
                       std::int64_t minimum) const {
    const Json& value = Field(object, key, path);
    if (!value.is_number_integer()) Fail(Join(path, key), "expected an integer");
    // nlohmann's unsigned numbers above INT64_MAX would wrap to negative ones.
    if (value.is_number_unsigned() &&
        value.get<std::uint64_t>() > static_cast<std::uint64_t>(INT64_MAX)) {
      Fail(Join(path, key), value.dump() + " is too large");
    }
    const std::int64_t number = value.get<std::int64_t>();
    if (number < minimum) {
      Fail(Join(path, key), std::to_string(number) + " is below " + std::to_string(minimum));
    }
    return number;
  }

  bool Boolean(const Json& object, const std::string& key, const std::string& path) const {
    const Json& value = Field(object, key, path);
    if (!value.is_boolean()) Fail(Join(path, key), "expected true or false");
    return value.get<bool>();
  }

  std::string Text(const Json& object, const std::string& key, const std::string& path) const {
    const Json& value = Field(object, key, path);
    if (!value.is_string()) Fail(Join(path, key), "expected a string");
    return value.get<std::string>();
  }

  std::vector<double> Reals(const Json& object, const std::string& key, const std::string& path,
                            size_t maximum_size) const {
    const Json& value = Field(object, key, path);
    const std::string field = Join(path, key);
    if (!value.is_array()) Fail(field, "expected a list of numbers");
    if (value.size() > maximum_size) {
      Fail(field,
           std::to_string(value.size()) + " values, more than " + std::to_string(maximum_size));
    }
    std::vector<double> numbers;
    for (size_t k = 0; k < value.size(); ++k) {
      if (!value[k].is_number() || !std::isfinite(value[k].get<double>())) {
        Fail(field + "[" + std::to_string(k) + "]", "expected a finite number");
      }
      numbers.push_back(value[k].get<double>());
    }
    return numbers;
  }

  template <int Rows, int Cols>
  Eigen::Matrix<double, Rows, Cols> Matrix(const Json& object, const std::string& key,
                                           const std::string& path) const {
    const Json& value = Field(object, key, path);
    const std::string field = Join(path, key);
    if (!value.is_array() || value.size() != Rows) {
      Fail(field, "expected " + std::to_string(Rows) + " rows");
    }
    Eigen::Matrix<double, Rows, Cols> matrix;
    for (int i = 0; i < Rows; ++i) {
      const Json& row = value[static_cast<size_t>(i)];
      if (!row.is_array() || row.size() != Cols) {
        Fail(field + "[" + std::to_string(i) + "]",
             "expected " + std::to_string(Cols) + " numbers");
      }
      for (int j = 0; j < Cols; ++j) {
        const Json& element = row[static_cast<size_t>(j)];
        if (!element.is_number() || !std::isfinite(element.get<double>())) {
          Fail(field + "[" + std::to_string(i) + "][" + std::to_string(j) + "]",
               "expected a finite number");
        }
        matrix(i, j) = element.get<double>();
      }
    }
    return matrix;
  }

  // A symmetric matrix (the sums and counts are symmetric by construction).
  template <int N>
  Eigen::Matrix<double, N, N> Symmetric(const Json& object, const std::string& key,
                                        const std::string& path) const {
    const Eigen::Matrix<double, N, N> matrix = Matrix<N, N>(object, key, path);
    const double asymmetry = (matrix - matrix.transpose()).cwiseAbs().maxCoeff();
    if (asymmetry > 1e-9 * std::max(1.0, matrix.cwiseAbs().maxCoeff())) {
      Fail(Join(path, key), "not symmetric (max |M - M^T| = " + ShortestNumber(asymmetry) + ")");
    }
    return matrix;
  }

  Eigen::Isometry3d Pose(const Json& object, const std::string& key,
                         const std::string& path) const {
    Eigen::Isometry3d pose;
    pose.matrix() = Matrix<4, 4>(object, key, path);
    try {
      ValidatePose(pose, "");
    } catch (const InputError& error) {
      Fail(Join(path, key), error.what());
    }
    return pose;
  }

  const std::string& name() const { return name_; }

 private:
  std::string name_;
};

ScaleModel ReadScale(const Reader& reader, const Json& options) {
  const std::string text = reader.Text(options, "scale", "options");
  if (text == "metric") return ScaleModel::kMetric;
  if (text == "common") return ScaleModel::kCommon;
  if (text == "per_motion") return ScaleModel::kPerMotion;
  reader.Fail("options.scale", "\"" + text + "\" is not metric, common or per_motion");
}

Forgetting ReadForgetting(const Reader& reader, const Json& options) {
  const std::string text = reader.Text(options, "forgetting", "options");
  if (text == "none") return Forgetting::kNone;
  if (text == "exponential") return Forgetting::kExponential;
  if (text == "directional") return Forgetting::kDirectional;
  reader.Fail("options.forgetting", "\"" + text + "\" is not none, exponential or directional");
}

int ReadWindow(const Reader& reader, const Json& object, const std::string& key,
               const std::string& path) {
  const std::int64_t window = reader.Integer(object, key, path, 1);
  if (window > 1000000) reader.Fail(Reader::Join(path, key), "larger than 1000000");
  return static_cast<int>(window);
}

OnlineOptions ReadOptions(const Reader& reader, const Json& root) {
  const Json& json = reader.Field(root, "options", "");
  OnlineOptions options;
  options.linear.scale = ReadScale(reader, json);
  options.linear.determinacy_factor = reader.Real(json, "determinacy_factor", "options");
  options.forgetting = ReadForgetting(reader, json);
  options.forgetting_factor = reader.Real(json, "forgetting_factor", "options");
  options.noise_window = ReadWindow(reader, json, "noise_window", "options");
  options.max_rotation_sigma_rad = reader.Real(json, "max_rotation_sigma_rad", "options");
  options.max_translation_sigma_m = reader.Real(json, "max_translation_sigma_m", "options");
  const std::string path = "options.keyframes";
  const Json& k = reader.Field(json, "keyframes", "options");
  KeyframeOptions& keyframes = options.keyframes;
  keyframes.min_rotation_rad = reader.Real(k, "min_rotation_rad", path);
  keyframes.min_translation_m = reader.Real(k, "min_translation_m", path);
  keyframes.min_motion_to_noise = reader.Real(k, "min_motion_to_noise", path);
  keyframes.camera_rotation_noise_rad = reader.Real(k, "camera_rotation_noise_rad", path);
  keyframes.camera_translation_noise_m = reader.Real(k, "camera_translation_noise_m", path);
  keyframes.robot_rotation_noise_rad = reader.Real(k, "robot_rotation_noise_rad", path);
  keyframes.robot_translation_noise_m = reader.Real(k, "robot_translation_noise_m", path);
  keyframes.gate_sigmas = reader.Real(k, "gate_sigmas", path);
  keyframes.check_pitch = reader.Boolean(k, "check_pitch", path);
  keyframes.min_pitch_angle_rad = reader.Real(k, "min_pitch_angle_rad", path);
  keyframes.noise_window = ReadWindow(reader, k, "noise_window", path);
  keyframes.max_consecutive_rejections = static_cast<int>(
      std::min<std::int64_t>(1000000000, reader.Integer(k, "max_consecutive_rejections", path, 1)));
  keyframes.max_keyframe_age_s = reader.Real(k, "max_keyframe_age_s", path);
  const std::string window_path = "options.window";
  const Json& w = reader.Field(json, "window", "options");
  const auto count = [&](const std::string& key, std::int64_t minimum) {
    return static_cast<int>(
        std::min<std::int64_t>(1000000, reader.Integer(w, key, window_path, minimum)));
  };
  options.window.capacity = count("capacity", 0);
  options.window.pose_length_m = reader.Real(w, "pose_length_m", window_path);
  options.window.min_stations = count("min_stations", 3);
  options.window.change_chi2 = reader.Real(w, "change_chi2", window_path);
  options.window.change_confirmations = count("change_confirmations", 1);
  options.window.min_stations_to_judge = count("min_stations_to_judge", 0);
  options.window.marginalize = reader.Boolean(w, "marginalize", window_path);
  options.window.prior_memory_s = reader.Real(w, "prior_memory_s", window_path);
  options.window.refine_after_absorbed = count("refine_after_absorbed", 1);
  options.window.min_stations_to_absorb = count("min_stations_to_absorb", 3);
  options.window.max_deferred = count("max_deferred", 0);
  options.window.detect_drift = reader.Boolean(w, "detect_drift", window_path);
  options.window.drift_chi2 = reader.Real(w, "drift_chi2", window_path);
  options.window.fixed_chi2 = reader.Real(w, "fixed_chi2", window_path);
  options.window.drift_confirmations = count("drift_confirmations", 1);
  options.window.drift_horizon_s = reader.Real(w, "drift_horizon_s", window_path);
  options.window.sample_interval_s = reader.Real(w, "sample_interval_s", window_path);
  return options;
}

LinearSystem ReadSystem(const Reader& reader, const Json& root) {
  const std::string path = "system";
  const Json& json = reader.Field(root, "system", "");
  LinearSystem system;
  system.motion_count = reader.Integer(json, "motion_count", path, 0);
  system.motion_weight = reader.Real(json, "motion_weight", path);
  if (system.motion_weight < 0.0) reader.Fail("system.motion_weight", "negative");
  system.rotation_normal = reader.Symmetric<9>(json, "rotation_normal", path);
  system.translation_gram = reader.Symmetric<13>(json, "translation_gram", path);
  system.projected_translation_gram =
      reader.Symmetric<12>(json, "projected_translation_gram", path);
  system.camera_axis_moment = reader.Symmetric<3>(json, "camera_axis_moment", path);
  system.robot_axis_moment = reader.Symmetric<3>(json, "robot_axis_moment", path);
  system.cross_axis_moment = reader.Matrix<3, 3>(json, "cross_axis_moment", path);
  system.rotation_noise_count = reader.Symmetric<9>(json, "rotation_noise_count", path);
  system.translation_noise_count = reader.Symmetric<13>(json, "translation_noise_count", path);
  system.projected_translation_noise_count =
      reader.Symmetric<12>(json, "projected_translation_noise_count", path);
  return system;
}

Keyframe ReadKeyframeAt(const Reader& reader, const Json& json, const std::string& path) {
  Keyframe keyframe;
  keyframe.station.fMe = reader.Pose(json, "fMe", path);
  keyframe.station.cMo = reader.Pose(json, "cMo", path);
  keyframe.time_s = reader.Real(json, "time_s", path);
  keyframe.index = reader.Integer(json, "index", path, 0);
  return keyframe;
}

std::optional<Keyframe> ReadKeyframe(const Reader& reader, const Json& object,
                                     const std::string& key) {
  const Json& json = reader.Field(object, key, "keyframes");
  if (json.is_null()) return std::nullopt;
  return ReadKeyframeAt(reader, json, "keyframes." + key);
}

std::vector<Keyframe> ReadKeyframes(const Reader& reader, const Json& object,
                                    const std::string& key, const std::string& path) {
  const Json& json = reader.Field(object, key, path);
  const std::string field = Reader::Join(path, key);
  if (!json.is_array()) reader.Fail(field, "expected a list of stations");
  std::vector<Keyframe> keyframes;
  for (size_t k = 0; k < json.size(); ++k) {
    keyframes.push_back(ReadKeyframeAt(reader, json[k], field + "[" + std::to_string(k) + "]"));
  }
  return keyframes;
}

StationWindowState ReadWindowState(const Reader& reader, const Json& root) {
  const std::string path = "window";
  const Json& json = reader.Field(root, "window", "");
  StationWindowState state;
  state.stations = ReadKeyframes(reader, json, "stations", path);
  state.suspects = ReadKeyframes(reader, json, "suspects", path);
  state.deferred = ReadKeyframes(reader, json, "deferred", path);
  state.changes = reader.Integer(json, "changes", path, 0);
  const Json& refinement = reader.Field(json, "refinement", path);
  if (!refinement.is_null()) {
    const std::string r_path = "window.refinement";
    WindowRefinement& r = state.refinement;
    r.valid = true;
    r.stations = static_cast<int>(
        std::min<std::int64_t>(1000000, reader.Integer(refinement, "stations", r_path, 0)));
    r.eMc = reader.Pose(refinement, "eMc", r_path);
    r.fMo = reader.Pose(refinement, "fMo", r_path);
    r.scale = reader.Real(refinement, "scale", r_path);
    if (!(r.scale > 0.0)) reader.Fail(r_path + ".scale", "not positive");
    r.eMc_covariance = reader.Symmetric<6>(refinement, "eMc_covariance", r_path);
    r.noise_covariance = reader.Symmetric<6>(refinement, "noise_covariance", r_path);
    const std::vector<double> robot = reader.Reals(refinement, "robot_noise", r_path, 2);
    if (robot.size() != 2 || robot[0] < 0.0 || robot[1] < 0.0) {
      reader.Fail(r_path + ".robot_noise", "expected [translation_m, rotation_rad], both >= 0");
    }
    r.robot_noise = {robot[0], robot[1]};
    r.time_s = reader.Real(refinement, "time_s", r_path);
    r.drifting = reader.Boolean(refinement, "drifting", r_path);
    r.drift_rate = reader.Matrix<6, 1>(refinement, "drift_rate", r_path);
    r.drift_covariance = reader.Symmetric<6>(refinement, "drift_covariance", r_path);
    r.drift_statistic = reader.Real(refinement, "drift_statistic", r_path);
    if (!(r.drift_statistic >= 0.0)) reader.Fail(r_path + ".drift_statistic", "negative");
  }
  const Json& prior = reader.Field(json, "prior", path);
  if (!prior.is_null()) {
    const std::string p_path = "window.prior";
    calib::RefinementPrior& p = state.prior;
    p.eMc = reader.Pose(prior, "eMc", p_path);
    p.fMo = reader.Pose(prior, "fMo", p_path);
    p.scale = reader.Real(prior, "scale", p_path);
    if (!(p.scale > 0.0)) reader.Fail(p_path + ".scale", "not positive");
    p.information = reader.Symmetric<13>(prior, "information", p_path);
    p.gradient = reader.Matrix<13, 1>(prior, "gradient", p_path);
    p.cost = reader.Real(prior, "cost", p_path);
    p.stations = reader.Real(prior, "stations", p_path);
    if (!(p.cost >= 0.0)) reader.Fail(p_path + ".cost", "negative");
    if (!(p.stations > 0.0))
      reader.Fail(p_path + ".stations", "not positive (an empty prior is null)");
    state.prior_time_s = reader.Real(prior, "time_s", p_path);
  }
  state.drifting = reader.Boolean(json, "drifting", path);
  state.drift_votes = static_cast<int>(
      std::min<std::int64_t>(1000000, reader.Integer(json, "drift_votes", path, 0)));
  if (!reader.Field(json, "drift_vote_time_s", path).is_null()) {
    state.drift_vote_time_s = reader.Real(json, "drift_vote_time_s", path);
  }
  state.drifts = reader.Integer(json, "drifts", path, 0);
  return state;
}

KeyframeState ReadKeyframeState(const Reader& reader, const Json& root, int window) {
  const std::string path = "keyframes";
  const Json& json = reader.Field(root, "keyframes", "");
  KeyframeState state;
  state.keyframe = ReadKeyframe(reader, json, "keyframe");
  state.pending = ReadKeyframe(reader, json, "pending");
  if (state.pending && !state.keyframe) {
    reader.Fail("keyframes.pending", "a pending keyframe without a keyframe");
  }
  const std::string motion_path = "keyframes.pending_motion";
  const Json& motion = reader.Field(json, "pending_motion", path);
  state.pending_motion.A = reader.Pose(motion, "A", motion_path);
  state.pending_motion.B = reader.Pose(motion, "B", motion_path);
  state.pending_motion.from = static_cast<int>(
      std::min<std::int64_t>(2147483647, reader.Integer(motion, "from", motion_path, 0)));
  state.pending_motion.to = static_cast<int>(
      std::min<std::int64_t>(2147483647, reader.Integer(motion, "to", motion_path, 0)));
  state.last_time_s = reader.Real(json, "last_time_s", path);
  state.consecutive_rejections = static_cast<int>(
      std::min<std::int64_t>(1000000000, reader.Integer(json, "consecutive_rejections", path, 0)));
  state.pending_failures = static_cast<int>(
      std::min<std::int64_t>(2, reader.Integer(json, "pending_failures", path, 0)));
  const std::string counts_path = "keyframes.counts";
  const Json& counts = reader.Field(json, "counts", path);
  state.counts.stations = reader.Integer(counts, "stations", counts_path, 0);
  state.counts.accepted = reader.Integer(counts, "accepted", counts_path, 0);
  state.counts.too_close = reader.Integer(counts, "too_close", counts_path, 0);
  state.counts.rejected_angle = reader.Integer(counts, "rejected_angle", counts_path, 0);
  state.counts.rejected_pitch = reader.Integer(counts, "rejected_pitch", counts_path, 0);
  state.counts.replaced = reader.Integer(counts, "replaced", counts_path, 0);
  state.counts.restarts = reader.Integer(counts, "restarts", counts_path, 0);
  state.normalized_differences =
      reader.Reals(json, "normalized_differences", path, static_cast<size_t>(window));
  return state;
}


}  // namespace

std::string OnlineHandEyeToJson(const calib::OnlineHandEyeState& state) {
  const Json root{{"format", kFormat},
                  {"version", kVersion},
                  {"options", OptionsJson(state.options)},
                  {"system", SystemJson(state.system)},
                  {"invariant_residuals", state.invariant_residuals},
                  {"keyframes", KeyframeStateJson(state.keyframes)},
                  {"window", WindowStateJson(state.window)}};
  return JsonFileText(root, 1);
}

void SaveOnlineHandEye(const std::string& path, const calib::OnlineHandEye& updater) {
  WriteFileAtomically(path, OnlineHandEyeToJson(updater.state()));
}

calib::OnlineHandEyeState OnlineHandEyeStateFromJson(const std::string& text,
                                                     const std::string& name) {
  const Reader reader(name);
  const Json root = ParseJsonText(text, name);
  if (!root.is_object()) reader.Fail("", "expected a JSON object");
  if (reader.Text(root, "format", "") != kFormat) {
    reader.Fail("format",
                "not an eyeloop online hand-eye state (expected \"" + std::string(kFormat) + "\")");
  }
  const std::int64_t version = reader.Integer(root, "version", "", 0);
  if (version != kVersion) {
    reader.Fail("version", std::to_string(version) + " is not supported (expected " +
                               std::to_string(kVersion) + ")");
  }
  calib::OnlineHandEyeState state;
  state.options = ReadOptions(reader, root);
  try {
    const calib::OnlineHandEye check(state.options);
  } catch (const InputError& error) {
    reader.Fail("options", error.what());
  }
  state.system = ReadSystem(reader, root);
  state.invariant_residuals = reader.Reals(root, "invariant_residuals", "",
                                           static_cast<size_t>(state.options.noise_window));
  state.keyframes = ReadKeyframeState(reader, root, state.options.keyframes.noise_window);
  state.window = ReadWindowState(reader, root);
  CheckOnlineHandEyePlausible(state, name);
  try {
    (void)calib::OnlineHandEye::FromState(state);
  } catch (const InputError& error) {
    reader.Fail("window", error.what());
  }
  return state;
}

calib::OnlineHandEye LoadOnlineHandEye(const std::string& path) {
  return calib::OnlineHandEye::FromState(OnlineHandEyeStateFromJson(ReadFileText(path), path));
}

calib::OnlineHandEye LoadOnlineHandEye(const std::string& path,
                                       const OnlineOptions& expected) {
  const calib::OnlineHandEyeState saved = OnlineHandEyeStateFromJson(ReadFileText(path), path);
  try {
    return calib::OnlineHandEye::Resume(saved, expected);
  } catch (const InputError& error) {
    throw InputError(path + ": " + error.what());
  }
}

}  // namespace eyeloop::io
