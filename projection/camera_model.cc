#include "projection/camera_model.h"

#include <cmath>
#include <sstream>

namespace eyeloop::projection {
namespace {

void RequireFinite(double value, const char* name, const char* where) {
  if (!std::isfinite(value)) {
    throw InputError(std::string(where) + ": " + name + " is not finite");
  }
}

void RequirePositive(double value, const char* name, const char* where) {
  RequireFinite(value, name, where);
  if (!(value > 0.0)) {
    std::ostringstream message;
    message << where << ": " << name << " must be > 0, got " << value;
    throw InputError(message.str());
  }
}

// Z0 > 0: the approximations linearise about a centroid in front of the camera.
void ValidateCentroid(const Eigen::Vector3d& c_centroid, const char* where) {
  RequireFinite(c_centroid.x(), "centroid X0", where);
  RequireFinite(c_centroid.y(), "centroid Y0", where);
  RequirePositive(c_centroid.z(), "centroid depth Z0", where);
}

Eigen::Matrix3d PinholeMatrix(const PinholeIntrinsics& k) {
  Eigen::Matrix3d K;
  K << k.alpha_u, k.gamma, k.u0, 0.0, k.alpha_v, k.v0, 0.0, 0.0, 1.0;
  return K;
}

}  // namespace

std::string ModelName(ProjectionModel model) {
  switch (model) {
    case ProjectionModel::kPerspective:
      return "perspective";
    case ProjectionModel::kParaPerspective:
      return "para-perspective";
    case ProjectionModel::kOrthoPerspective:
      return "ortho-perspective";
    case ProjectionModel::kOrthographic:
      return "orthographic";
  }
  return "unknown";
}

void ValidateIntrinsics(const PinholeIntrinsics& intrinsics) {
  constexpr const char* kWhere = "camera intrinsics";
  RequirePositive(intrinsics.alpha_u, "alpha_u", kWhere);
  RequirePositive(intrinsics.alpha_v, "alpha_v", kWhere);
  RequireFinite(intrinsics.gamma, "gamma", kWhere);
  RequireFinite(intrinsics.u0, "u0", kWhere);
  RequireFinite(intrinsics.v0, "v0", kWhere);
}

ModalParameters ModalParametersOf(ProjectionModel model) {
  switch (model) {
    case ProjectionModel::kPerspective:
      return {1, 1};
    case ProjectionModel::kParaPerspective:
      return {1, 0};
    case ProjectionModel::kOrthographic:
      return {0, 0};
    case ProjectionModel::kOrthoPerspective:
      break;
  }
  throw InputError("modal parameters: the " + ModelName(model) +
                   " model is not an instance of the combined model (RR-3682 eq. 6)");
}

ProjectionModel ModelOfModalParameters(const ModalParameters& modal) {
  if (modal.lambda == 1 && modal.mu == 1) return ProjectionModel::kPerspective;
  if (modal.lambda == 1 && modal.mu == 0) return ProjectionModel::kParaPerspective;
  if (modal.lambda == 0 && modal.mu == 0) return ProjectionModel::kOrthographic;
  std::ostringstream message;
  message << "modal parameters: (lambda, mu) = (" << modal.lambda << ", " << modal.mu
          << ") is not in RR-3682's table (valid: (1, 1), (1, 0), (0, 0))";
  throw InputError(message.str());
}

CombinedIntrinsics ParaPerspectiveFromPinhole(const PinholeIntrinsics& intrinsics,
                                              const Eigen::Vector3d& c_centroid) {
  return CombinedIntrinsicsOf(ProjectionModel::kParaPerspective, intrinsics, c_centroid);
}

CombinedIntrinsics CombinedIntrinsicsOf(ProjectionModel model, const PinholeIntrinsics& intrinsics,
                                        const Eigen::Vector3d& c_centroid) {
  ValidateIntrinsics(intrinsics);
  CombinedIntrinsics hat;
  hat.alpha_u = intrinsics.alpha_u;
  hat.alpha_v = intrinsics.alpha_v;
  hat.gamma = intrinsics.gamma;
  hat.u0 = intrinsics.u0;
  hat.v0 = intrinsics.v0;
  switch (model) {
    case ProjectionModel::kPerspective:
      return hat;
    case ProjectionModel::kOrthographic: {
      ValidateCentroid(c_centroid, "orthographic intrinsics");
      const double Z0 = c_centroid.z();
      hat.alpha_u /= Z0;
      hat.alpha_v /= Z0;
      hat.gamma /= Z0;
      return hat;
    }
    case ProjectionModel::kParaPerspective: {
      ValidateCentroid(c_centroid, "para-perspective intrinsics");
      const double X0 = c_centroid.x();
      const double Y0 = c_centroid.y();
      const double Z0 = c_centroid.z();
      const double u_shift = (intrinsics.alpha_u * X0 + intrinsics.gamma * Y0) / Z0;
      const double v_shift = intrinsics.alpha_v * Y0 / Z0;
      hat.alpha_u /= Z0;
      hat.alpha_v /= Z0;
      hat.gamma /= Z0;
      hat.beta_u = -u_shift / Z0;
      hat.beta_v = -v_shift / Z0;
      hat.u0 += u_shift;
      hat.v0 += v_shift;
      return hat;
    }
    case ProjectionModel::kOrthoPerspective:
      break;
  }
  throw InputError("combined intrinsics: the " + ModelName(model) +
                   " model has no column in RR-3682's table of intrinsic parameters");
}

PinholeAndCentroid PinholeFromParaPerspective(const CombinedIntrinsics& para, double Z0) {
  constexpr const char* kWhere = "para-perspective intrinsics";
  RequirePositive(para.alpha_u, "alpha_u", kWhere);
  RequirePositive(para.alpha_v, "alpha_v", kWhere);
  RequireFinite(para.gamma, "gamma", kWhere);
  RequireFinite(para.beta_u, "beta_u", kWhere);
  RequireFinite(para.beta_v, "beta_v", kWhere);
  RequireFinite(para.u0, "u0", kWhere);
  RequireFinite(para.v0, "v0", kWhere);
  RequirePositive(Z0, "Z0", kWhere);
  PinholeAndCentroid result;
  result.intrinsics.alpha_u = para.alpha_u * Z0;
  result.intrinsics.alpha_v = para.alpha_v * Z0;
  result.intrinsics.gamma = para.gamma * Z0;
  result.intrinsics.u0 = para.u0 + para.beta_u * Z0;
  result.intrinsics.v0 = para.v0 + para.beta_v * Z0;
  const double y_over_z = -para.beta_v / para.alpha_v;
  const double x_over_z =
      para.gamma / para.alpha_u * para.beta_v / para.alpha_v - para.beta_u / para.alpha_u;
  result.c_centroid = Eigen::Vector3d(x_over_z * Z0, y_over_z * Z0, Z0);
  return result;
}

Matrix34d CombinedProjectionMatrix(const ModalParameters& modal,
                                   const CombinedIntrinsics& intrinsics) {
  ModelOfModalParameters(modal);
  const double lambda = modal.lambda;
  const double mu = modal.mu;
  const CombinedIntrinsics& k = intrinsics;
  Matrix34d P;
  P << k.alpha_u, k.gamma, lambda * k.beta_u + mu * k.u0, (1.0 - mu) * k.u0,  //
      0.0, k.alpha_v, lambda * k.beta_v + mu * k.v0, (1.0 - mu) * k.v0,       //
      0.0, 0.0, mu, 1.0 - mu;
  return P;
}

Matrix34d CameraFrameProjectionMatrix(ProjectionModel model, const PinholeIntrinsics& intrinsics,
                                      const Eigen::Vector3d& c_centroid) {
  if (model != ProjectionModel::kOrthoPerspective) {
    return CombinedProjectionMatrix(ModalParametersOf(model),
                                    CombinedIntrinsicsOf(model, intrinsics, c_centroid));
  }
  ValidateIntrinsics(intrinsics);
  ValidateCentroid(c_centroid, "ortho-perspective projection");
  // M_a = M - (g . (M - M0)) g / |g|^2 with M0 = g: the affine map (I - g g^T / |g|^2) M + g.
  const Eigen::Vector3d& g = c_centroid;
  Matrix34d onto_plane;
  onto_plane.leftCols<3>() = Eigen::Matrix3d::Identity() - g * g.transpose() / g.squaredNorm();
  onto_plane.col(3) = g;
  return PinholeMatrix(intrinsics) * onto_plane;
}

Camera CameraLookingAt(ProjectionModel model, const PinholeIntrinsics& intrinsics,
                       const Eigen::Isometry3d& cMw, const Eigen::Vector3d& w_centroid) {
  Camera camera;
  camera.model = model;
  camera.intrinsics = intrinsics;
  camera.cMw = cMw;
  camera.c_centroid = cMw * w_centroid;
  return camera;
}

Matrix34d ProjectionMatrix(const Camera& camera) {
  return CameraFrameProjectionMatrix(camera.model, camera.intrinsics, camera.c_centroid) *
         camera.cMw.matrix();
}

CameraCentre CentreOf(const Camera& camera) {
  ProjectionMatrix(camera);  // validates the camera
  const Eigen::Matrix3d wRc = camera.cMw.linear().transpose();
  CameraCentre centre;
  switch (camera.model) {
    case ProjectionModel::kPerspective:
      centre.w_point_or_direction = camera.cMw.inverse().translation();
      return centre;
    case ProjectionModel::kParaPerspective:
    case ProjectionModel::kOrthoPerspective:
      centre.at_infinity = true;
      centre.w_point_or_direction = wRc * camera.c_centroid.normalized();
      return centre;
    case ProjectionModel::kOrthographic:
      centre.at_infinity = true;
      centre.w_point_or_direction = wRc.col(2);
      return centre;
  }
  return centre;
}

Eigen::Vector2d Project(const Camera& camera, const Eigen::Vector3d& w_point) {
  const Eigen::Vector3d m = ProjectionMatrix(camera) * w_point.homogeneous();
  if (!(std::abs(m.z()) > 0.0)) {
    throw InputError("projection: the point has no image (it lies in the camera's focal plane)");
  }
  return m.hnormalized();
}

}  // namespace eyeloop::projection
