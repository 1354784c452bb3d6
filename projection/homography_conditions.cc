#include "projection/homography_conditions.h"

#include <Eigen/LU>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace eyeloop::projection {
namespace {

struct UnitPlane {
  Eigen::Vector3d normal;
  double offset;
};

UnitPlane Normalised(const Eigen::Hyperplane<double, 3>& plane, const char* where) {
  const double norm = plane.normal().norm();
  if (!plane.normal().allFinite() || !std::isfinite(plane.offset()) || !(norm > 0.0)) {
    throw InputError(std::string(where) + ": the plane's normal is zero or not finite");
  }
  return {plane.normal() / norm, plane.offset() / norm};
}

// The columns are homogeneous points spanning the plane: two directions in it and one point.
Eigen::Matrix<double, 4, 3> PlaneBasis(const UnitPlane& plane) {
  const Eigen::Vector3d tangent1 = plane.normal.unitOrthogonal();
  const Eigen::Vector3d tangent2 = plane.normal.cross(tangent1);
  Eigen::Matrix<double, 4, 3> Q;
  Q << tangent1, tangent2, -plane.offset * plane.normal, 0.0, 0.0, 1.0;
  return Q;
}

double AngleBetweenLines(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), std::abs(a.dot(b)));
}

std::string MotionConditionName(ProjectionModel model) {
  switch (model) {
    case ProjectionModel::kPerspective:
      return "perspective, motion condition: no translation (the optical centres coincide)";
    case ProjectionModel::kParaPerspective:
      return "para-perspective, motion condition: the directions of projection (rays to the "
             "centroids) are parallel; for one viewing direction in both cameras, the rotation "
             "axis is along it";
    case ProjectionModel::kOrthoPerspective:
      return "ortho-perspective, motion condition: the directions of projection (rays to the "
             "centroids) are parallel";
    case ProjectionModel::kOrthographic:
      return "orthographic, motion condition: the optical axes are parallel (rotation axis along "
             "the optical axis, any translation)";
  }
  return "";
}

std::string PlaneConditionName(ProjectionModel model) {
  if (model == ProjectionModel::kPerspective) {
    return "perspective, geometric condition: a scene plane through neither optical centre";
  }
  if (model == ProjectionModel::kOrthographic) {
    return "orthographic, geometric condition: a scene plane parallel to neither optical axis";
  }
  return ModelName(model) +
         ", geometric condition: a scene plane parallel to neither direction of projection "
         "(through the centroid: not through the optical centre)";
}

}  // namespace

Eigen::Matrix3d CommonCentreHomography(const Matrix34d& P1, const Matrix34d& P2) {
  const Eigen::Matrix<double, 4, 3> P1_pseudo_inverse =
      P1.transpose() * (P1 * P1.transpose()).inverse();
  const Eigen::Matrix3d H = P2 * P1_pseudo_inverse;
  return H / H.norm();
}

Eigen::Matrix3d PlaneInducedHomography(const Matrix34d& P1, const Matrix34d& P2,
                                       const Eigen::Hyperplane<double, 3>& w_plane) {
  const Eigen::Matrix<double, 4, 3> Q = PlaneBasis(Normalised(w_plane, "plane homography"));
  const Eigen::Matrix3d image1_of_plane = P1 * Q;
  // A dynamic-size SVD: GCC 12 warns falsely of uninitialised singular values for the 3x3 one.
  const Eigen::MatrixXd image1_dynamic = image1_of_plane;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(image1_dynamic);
  if (!(svd.singularValues()(2) > 1e-12 * svd.singularValues()(0))) {
    throw InputError("plane homography: the plane contains camera 1's centre, its image is a line");
  }
  const Eigen::Matrix3d H = P2 * Q * image1_of_plane.inverse();
  return H / H.norm();
}

HomographyConditions CheckHomographyConditions(
    const Camera& camera1, const Camera& camera2,
    const std::optional<Eigen::Hyperplane<double, 3>>& w_plane,
    const HomographyConditionOptions& options) {
  if (camera1.model != camera2.model) {
    throw InputError("homography conditions: the cameras' models differ (" +
                     ModelName(camera1.model) + " and " + ModelName(camera2.model) + ")");
  }
  if (!(options.distance_tolerance >= 0.0) || !(options.angle_tolerance >= 0.0)) {
    throw InputError("homography conditions: tolerances must be >= 0");
  }
  const Matrix34d P1 = ProjectionMatrix(camera1);
  const Matrix34d P2 = ProjectionMatrix(camera2);
  const CameraCentre centre1 = CentreOf(camera1);
  const CameraCentre centre2 = CentreOf(camera2);
  const bool perspective = camera1.model == ProjectionModel::kPerspective;
  const double tolerance = perspective ? options.distance_tolerance : options.angle_tolerance;
  const char* unit = perspective ? " m" : " rad";

  HomographyConditions result;
  result.centre_separation =
      perspective ? (centre1.w_point_or_direction - centre2.w_point_or_direction).norm()
                  : AngleBetweenLines(centre1.w_point_or_direction, centre2.w_point_or_direction);
  result.motion = result.centre_separation <= tolerance;

  result.plane_clearance = std::numeric_limits<double>::quiet_NaN();
  if (w_plane.has_value()) {
    const UnitPlane plane = Normalised(*w_plane, "homography conditions");
    const auto clearance = [&](const CameraCentre& centre) {
      const double along_normal = plane.normal.dot(centre.w_point_or_direction);
      return perspective ? std::abs(along_normal + plane.offset)
                         : std::asin(std::min(1.0, std::abs(along_normal)));
    };
    result.plane_clearance = std::min(clearance(centre1), clearance(centre2));
    result.scene_plane = result.plane_clearance > tolerance;
  }

  std::ostringstream description;
  if (result.motion) {
    description << MotionConditionName(camera1.model);
    result.H = CommonCentreHomography(P1, P2);
  } else if (result.scene_plane) {
    description << PlaneConditionName(camera1.model);
    result.H = PlaneInducedHomography(P1, P2, *w_plane);
  } else {
    description << ModelName(camera1.model) << ": no homography; the centres are "
                << result.centre_separation << unit << " apart";
    if (w_plane.has_value()) {
      description << " and the plane is within " << result.plane_clearance << unit
                  << " of a centre";
    } else {
      description << " and no scene plane was given";
    }
  }
  result.description = description.str();
  return result;
}

}  // namespace eyeloop::projection
