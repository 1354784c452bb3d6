#include "core/pose.h"

#include "core/text.h"

#include <cmath>

namespace eyeloop {

void CheckTranslationBound(double value, const std::string& what) {
  if (!(std::abs(value) <= kMaxTranslationM)) {
    throw InputError(what + ": " + ShortNumber(value) + " m is beyond the bound |translation| <= " +
                     ShortNumber(kMaxTranslationM) + " m");
  }
}

namespace {

void CheckTranslation(const Eigen::Vector3d& atb, const std::string& prefix) {
  static const char* const kAxes[] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) {
    CheckTranslationBound(atb[i], prefix + "translation " + kAxes[i]);
  }
}

}  // namespace

void ValidatePose(const Eigen::Isometry3d& pose, const std::string& where) {
  const std::string prefix = where.empty() ? std::string() : where + ": ";
  const auto fail = [&](const std::string& problem) { throw InputError(prefix + problem); };
  const Eigen::Matrix4d& matrix = pose.matrix();
  if (!matrix.allFinite()) fail("pose has a non-finite element (NaN or Inf)");
  CheckTranslation(pose.translation(), prefix);
  if (matrix.row(3) != Eigen::RowVector4d(0.0, 0.0, 0.0, 1.0)) {
    fail("bottom row of the 4x4 matrix is [" + ShortNumber(matrix(3, 0)) + ", " +
         ShortNumber(matrix(3, 1)) + ", " + ShortNumber(matrix(3, 2)) + ", " +
         ShortNumber(matrix(3, 3)) + "], expected [0, 0, 0, 1]");
  }
  const Eigen::Matrix3d aRb = matrix.topLeftCorner<3, 3>();
  const double orthogonality_error =
      (aRb.transpose() * aRb - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (orthogonality_error > kRotationTolerance) {
    fail("rotation is not orthonormal: max |R^T R - I| = " + ShortNumber(orthogonality_error) +
         " > " + ShortNumber(kRotationTolerance));
  }
  const double determinant = aRb.determinant();
  if (determinant < 0.0) {
    fail("rotation has determinant " + ShortNumber(determinant) +
         " (a reflection, not a rotation)");
  }
}

Eigen::Isometry3d PoseFromTranslationQuaternion(const Eigen::Vector3d& atb,
                                                const Eigen::Vector4d& wxyz) {
  if (!atb.allFinite() || !wxyz.allFinite()) {
    throw InputError("translation or quaternion has a non-finite element (NaN or Inf)");
  }
  CheckTranslation(atb, "");
  const double norm = wxyz.norm();
  if (!(std::abs(norm - 1.0) <= kQuaternionNormTolerance)) {
    throw InputError("quaternion (w, x, y, z) has norm " + ShortNumber(norm) +
                     " (expected 1 within " + ShortNumber(kQuaternionNormTolerance) + ")");
  }
  const Eigen::Quaterniond aqb(wxyz[0] / norm, wxyz[1] / norm, wxyz[2] / norm, wxyz[3] / norm);
  Eigen::Isometry3d aMb = Eigen::Isometry3d::Identity();
  aMb.linear() = aqb.toRotationMatrix();
  aMb.translation() = atb;
  return aMb;
}

Eigen::Vector4d QuaternionWxyz(const Eigen::Matrix3d& aRb) {
  const Eigen::Quaterniond aqb = Eigen::Quaterniond(aRb).normalized();
  Eigen::Vector4d wxyz(aqb.w(), aqb.x(), aqb.y(), aqb.z());
  bool flip = wxyz[0] < 0.0;
  if (wxyz[0] == 0.0) {
    for (int i = 1; i < 4; ++i) {
      if (wxyz[i] != 0.0) {
        flip = wxyz[i] < 0.0;
        break;
      }
    }
  }
  if (flip) wxyz = -wxyz;
  wxyz.array() += 0.0;  // -0 -> +0, so that files never show "-0"
  return wxyz;
}

}  // namespace eyeloop
