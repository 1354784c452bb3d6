#include "app/target_option.h"

#include "app/option_groups.h"
#include "core/input_error.h"
#include "core/json_file.h"

#include <cmath>
#include <map>
#include <sstream>
#include <string>

namespace eyeloop::app {
namespace {

// The largest --board count: beyond it a number is a typing error (and a board's point list
// would fill the memory).
constexpr int kMaxBoardCount = 1000;

void Forbid(bool given, const std::string& option, const std::string& unless) {
  if (given) throw InputError("--" + option + " is only for " + unless);
}

// A length in metres for option `name`: > 0 and at most a metre.
double ParseLength(const std::string& name, const std::string& text) {
  const double value = ParseNumber(name, text);
  if (!(value > 0.0)) throw InputError("--" + name + ": must be > 0 metres");
  if (!(value <= 1.0)) {
    throw InputError("--" + name + ": " + text + " metres is more than 1 (metres, not mm?)");
  }
  return value;
}

// A number as the options' parsers read it: the shortest of 15 and 17 significant digits that
// reads back the same value (0.03, not 0.029999999999999999).
std::string NumberText(double value) {
  for (const int digits : {15, 17}) {
    std::ostringstream text;
    text.precision(digits);
    text << value;
    if (digits == 17 || std::stod(text.str()) == value) return text.str();
  }
  return {};
}

// Whether any option but --target-file is given.
bool AnyOption(const TargetOptionText& text) {
  return !text.target.empty() || !text.tag_size.empty() || !text.tag_id.empty() ||
         !text.board.empty() || !text.square.empty() || !text.marker.empty() ||
         !text.separation.empty() || !text.spacing.empty() || !text.first_marker.empty() ||
         !text.dictionary.empty() || !text.min_corners.empty() || !text.min_markers.empty() ||
         text.legacy_layout;
}

}  // namespace

namespace {

// The "tags" of an apriltag-bundle's target file (`where` names the file and key).
std::vector<vision::AprilTagBundleTag> ReadBundleTags(const nlohmann::json& value,
                                                      const std::string& where) {
  if (!value.is_array() || value.empty()) {
    throw InputError(where +
                     ": expected an array of tags, {\"id\": N, \"size\": M, "
                     "\"centre\": [X, Y], \"angle\": DEG}");
  }
  std::vector<vision::AprilTagBundleTag> tags;
  for (size_t k = 0; k < value.size(); ++k) {
    const nlohmann::json& tag = value[k];
    const std::string at = where + "[" + std::to_string(k) + "]";
    if (!tag.is_object()) throw InputError(at + ": expected an object, got " + JsonExcerpt(tag));
    for (const auto& [key, unused] : tag.items()) {
      if (key != "id" && key != "size" && key != "centre" && key != "angle") {
        throw InputError(at + ": unknown key \"" + key +
                         "\" (the keys are id, size, centre, angle)");
      }
    }
    const auto number = [&](const char* key) {
      if (!tag.contains(key) || !tag[key].is_number()) {
        throw InputError(at + ": \"" + key + "\" must be a number");
      }
      return tag[key].get<double>();
    };
    vision::AprilTagBundleTag parsed;
    const double id = number("id");
    if (!(id >= 0.0 && id < vision::kTag36h11Count && id == std::floor(id))) {
      throw InputError(at + ": \"id\" must be a 36h11 id, 0..586, got " + JsonExcerpt(tag["id"]));
    }
    parsed.id = static_cast<int>(id);
    parsed.size_m = number("size");
    const nlohmann::json& centre = tag.value("centre", nlohmann::json());
    if (!centre.is_array() || centre.size() != 2 || !centre[0].is_number() ||
        !centre[1].is_number()) {
      throw InputError(at + ": \"centre\" must be [X, Y] in metres");
    }
    parsed.centre_m = Eigen::Vector2d(centre[0].get<double>(), centre[1].get<double>());
    if (tag.contains("angle")) parsed.angle_rad = number("angle") * M_PI / 180.0;
    tags.push_back(parsed);
  }
  return tags;
}

}  // namespace

TargetOptionText ReadTargetFile(const std::string& path) {
  const nlohmann::json json = ReadJsonFile(path);
  if (!json.is_object()) {
    throw InputError(path +
                     ": a target file holds one JSON object, e.g. {\"target\": "
                     "\"apriltag\", \"tag-size\": 0.05}");
  }
  TargetOptionText text;
  const std::map<std::string, std::string*> fields = {{"target", &text.target},
                                                      {"tag-size", &text.tag_size},
                                                      {"tag-id", &text.tag_id},
                                                      {"board", &text.board},
                                                      {"square", &text.square},
                                                      {"marker", &text.marker},
                                                      {"separation", &text.separation},
                                                      {"spacing", &text.spacing},
                                                      {"first-marker", &text.first_marker},
                                                      {"dictionary", &text.dictionary},
                                                      {"min-corners", &text.min_corners},
                                                      {"min-markers", &text.min_markers}};
  for (const auto& [key, value] : json.items()) {
    const std::string where = path + ": \"" + key + "\"";
    if (key == "tags") {
      text.bundle_tags = ReadBundleTags(value, where);
      continue;
    }
    if (key == "legacy-layout") {
      if (!value.is_boolean()) throw InputError(where + ": expected true or false");
      text.legacy_layout = value.get<bool>();
      continue;
    }
    const auto field = fields.find(key);
    if (field == fields.end()) {
      std::string names = "legacy-layout, tags";
      for (const auto& known : fields) names += ", " + known.first;
      throw InputError(where + ": unknown key (the keys are " + names + ")");
    }
    if (value.is_string()) {
      *field->second = value.get<std::string>();
    } else if (value.is_number()) {
      *field->second = NumberText(value.get<double>());
    } else if (key == "board" && value.is_array() && value.size() == 2 && value[0].is_number() &&
               value[1].is_number()) {
      *field->second =
          NumberText(value[0].get<double>()) + "x" + NumberText(value[1].get<double>());
    } else {
      throw InputError(where + ": expected a string or a number" +
                       (key == "board" ? std::string(" (or [COLS, ROWS])") : "") + ", got " +
                       JsonExcerpt(value));
    }
    if (field->second->empty()) throw InputError(where + ": empty");
  }
  if (text.target.empty()) throw InputError(path + ": no \"target\"");
  return text;
}

const char kTargetHelp[] =
    "Targets and their frame o:\n"
    "  apriltag    one AprilTag 36h11 (ViSP's detector, corners refined on the tag's edges);\n"
    "              o at the tag centre, x right and y up on the printed tag, z out of it\n"
    "              (towards the camera). --tag-size is the edge of the black border.\n"
    "  apriltag-grid --board COLSxROWS tags of --tag-size M, centres --spacing M apart,\n"
    "              ids from --first-marker (default 0) row by row from the top left; o is the\n"
    "              first tag's frame; the same in every image, and partial views count when\n"
    "              --min-markers (default 2) tags are seen.\n"
    "  apriltag-bundle  (a target file only) tags of any sizes, placed and turned anywhere on\n"
    "              one plane: \"tags\": [{\"id\": N, \"size\": M, \"centre\": [X, Y], \"angle\":\n"
    "              DEG}, ...] in its frame o (z out of the printed face); partial views count\n"
    "              when --min-markers (default 2) tags are seen.\n"
    "  chessboard  --board COLSxROWS inner corners, --square M (OpenCV); o at the first inner\n"
    "              corner, x along a row, y along a column, z into the board. With one odd and\n"
    "              one even count (e.g. 9x6) the first corner is the one whose outer diagonal\n"
    "              square is dark, the same physical corner in every image; otherwise it may\n"
    "              flip by 180 deg.\n"
    "  circle-grid --board COLSxROWS dark circles on a light board, --square M apart (OpenCV's\n"
    "              symmetric circles grid, ViSP's calibration grid: 6x6, 0.034 m); o at the\n"
    "              first centre, x along a row, y along a column, z into the board. The first\n"
    "              centre is the one that makes x point most rightwards in the image: keep\n"
    "              the camera's roll within 45 deg (90 deg if COLS != ROWS) between images.\n"
    "  charuco     --board SQUARESxSQUARES, --square M, --marker M, --dictionary NAME\n"
    "              (OpenCV 4.6's ChArUco board, e.g. 5X5_100); o at the board's top-left outer\n"
    "              corner as OpenCV draws it, x along the top row, y down the first column, z\n"
    "              into the board; the same in every image, and partial views count when\n"
    "              --min-corners (default 6) corners are seen. --legacy-layout: a board with\n"
    "              an even row count laid out by OpenCV 4.5 or earlier.\n"
    "  aruco-grid  --board COLSxROWS markers of --marker M, --separation M apart, from\n"
    "              --dictionary NAME, ids from --first-marker (default 0) (OpenCV 4.6's\n"
    "              GridBoard); o at the top-left marker's top-left corner, x along the top\n"
    "              row, y down, z into the board; the same in every image, and partial views\n"
    "              count when --min-markers (default 2) markers are seen.\n";

void AddTargetOptions(OptionParser& parser, TargetOptionText* text) {
  parser.AddOption("target-file", "FILE",
                   "the target described in a JSON file instead of the options below, e.g. "
                   "{\"target\": \"charuco\",\n      \"board\": [7, 5], \"square\": 0.03, "
                   "\"marker\": 0.022, \"dictionary\": \"5X5_100\"}",
                   &text->target_file);
  parser.AddOption("target", "apriltag|apriltag-grid|chessboard|circle-grid|charuco|aruco-grid",
                   "the calibration target (required; an apriltag-bundle is described in a "
                   "--target-file)",
                   &text->target);
  AddTagSizeOption(parser, &text->tag_size, "apriltag: ");
  AddTagIdOption(parser, &text->tag_id, "apriltag: ");
  parser.AddOption("board", "COLSxROWS",
                   "chessboard: inner corners; circle-grid: circles; charuco: squares; "
                   "aruco-grid, apriltag-grid: markers; along a row x along a column",
                   &text->board);
  parser.AddOption("square", "M",
                   "chessboard, charuco: edge of a square; circle-grid: distance between "
                   "centres; metres",
                   &text->square);
  parser.AddOption("marker", "M", "charuco, aruco-grid: edge of a marker, metres", &text->marker);
  parser.AddOption("separation", "M", "aruco-grid: gap between two markers, metres",
                   &text->separation);
  parser.AddOption("spacing", "M", "apriltag-grid: distance between two tags' centres, metres",
                   &text->spacing);
  parser.AddOption("first-marker", "ID",
                   "aruco-grid, apriltag-grid: id of the top-left marker (default 0)",
                   &text->first_marker);
  parser.AddOption("dictionary", "NAME",
                   "charuco, aruco-grid: OpenCV's ArUco dictionary, e.g. 5X5_100, 4X4_50, "
                   "ARUCO_ORIGINAL",
                   &text->dictionary);
  parser.AddOption("min-corners", "N", "charuco: fewest corners for a pose (default 6, >= 4)",
                   &text->min_corners);
  parser.AddOption("min-markers", "N",
                   "aruco-grid, apriltag-grid: fewest markers for a pose (default 2, >= 1)",
                   &text->min_markers);
  parser.AddFlag("legacy-layout", "charuco: OpenCV 4.5's layout of boards with an even row count",
                 &text->legacy_layout);
}

TargetEstimator::TargetEstimator(const TargetOptionText& text) {
  if (text.target_file.empty()) {
    Parse(text);
    return;
  }
  if (AnyOption(text)) {
    throw InputError(
        "--target-file describes the whole target: give it without --target and "
        "the other target options");
  }
  try {
    Parse(ReadTargetFile(text.target_file));
  } catch (const InputError& error) {
    const std::string message = error.what();
    if (message.rfind(text.target_file + ":", 0) == 0) throw;
    throw InputError(text.target_file + ": " + message);
  }
}

void TargetEstimator::Parse(const TargetOptionText& text) {
  board_text_ = text.board;
  if (text.target == "apriltag") {
    kind_ = Kind::kAprilTag;
  } else if (text.target == "apriltag-grid") {
    kind_ = Kind::kAprilTagGrid;
  } else if (text.target == "apriltag-bundle") {
    kind_ = Kind::kAprilTagBundle;
  } else if (text.target == "chessboard") {
    kind_ = Kind::kChessboard;
  } else if (text.target == "circle-grid") {
    kind_ = Kind::kCircleGrid;
  } else if (text.target == "charuco") {
    kind_ = Kind::kCharuco;
  } else if (text.target == "aruco-grid") {
    kind_ = Kind::kArucoGrid;
  } else {
    throw InputError(text.target.empty()
                         ? std::string("--target is required (apriltag, apriltag-grid, "
                                       "chessboard, circle-grid, charuco or aruco-grid)")
                         : "--target: expected apriltag, apriltag-grid, apriltag-bundle, "
                           "chessboard, circle-grid, charuco or aruco-grid, got '" +
                               text.target + "'");
  }
  const bool charuco = kind_ == Kind::kCharuco;
  const bool aruco_grid = kind_ == Kind::kArucoGrid;
  Forbid(!text.marker.empty() && !charuco && !aruco_grid, "marker",
         "--target charuco or aruco-grid");
  Forbid(!text.dictionary.empty() && !charuco && !aruco_grid, "dictionary",
         "--target charuco or aruco-grid");
  Forbid(!text.min_corners.empty() && !charuco, "min-corners", "--target charuco");
  Forbid(text.legacy_layout && !charuco, "legacy-layout", "--target charuco");
  Forbid(!text.separation.empty() && !aruco_grid, "separation", "--target aruco-grid");
  if (kind_ == Kind::kAprilTagBundle) {
    ParseAprilTagBundle(text);
    return;
  }
  if (!text.bundle_tags.empty()) {
    throw InputError("\"tags\" are for an apriltag-bundle, not for --target " + text.target);
  }
  const bool apriltag_grid = kind_ == Kind::kAprilTagGrid;
  Forbid(!text.first_marker.empty() && !aruco_grid && !apriltag_grid, "first-marker",
         "--target aruco-grid or apriltag-grid");
  Forbid(!text.min_markers.empty() && !aruco_grid && !apriltag_grid, "min-markers",
         "--target aruco-grid or apriltag-grid");
  Forbid(!text.spacing.empty() && !apriltag_grid, "spacing", "--target apriltag-grid");
  if (apriltag_grid) {
    ParseAprilTagGrid(text);
    return;
  }
  if (kind_ == Kind::kAprilTag) {
    Forbid(!text.board.empty(), "board", "--target chessboard, circle-grid, charuco or a grid");
    Forbid(!text.square.empty(), "square", "--target chessboard, circle-grid or charuco");
    if (text.tag_size.empty()) throw InputError("--target apriltag needs --tag-size M");
    vision::AprilTagOptions options;
    options.tag_size_m = ParseTagSize(text.tag_size);
    if (!text.tag_id.empty()) options.tag_id = ParseTagId(text.tag_id);
    apriltag_ = std::make_unique<vision::AprilTagEstimator>(options);
    apriltag_options_ = options;
    return;
  }
  Forbid(!text.tag_size.empty(), "tag-size", "--target apriltag");
  Forbid(!text.tag_id.empty(), "tag-id", "--target apriltag");
  if (aruco_grid) {
    ParseArucoGrid(text);
    return;
  }
  if (text.board.empty() || text.square.empty()) {
    throw InputError("--target " + text.target + " needs --board COLSxROWS and --square M");
  }
  const char* counted = kind_ == Kind::kChessboard   ? "inner corners"
                        : kind_ == Kind::kCircleGrid ? "circles"
                                                     : "squares";
  const auto board =
      ParseIntegerPair("board", text.board,
                       std::string("COLSxROWS ") + counted +
                           (kind_ == Kind::kCircleGrid ? ", e.g. 6x6" : ", e.g. 9x6"),
                       kMaxBoardCount);
  if (board.first < 2 || board.second < 2) {
    throw InputError("--board: a " + text.target + " needs at least 2x2 " + counted + ", got " +
                     text.board);
  }
  const double square = ParseLength("square", text.square);
  chessboard_ = {board.first, board.second, square};
  circle_grid_ = {board.first, board.second, square};
  if (!charuco) return;
  if (text.marker.empty() || text.dictionary.empty()) {
    throw InputError("--target charuco needs --marker M and --dictionary NAME");
  }
  charuco_.squares_x = board.first;
  charuco_.squares_y = board.second;
  charuco_.square_m = square;
  charuco_.marker_m = ParseLength("marker", text.marker);
  if (!(charuco_.marker_m < square)) {
    throw InputError("--marker: a marker (" + text.marker + " m) must be smaller than a square (" +
                     text.square + " m)");
  }
  charuco_.dictionary = text.dictionary;
  if (!text.min_corners.empty()) {
    charuco_.min_corners =
        static_cast<int>(ParseInteger("min-corners", text.min_corners, 4, 1000000, "corners"));
  }
  charuco_.legacy_layout = text.legacy_layout;
  // The dictionary and the board's marker count, checked now rather than at the first image.
  vision::CheckCharucoOptions(charuco_);
}

void TargetEstimator::ParseAprilTagBundle(const TargetOptionText& text) {
  if (text.bundle_tags.empty()) {
    throw InputError(
        "an apriltag-bundle is described in a target file, its tags in \"tags\": [{\"id\": N, "
        "\"size\": M, \"centre\": [X, Y], \"angle\": DEG}, ...]");
  }
  for (const auto& [given, name] : {std::pair{!text.tag_size.empty(), "tag-size"},
                                    {!text.tag_id.empty(), "tag-id"},
                                    {!text.board.empty(), "board"},
                                    {!text.square.empty(), "square"},
                                    {!text.marker.empty(), "marker"},
                                    {!text.separation.empty(), "separation"},
                                    {!text.spacing.empty(), "spacing"},
                                    {!text.first_marker.empty(), "first-marker"},
                                    {!text.dictionary.empty(), "dictionary"},
                                    {!text.min_corners.empty(), "min-corners"},
                                    {text.legacy_layout, "legacy-layout"}}) {
    if (given) {
      throw InputError(std::string("--") + name +
                       " is not for an apriltag-bundle: its tags give their own sizes and places");
    }
  }
  vision::AprilTagBundleOptions bundle;
  bundle.tags = text.bundle_tags;
  bundle.name = "AprilTag bundle of " + std::to_string(bundle.tags.size()) + " tags";
  if (!text.min_markers.empty()) {
    bundle.min_tags = static_cast<int>(ParseInteger(
        "min-markers", text.min_markers, 1, static_cast<long long>(bundle.tags.size()), "tags"));
  }
  apriltag_bundle_ = std::make_unique<vision::AprilTagBundleEstimator>(bundle);
  apriltag_bundle_options_ = bundle;
}

void TargetEstimator::ParseAprilTagGrid(const TargetOptionText& text) {
  Forbid(!text.square.empty(), "square", "--target chessboard, circle-grid or charuco");
  Forbid(!text.tag_id.empty(), "tag-id", "--target apriltag (a grid's ids: --first-marker)");
  if (text.board.empty() || text.tag_size.empty() || text.spacing.empty()) {
    throw InputError(
        "--target apriltag-grid needs --board COLSxROWS, --tag-size M and --spacing M");
  }
  const auto board =
      ParseIntegerPair("board", text.board, "COLSxROWS tags, e.g. 6x6", kMaxBoardCount);
  vision::AprilTagGridOptions options;
  options.cols = board.first;
  options.rows = board.second;
  options.tag_size_m = ParseTagSize(text.tag_size);
  options.spacing_m = ParseLength("spacing", text.spacing);
  if (!text.first_marker.empty()) {
    options.first_id =
        static_cast<int>(ParseInteger("first-marker", text.first_marker, 0, 586, "36h11 ids"));
  }
  if (!text.min_markers.empty()) {
    options.min_tags =
        static_cast<int>(ParseInteger("min-markers", text.min_markers, 1, 1000000, "tags"));
  }
  apriltag_grid_ = std::make_unique<vision::AprilTagGridEstimator>(options);
  apriltag_grid_options_ = options;
}

void TargetEstimator::ParseArucoGrid(const TargetOptionText& text) {
  Forbid(!text.square.empty(), "square", "--target chessboard, circle-grid or charuco");
  if (text.board.empty() || text.marker.empty() || text.separation.empty() ||
      text.dictionary.empty()) {
    throw InputError(
        "--target aruco-grid needs --board COLSxROWS, --marker M, --separation M and "
        "--dictionary NAME");
  }
  const auto board =
      ParseIntegerPair("board", text.board, "COLSxROWS markers, e.g. 5x7", kMaxBoardCount);
  aruco_grid_.markers_x = board.first;
  aruco_grid_.markers_y = board.second;
  aruco_grid_.marker_m = ParseLength("marker", text.marker);
  aruco_grid_.separation_m = ParseLength("separation", text.separation);
  aruco_grid_.dictionary = text.dictionary;
  if (!text.first_marker.empty()) {
    aruco_grid_.first_marker =
        static_cast<int>(ParseInteger("first-marker", text.first_marker, 0, 1000000, "ids"));
  }
  if (!text.min_markers.empty()) {
    aruco_grid_.min_markers =
        static_cast<int>(ParseInteger("min-markers", text.min_markers, 1, 1000000, "markers"));
  }
  vision::CheckArucoGridOptions(aruco_grid_);
}

TargetEstimator::~TargetEstimator() = default;

sim::PrintedTarget TargetEstimator::Printed() const {
  switch (kind_) {
    case Kind::kAprilTag:
      return sim::PrintedAprilTag(apriltag_options_.tag_id.value_or(0),
                                  apriltag_options_.tag_size_m);
    case Kind::kAprilTagGrid:
      return sim::PrintedAprilTagGrid(apriltag_grid_options_);
    case Kind::kAprilTagBundle:
      return sim::PrintedAprilTagBundle(apriltag_bundle_options_);
    case Kind::kChessboard:
      return sim::PrintedChessboard(chessboard_);
    case Kind::kCircleGrid:
      return sim::PrintedCircleGrid(circle_grid_);
    case Kind::kCharuco:
      return sim::PrintedCharuco(charuco_);
    case Kind::kArucoGrid:
      return sim::PrintedArucoGrid(aruco_grid_);
  }
  throw InputError("TargetEstimator: unknown target");
}

std::optional<std::string> TargetEstimator::FrameWarning() const {
  if (kind_ == Kind::kChessboard && !vision::ChessboardOriginIsUnique(chessboard_)) {
    return "a " + board_text_ +
           " board looks the same turned by 180 degrees, so its frame o may flip between images; "
           "use one odd and one even inner-corner count (e.g. 9x6)";
  }
  if (kind_ == Kind::kCircleGrid) {
    return std::string("a grid of circles looks the same turned by ") +
           (circle_grid_.cols == circle_grid_.rows ? "90" : "180") +
           " degrees: frame o follows the grid only while the camera's roll relative to it "
           "stays within " +
           (circle_grid_.cols == circle_grid_.rows ? "45" : "90") + " degrees over the images";
  }
  return std::nullopt;
}

vision::TargetObservation TargetEstimator::Estimate(const vision::GrayImage& image,
                                                    const vision::CameraIntrinsics& intrinsics) {
  switch (kind_) {
    case Kind::kAprilTag:
      return apriltag_->Estimate(image, intrinsics);
    case Kind::kAprilTagGrid:
      return apriltag_grid_->Estimate(image, intrinsics);
    case Kind::kAprilTagBundle:
      return apriltag_bundle_->Estimate(image, intrinsics);
    case Kind::kChessboard:
      return vision::EstimateChessboardPose(image, intrinsics, chessboard_);
    case Kind::kCircleGrid:
      return vision::EstimateCircleGridPose(image, intrinsics, circle_grid_);
    case Kind::kCharuco:
      return vision::EstimateCharucoPose(image, intrinsics, charuco_);
    case Kind::kArucoGrid:
      return vision::EstimateArucoGridPose(image, intrinsics, aruco_grid_);
  }
  return vision::NotDetected("unknown target");
}

}  // namespace eyeloop::app
