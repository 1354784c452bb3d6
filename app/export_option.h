// `--export FORMAT[=FILE]` (repeatable), `--frames PARENT,CHILD` and `--camera-mount FILE` of
// calibrate and autocalibrate: the result written for ROS and OpenCV tools (io/handeye_export.h).
#pragma once

#include "app/option_parser.h"
#include "calib/handeye_estimate.h"

#include <ostream>
#include <string>
#include <vector>

namespace eyeloop::app {

struct ExportOptionText {
  std::vector<std::string> exports;
  std::string frames, camera_mount;
};

void AddExportOptions(OptionParser& parser, ExportOptionText* text);

/// Checks the options before any input is read.
/// @throws InputError "--export: ...", "--frames: ..." or "--camera-mount: ..." (an unknown
///         format, two exports to one file, a mount that is not a rigid transform, ...).
void CheckExportOptions(const ExportOptionText& text);

/// Writes every --export of `estimate` (its eMc: eMc eye-in-hand, fMc with `eye_to_hand`), to
/// its file (printing "wrote FILE" on `out`) or to `out`. Returns false, writing nothing and
/// saying why on `err`, when an export is asked for and the estimate's rotation or translation
/// is not determined: a transform the data did not determine is not exported.
bool WriteExports(const ExportOptionText& text, const calib::HandEyeEstimate& estimate,
                  bool eye_to_hand, std::ostream& out, std::ostream& err);

}  // namespace eyeloop::app
