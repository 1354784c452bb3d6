// When could target-free calibration use the affine camera models of Lingrand (RR-3682)?
//   build/bin/bench_affine_models
// An affine model (para-perspective, orthographic) replaces the perspective projection by its
// first- or zeroth-order expansion about the scene's centroid; estimating motion with it pays
// off only when its modelling error is below the image noise, since the perspective model
// itself is exact for a calibrated camera. This prints, for the autocalibration demo's
// stations (a scene 1 m wide and 0.4 m deep, 0.6 m away, seen with a 56-degree field) and for
// the same stations and scene farther away through a longer lens (focal length scaled with the
// distance, so the scene fills the same image: a small field), the RMS and largest pixel
// distance between each approximation and the perspective image (docs/benchmarks/autocalibration.md).
#include "projection/camera_model.h"
#include "sim/feature_simulator.h"
#include "sim/scene_stations.h"
#include "sim/station_simulator.h"

#include <cmath>
#include <cstdio>
#include <vector>

int main() {
  using namespace eyeloop;
  // The demo's scene: x +-0.5, y +-0.4, z -0.2..0.2 m.
  const std::vector<Eigen::Vector3d> points = sim::LayeredScenePoints(2000, 1);
  std::printf("%-10s %-10s %-10s %-18s %12s %12s\n", "distance", "focal px", "field deg", "model",
              "RMS px", "max px");
  for (const double distance : {0.6, 1.5, 3.0, 6.0, 12.0, 24.0}) {
    projection::PinholeIntrinsics intrinsics;
    intrinsics.alpha_u = intrinsics.alpha_v = 600.0 * distance / 0.6;
    intrinsics.u0 = 320.0;
    intrinsics.v0 = 240.0;
    const double field_deg = 2.0 * std::atan(320.0 / intrinsics.alpha_u) * 180.0 / M_PI;
    sim::SceneStationOptions options;
    options.viewing_distance_m = distance;
    const sim::SceneStations stations =
        sim::SimulateSceneStations(options, sim::DefaultHandEye(1), Eigen::Isometry3d::Identity());
    for (const projection::ProjectionModel model : {projection::ProjectionModel::kParaPerspective,
                                                    projection::ProjectionModel::kOrthographic}) {
      double squares = 0.0, largest = 0.0;
      int count = 0;
      for (const Eigen::Isometry3d& cMw : stations.cMw) {
        const projection::Camera perspective = projection::CameraLookingAt(
            projection::ProjectionModel::kPerspective, intrinsics, cMw, Eigen::Vector3d::Zero());
        const projection::Camera affine =
            projection::CameraLookingAt(model, intrinsics, cMw, Eigen::Vector3d::Zero());
        for (const Eigen::Vector3d& point : points) {
          const Eigen::Vector2d exact = projection::Project(perspective, point);
          if (exact.x() < 0 || exact.y() < 0 || exact.x() > 639 || exact.y() > 479) continue;
          const double error = (projection::Project(affine, point) - exact).norm();
          squares += error * error;
          largest = std::max(largest, error);
          ++count;
        }
      }
      std::printf("%-10.1f %-10.0f %-10.1f %-18s %12.3f %12.3f\n", distance, intrinsics.alpha_u,
                  field_deg, projection::ModelName(model).c_str(), std::sqrt(squares / count),
                  largest);
    }
  }
  return 0;
}
