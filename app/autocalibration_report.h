// What `eyeloop autocalibrate` and `eyeloop demo --autocalibrate` say about a target-free
// calibration beyond the estimate itself: each image pair's model and why, each image's
// placement, the scale model, as text and as JSON.
#pragma once

#include "autocalib/autocalibration.h"

#include <nlohmann/json.hpp>

#include <ostream>
#include <string>
#include <vector>

namespace eyeloop::app {

/// One line per pair ("image-0.png -> image-1.png: essential, 812 of 1130 matches, chained;
/// <reason>") and per image left out, then the scale model and the reconstruction's figures.
void PrintAutocalibrationReport(std::ostream& out, const autocalib::AutocalibrationResult& result,
                                const std::vector<std::string>& image_names);

/// Writes the reconstruction's scene points as a PLY file (ply_file.h): in metres when one
/// common lambda is determined, else in the reconstruction's unit, the header comments naming
/// `title`, the frame (each segment's origin image) and the unit.
/// @return the number of points written.
/// @throws InputError when the file cannot be written.
int WriteScenePly(const std::string& path, const autocalib::AutocalibrationResult& result,
                  const std::vector<std::string>& image_names, const std::string& title);

/// {"scale_model": "common" | "per-motion", "segments": n, "reprojection_rms_px": r,
///  "points": n, "images": [{"name", "keypoints", "placed", "segment", "observations", "how"}],
///  "pairs": [{"from", "to", "matches", "model", "inliers", "chained", "rms_px",
///             "median_parallax_px", "gric": {...}, "reason"}], "images_used": [...],
///  "scaled_motions": [{"from", "to", "scale"}] (per-motion only: estimate.scales by motion),
///  "notes": "..."}
nlohmann::ordered_json AutocalibrationToJson(const autocalib::AutocalibrationResult& result,
                                             const std::vector<std::string>& image_names);

}  // namespace eyeloop::app
