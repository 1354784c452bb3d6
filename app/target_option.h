// The calibration target of `eyeloop poses`, from its command-line options: which target
// (AprilTag 36h11 or a grid of them, chessboard, circle grid, ChArUco board, ArUco grid board),
// its dimensions,
// checked before any image is read, and the estimator for it.
#pragma once

#include "app/option_parser.h"
#include "sim/printed_target.h"
#include "vision/apriltag_bundle_estimator.h"
#include "vision/apriltag_estimator.h"
#include "vision/apriltag_grid_estimator.h"
#include "vision/aruco_grid_estimator.h"
#include "vision/camera_intrinsics.h"
#include "vision/charuco_estimator.h"
#include "vision/chessboard_estimator.h"
#include "vision/circle_grid_estimator.h"
#include "vision/gray_image.h"
#include "vision/target_observation.h"

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace eyeloop::app {

/// The options' text, as given, or as a target file gives it (ReadTargetFile).
struct TargetOptionText {
  std::string target_file;  ///< --target-file: the description in a JSON file
  /// apriltag | apriltag-grid | apriltag-bundle (target file only) | chessboard | circle-grid |
  /// charuco | aruco-grid
  std::string target;
  std::string tag_size;
  std::string tag_id;
  std::string board;
  std::string square;
  std::string marker;
  std::string separation;
  std::string spacing;
  std::string first_marker;
  std::string dictionary;
  std::string min_corners;
  std::string min_markers;
  bool legacy_layout = false;
  /// apriltag-bundle: its tags, from a target file's "tags" only.
  std::vector<vision::AprilTagBundleTag> bundle_tags;
};

/// --target-file, or --target, --tag-size, --tag-id, --board, --square, --marker, --separation,
/// --spacing, --first-marker, --dictionary, --min-corners, --min-markers, --legacy-layout.
void AddTargetOptions(OptionParser& parser, TargetOptionText* text);

/// The target described by the JSON file `path`: one object whose keys are the options' names
/// without their dashes ("target", "board", "square", "marker", "dictionary", "legacy-layout",
/// ...), each value a string, a number (a board: "7x5" or [7, 5]) or, for "legacy-layout", a
/// boolean; for example
///   {"target": "charuco", "board": [7, 5], "square": 0.03, "marker": 0.022,
///    "dictionary": "5X5_100"}
/// and, for an "apriltag-bundle", "tags": an array of {"id": N, "size": M, "centre": [X, Y]
/// (metres), "angle": DEG (optional, 0)}, the tags in the bundle's frame o
/// (vision/apriltag_bundle_estimator.h).
/// The values are then checked as the options are (TargetEstimator).
/// @throws InputError naming the file and the key: unreadable or not JSON, not an object, an
///         unknown key, a value of the wrong type.
TargetOptionText ReadTargetFile(const std::string& path);

/// The targets and their frames o, for a command's --help.
extern const char kTargetHelp[];

/// The estimator of the target the options describe.
class TargetEstimator {
 public:
  /// `text` with a target_file is read from that file (ReadTargetFile), and may then hold no
  /// other option.
  /// @throws InputError naming the option when the target is missing or unknown, an option is
  ///         given that the target does not take, or a value is out of range (a tag size, board
  ///         dimensions, a square or marker size in metres, a dictionary too small for the
  ///         board, ...); prefixed by the file's name for a target file.
  explicit TargetEstimator(const TargetOptionText& text);
  ~TargetEstimator();
  TargetEstimator(const TargetEstimator&) = delete;
  TargetEstimator& operator=(const TargetEstimator&) = delete;

  /// A warning for the user when the target's frame o may differ between images (a chessboard
  /// with both inner-corner counts odd or both even, a circle grid), else empty.
  std::optional<std::string> FrameWarning() const;

  /// The target as printed (sim/printed_target.h), for the simulated cameras.
  sim::PrintedTarget Printed() const;

  /// The target's pose in `image`, or why there is none.
  /// @throws InputError as the target's estimator (vision/).
  vision::TargetObservation Estimate(const vision::GrayImage& image,
                                     const vision::CameraIntrinsics& intrinsics);

 private:
  void Parse(const TargetOptionText& text);
  enum class Kind {
    kAprilTag,
    kAprilTagGrid,
    kAprilTagBundle,
    kChessboard,
    kCircleGrid,
    kCharuco,
    kArucoGrid
  };
  void ParseArucoGrid(const TargetOptionText& text);
  void ParseAprilTagGrid(const TargetOptionText& text);
  void ParseAprilTagBundle(const TargetOptionText& text);
  Kind kind_ = Kind::kAprilTag;
  std::string board_text_;
  std::unique_ptr<vision::AprilTagEstimator> apriltag_;
  std::unique_ptr<vision::AprilTagGridEstimator> apriltag_grid_;
  std::unique_ptr<vision::AprilTagBundleEstimator> apriltag_bundle_;
  vision::AprilTagOptions apriltag_options_;
  vision::AprilTagGridOptions apriltag_grid_options_;
  vision::AprilTagBundleOptions apriltag_bundle_options_;
  vision::ChessboardOptions chessboard_;
  vision::CircleGridOptions circle_grid_;
  vision::CharucoOptions charuco_;
  vision::ArucoGridOptions aruco_grid_;
};

}  // namespace eyeloop::app
