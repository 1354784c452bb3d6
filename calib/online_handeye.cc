#include "calib/online_handeye.h"

#include "calib/input_error.h"
#include "calib/rotation.h"
#include "calib/station_io.h"

#include <Eigen/Eigenvalues>
#include <nlohmann/json.hpp>

#include <charconv>
#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>
#include <utility>

namespace eyeloop::calib {
namespace {

using Json = nlohmann::json;

constexpr const char* kFormat = "eyeloop.online_handeye";
constexpr int kVersion = 4;

// The shortest form that reads back to the same double (0.98, not 0.97999999999999998).
std::string Number(double value) {
  char buffer[32];
  const std::to_chars_result result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

void ValidateOptions(const OnlineOptions& options) {
  const auto fail = [](const std::string& message) {
    throw InputError("OnlineOptions: " + message);
  };
  if (!(options.forgetting_factor > 0.0 && options.forgetting_factor <= 1.0)) {
    fail("forgetting_factor " + Number(options.forgetting_factor) + " is not in (0, 1]");
  }
  if (!(std::isfinite(options.linear.determinacy_factor) &&
        options.linear.determinacy_factor > 0.0)) {
    fail("linear.determinacy_factor " + Number(options.linear.determinacy_factor) + " is not > 0");
  }
  if (options.noise_window < 1) {
    fail("noise_window " + std::to_string(options.noise_window) + " is not >= 1");
  }
  if (!(options.max_rotation_sigma_rad >= 0.0) || !(options.max_translation_sigma_m >= 0.0)) {
    fail("max_rotation_sigma_rad and max_translation_sigma_m must be >= 0");
  }
}

StationWindow WindowFor(const OnlineOptions& options, const StationWindowState* state = nullptr) {
  StationWindowOptions window = options.window;
  // Per-motion scales share no scene: there is no fixed target to refine against.
  if (options.linear.scale == ScaleModel::kPerMotion) window.capacity = 0;
  const bool estimate_scale = options.linear.scale == ScaleModel::kCommon;
  if (state == nullptr) return StationWindow(window, estimate_scale);
  return StationWindow(window, estimate_scale, *state);
}

KeyframeOptions KeyframeOptionsFor(const OnlineOptions& options) {
  KeyframeOptions keyframes = options.keyframes;
  // n_A . t_A is comparable with n_B . t_B only for metric camera translations.
  if (options.linear.scale != ScaleModel::kMetric) keyframes.check_pitch = false;
  return keyframes;
}

// A cheap check first, so that the common case builds no message (and allocates nothing).
bool LooksRigid(const Eigen::Isometry3d& pose) {
  const Eigen::Matrix4d& matrix = pose.matrix();
  if (!matrix.allFinite() || matrix.row(3) != Eigen::RowVector4d(0.0, 0.0, 0.0, 1.0)) return false;
  const Eigen::Matrix3d R = matrix.topLeftCorner<3, 3>();
  return (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <=
             kRotationTolerance &&
         R.determinant() > 0.0;
}

void ValidateMotionPose(const Eigen::Isometry3d& pose, std::int64_t index, const char* which) {
  if (LooksRigid(pose)) return;
  const std::string where = "motion " + std::to_string(index) + " " + which;
  ValidatePose(pose, where);
  throw InputError(where + ": not a rigid transform");
}

std::string ToString(ScaleModel scale) {
  switch (scale) {
    case ScaleModel::kMetric:
      return "metric";
    case ScaleModel::kCommon:
      return "common";
    case ScaleModel::kPerMotion:
      return "per_motion";
  }
  return "metric";
}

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
              {"min_stations_to_judge", options.min_stations_to_judge}};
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
  Json stations = Json::array(), suspects = Json::array();
  for (const Keyframe& keyframe : state.stations) stations.push_back(KeyframeJson(keyframe));
  for (const Keyframe& keyframe : state.suspects) suspects.push_back(KeyframeJson(keyframe));
  Json refinement;  // null
  if (state.refinement.valid) {
    const WindowRefinement& r = state.refinement;
    refinement = Json{{"stations", r.stations},
                      {"eMc", MatrixJson(r.eMc.matrix())},
                      {"fMo", MatrixJson(r.fMo.matrix())},
                      {"scale", r.scale},
                      {"eMc_covariance", MatrixJson(r.eMc_covariance)},
                      {"noise_covariance", MatrixJson(r.noise_covariance)},
                      {"robot_noise",
                       Json::array({r.robot_noise.translation_m, r.robot_noise.rotation_rad})}};
  }
  return Json{{"stations", stations},
              {"suspects", suspects},
              {"changes", state.changes},
              {"refinement", refinement}};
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
      Fail(Join(path, key), "not symmetric (max |M - M^T| = " + Number(asymmetry) + ")");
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
  }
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

std::string ToString(Forgetting forgetting) {
  switch (forgetting) {
    case Forgetting::kNone:
      return "none";
    case Forgetting::kExponential:
      return "exponential";
    case Forgetting::kDirectional:
      return "directional";
  }
  return "none";
}

OnlineHandEye::OnlineHandEye(const OnlineOptions& options)
    : options_(options),
      invariant_residuals_((ValidateOptions(options), options.noise_window)),
      keyframes_(KeyframeOptionsFor(options)),
      window_(WindowFor(options)) {}

void OnlineHandEye::AddMotion(const Motion& motion) {
  ValidateMotionPose(motion.A, system_.motion_count, "A");
  ValidateMotionPose(motion.B, system_.motion_count, "B");
  invariant_residuals_.Push(RotationAngle(motion.A.linear()) - RotationAngle(motion.B.linear()));
  const double beta = options_.forgetting_factor;
  switch (options_.forgetting) {
    case Forgetting::kNone:
      break;
    case Forgetting::kExponential:
      ForgetExponentially(beta, &system_);
      break;
    case Forgetting::kDirectional:
      ForgetDirectionally(motion, beta, &system_);
      break;
  }
  calib::AddMotion(motion, &system_);
}

StationResult OnlineHandEye::AddStation(const Station& station, double time_s) {
  // Checked before the window judges it, as Observe would (a non-finite pose is no suspect).
  if (!LooksRigid(station.fMe) || !LooksRigid(station.cMo) || !std::isfinite(time_s)) {
    const std::string where = "station " + std::to_string(keyframes_.counts().stations);
    ValidatePose(station.fMe, where + " fMe");
    ValidatePose(station.cMo, where + " cMo");
    if (!std::isfinite(time_s)) throw InputError(where + ": time is not finite");
  }
  StationResult result;
  // A held-back station takes the index the keyframe selector would give the next one; the
  // station that confirms a change is then the same index in the window and as a keyframe.
  result.window = window_.Judge(Keyframe{station, time_s, keyframes_.counts().stations});
  if (result.window == WindowEvent::kSuspect) return result;
  if (result.window == WindowEvent::kChanged) {
    // The sums and the keyframes describe the old mount: both restart with this station.
    system_ = LinearSystem{};
    keyframes_.Forget();
  }
  const std::optional<Keyframe> from = keyframes_.keyframe();
  result.keyframe = keyframes_.Observe(station, time_s);
  if (!result.keyframe.motion) return result;
  AddMotion(*result.keyframe.motion);
  if (!window_.enabled()) return result;
  // The motion's two stations: the keyframe it starts from (unless the window has it from the
  // motion before) and the one it just confirmed.
  if (from && !window_.Contains(from->index)) window_.Add(*from);
  if (!window_.Contains(keyframes_.keyframe()->index)) window_.Add(*keyframes_.keyframe());
  const OnlineEstimate linear = Solve();
  if (window_.refinement().valid || linear.estimate.observability == Observability::kFull) {
    window_.Refine(linear.estimate.eMc, linear.estimate.scale.value_or(1.0));
  }
  return result;
}

double OnlineHandEye::RotationNoise() const {
  return RotationNoiseFromInvariantResiduals(invariant_residuals_.InOrder());
}

OnlineEstimate OnlineHandEye::Solve() const {
  OnlineEstimate result;
  result.rotation_noise_rad = RotationNoise();
  result.effective_motion_count = system_.motion_weight;
  const LinearSolution solution =
      SolveLinearSystem(system_, result.rotation_noise_rad, options_.linear);
  result.estimate = solution.estimate;
  result.uncertainty = UncertaintyOfLinearSolution(system_, solution, options_.linear);
  HandEyeEstimate& estimate = result.estimate;
  if (estimate.observability == Observability::kFull ||
      estimate.observability == Observability::kTranslationUpToLine) {
    estimate.covariance = result.uncertainty.covariance;
  }
  if (system_.motion_count > 0 && solution.rotation_floors(1) > 0.0) {
    result.rotation_excitation = solution.rotation_eigenvalues(1) / solution.rotation_floors(1);
  }
  if (solution.rotation_source != RotationSource::kNone && solution.translation_floors(0) > 0.0) {
    result.translation_excitation =
        solution.translation_eigenvalues(0) / solution.translation_floors(0);
  }
  result.rotation_usable = estimate.IsRotationUsable() &&
                           result.uncertainty.rotation_sigma_rad <= options_.max_rotation_sigma_rad;
  result.translation_usable =
      result.rotation_usable && estimate.IsTranslationUsable() &&
      result.uncertainty.translation_sigma_m <= options_.max_translation_sigma_m;
  result.refined = window_.refinement();
  result.refined_usable = result.refined.valid && estimate.observability == Observability::kFull &&
                          result.refined.RotationSigma() <= options_.max_rotation_sigma_rad &&
                          result.refined.TranslationSigma() <= options_.max_translation_sigma_m;
  return result;
}

std::string OnlineHandEye::ToJson() const {
  const Json root{{"format", kFormat},
                  {"version", kVersion},
                  {"options", OptionsJson(options_)},
                  {"system", SystemJson(system_)},
                  {"invariant_residuals", invariant_residuals_.InOrder()},
                  {"keyframes", KeyframeStateJson(keyframes_.state())},
                  {"window", WindowStateJson(window_.state())}};
  return root.dump(1) + "\n";
}

void OnlineHandEye::Save(const std::string& path) const { WriteFileAtomically(path, ToJson()); }

OnlineHandEye OnlineHandEye::FromJson(const std::string& text, const std::string& name) {
  const Reader reader(name);
  Json root;
  try {
    root = Json::parse(text);
  } catch (const Json::exception& error) {
    reader.Fail("", std::string("not valid JSON: ") + error.what());
  }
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
  const OnlineOptions options = ReadOptions(reader, root);
  std::optional<OnlineHandEye> updater;
  try {
    updater.emplace(options);
  } catch (const InputError& error) {
    reader.Fail("options", error.what());
  }
  updater->system_ = ReadSystem(reader, root);
  for (const double residual :
       reader.Reals(root, "invariant_residuals", "", static_cast<size_t>(options.noise_window))) {
    updater->invariant_residuals_.Push(residual);
  }
  const KeyframeState state = ReadKeyframeState(reader, root, options.keyframes.noise_window);
  updater->keyframes_ = KeyframeSelector(KeyframeOptionsFor(options), state);
  const StationWindowState window = ReadWindowState(reader, root);
  try {
    updater->window_ = WindowFor(options, &window);
  } catch (const InputError& error) {
    reader.Fail("window", error.what());
  }
  return std::move(*updater);
}

OnlineHandEye OnlineHandEye::Load(const std::string& path) {
  std::ifstream file(path);
  if (!file) throw InputError(path + ": cannot open for reading");
  std::stringstream text;
  text << file.rdbuf();
  if (file.bad()) throw InputError(path + ": cannot read");
  return FromJson(text.str(), path);
}

OnlineHandEye OnlineHandEye::Load(const std::string& path, const OnlineOptions& expected) {
  OnlineHandEye updater = Load(path);
  const OnlineOptions& saved = updater.options_;
  const auto mismatch = [&](const std::string& field, const std::string& was,
                            const std::string& wanted) {
    throw InputError(path + ": saved with " + field + " " + was + ", expected " + wanted);
  };
  if (saved.linear.scale != expected.linear.scale) {
    mismatch("scale", ToString(saved.linear.scale), ToString(expected.linear.scale));
  }
  if (saved.forgetting != expected.forgetting) {
    mismatch("forgetting", ToString(saved.forgetting), ToString(expected.forgetting));
  }
  if (saved.forgetting_factor != expected.forgetting_factor) {
    mismatch("forgetting_factor", Number(saved.forgetting_factor),
             Number(expected.forgetting_factor));
  }
  if (saved.noise_window != expected.noise_window) {
    mismatch("noise_window", std::to_string(saved.noise_window),
             std::to_string(expected.noise_window));
  }
  if (saved.keyframes.noise_window != expected.keyframes.noise_window) {
    mismatch("keyframes.noise_window", std::to_string(saved.keyframes.noise_window),
             std::to_string(expected.keyframes.noise_window));
  }
  OnlineHandEye restored(expected);
  restored.system_ = updater.system_;
  restored.invariant_residuals_ = updater.invariant_residuals_;
  restored.keyframes_ = KeyframeSelector(KeyframeOptionsFor(expected), updater.keyframes_.state());
  if (saved.window.capacity != expected.window.capacity) {
    mismatch("window.capacity", std::to_string(saved.window.capacity),
             std::to_string(expected.window.capacity));
  }
  const StationWindowState window = updater.window_.state();
  restored.window_ = WindowFor(expected, &window);
  return restored;
}

}  // namespace eyeloop::calib
