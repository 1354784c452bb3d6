// The calibration target of `eyeloop poses`, from its command-line options: which target
// (AprilTag 36h11 or a grid of them, chessboard, circle grid, ChArUco board, ArUco grid board),
// its dimensions,
// checked before any image is read, and the estimator for it.
#pragma once

#include "app/option_parser.h"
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

namespace eyeloop::app {

/// The options' text, as given.
struct TargetOptionText {
  /// apriltag | apriltag-grid | chessboard | circle-grid | charuco | aruco-grid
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
};

/// --target, --tag-size, --tag-id, --board, --square, --marker, --separation, --spacing,
/// --first-marker, --dictionary, --min-corners, --min-markers, --legacy-layout.
void AddTargetOptions(OptionParser& parser, TargetOptionText* text);

/// The targets and their frames o, for a command's --help.
extern const char kTargetHelp[];

/// The estimator of the target the options describe.
class TargetEstimator {
 public:
  /// @throws InputError naming the option when the target is missing or unknown, an option is
  ///         given that the target does not take, or a value is out of range (a tag size, board
  ///         dimensions, a square or marker size in metres, a dictionary too small for the
  ///         board, ...).
  explicit TargetEstimator(const TargetOptionText& text);
  ~TargetEstimator();
  TargetEstimator(const TargetEstimator&) = delete;
  TargetEstimator& operator=(const TargetEstimator&) = delete;

  /// A warning for the user when the target's frame o may differ between images (a chessboard
  /// with both inner-corner counts odd or both even, a circle grid), else empty.
  std::optional<std::string> FrameWarning() const;

  /// The target's pose in `image`, or why there is none.
  /// @throws InputError as the target's estimator (vision/).
  vision::TargetObservation Estimate(const vision::GrayImage& image,
                                     const vision::CameraIntrinsics& intrinsics);

 private:
  enum class Kind { kAprilTag, kAprilTagGrid, kChessboard, kCircleGrid, kCharuco, kArucoGrid };
  void ParseArucoGrid(const TargetOptionText& text);
  void ParseAprilTagGrid(const TargetOptionText& text);
  Kind kind_ = Kind::kAprilTag;
  std::string board_text_;
  std::unique_ptr<vision::AprilTagEstimator> apriltag_;
  std::unique_ptr<vision::AprilTagGridEstimator> apriltag_grid_;
  vision::ChessboardOptions chessboard_;
  vision::CircleGridOptions circle_grid_;
  vision::CharucoOptions charuco_;
  vision::ArucoGridOptions aruco_grid_;
};

}  // namespace eyeloop::app
