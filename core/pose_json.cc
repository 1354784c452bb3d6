#include "core/pose_json.h"

#include "core/pose.h"

namespace eyeloop {
namespace {

template <int N>
Eigen::Matrix<double, N, 1> NumberArray(const nlohmann::json& object, const char* key,
                                        const std::string& where) {
  const auto fail = [&] {
    throw InputError(where + ": \"" + key + "\" must be an array of " + std::to_string(N) +
                     " numbers");
  };
  const auto found = object.find(key);
  if (found == object.end() || !found->is_array() || found->size() != N) fail();
  Eigen::Matrix<double, N, 1> out;
  for (int i = 0; i < N; ++i) {
    const nlohmann::json& element = (*found)[static_cast<size_t>(i)];
    if (!element.is_number()) fail();
    out(i) = element.get<double>();
  }
  return out;
}

}  // namespace

nlohmann::ordered_json PoseToJson(const Eigen::Isometry3d& aMb) {
  const Eigen::Vector3d t = aMb.translation();
  const Eigen::Vector4d q = QuaternionWxyz(aMb.linear());
  return {{"translation", {t.x(), t.y(), t.z()}}, {"quaternion_wxyz", {q(0), q(1), q(2), q(3)}}};
}

Eigen::Isometry3d PoseFromJson(const nlohmann::json& object, const std::string& where) {
  if (!object.is_object()) {
    throw InputError(where + ": expected an object with \"translation\" and \"quaternion_wxyz\"");
  }
  const Eigen::Vector3d translation = NumberArray<3>(object, "translation", where);
  const Eigen::Vector4d wxyz = NumberArray<4>(object, "quaternion_wxyz", where);
  try {
    return PoseFromTranslationQuaternion(translation, wxyz);
  } catch (const InputError& error) {
    throw InputError(where + ": " + error.what());
  }
}

}  // namespace eyeloop
