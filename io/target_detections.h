// What `eyeloop poses` saw in each image it wrote a target pose for: the points its pose used,
// those left out as outliers and the reprojection RMS, beside the pose files of a ViSP pose
// folder (pose_cPo_detections.csv), for `eyeloop calibrate` to carry into its report.
#pragma once

#include <string>
#include <vector>

namespace eyeloop::io {

/// The file's name in a pose folder (beside pose_cPo_<index>.yaml).
inline constexpr const char* kTargetDetectionsFile = "pose_cPo_detections.csv";

/// Its header line; then one line per pose file, the image's path last (it may hold commas).
inline constexpr const char* kTargetDetectionsHeader =
    "index,points,rejected_points,reprojection_rms_px,image";

/// One image's detection: the index of its pose_cPo_<index>.yaml, the target points the pose
/// used and those left out as outliers, and their reprojection RMS (pixels).
struct TargetDetection {
  long index = 0;  ///< >= 0
  int points = 0;  ///< >= 1
  int rejected_points = 0;
  double reprojection_rms_px = 0.0;  ///< finite, >= 0
  std::string image;                 ///< not empty
};

/// The file's text for `detections`, one line each in the given order.
std::string TargetDetectionsCsv(const std::vector<TargetDetection>& detections);

/// Reads a detections file: the header kTargetDetectionsHeader (an optional UTF-8 byte-order
/// mark before it), then one detection per line; blank lines and lines starting with '#' are
/// skipped.
/// @throws InputError naming the file, the line and the column: unreadable or larger than
///         ReadFileText's bound; no or another header; fewer than 5 columns; an index, point
///         count or rejected count that is not a whole number in range (0..1e9; points >= 1);
///         an RMS that is not a finite number >= 0; an empty image; an index given twice.
std::vector<TargetDetection> ReadTargetDetections(const std::string& path);

}  // namespace eyeloop::io
