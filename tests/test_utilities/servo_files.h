// What the multi-process tests give `eyeloop servo`: a hand-eye file as eyeloop calibrate --json
// writes it (--eMc), and a pose as the --goal option's text.
#pragma once

#include "core/pose.h"

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>
#include <string>

namespace eyeloop::test {

/// Writes `eMc` to `path` as eyeloop calibrate --json does, for eyeloop servo --eMc.
inline void WriteHandEye(const std::string& path, const Eigen::Isometry3d& eMc) {
  const Eigen::Vector4d q = eyeloop::QuaternionWxyz(eMc.linear());
  const nlohmann::json file = {
      {"eMc",
       {{"translation", {eMc.translation().x(), eMc.translation().y(), eMc.translation().z()}},
        {"quaternion_wxyz", {q(0), q(1), q(2), q(3)}}}}};
  std::ofstream(path) << file.dump(2) << "\n";
}

/// "TX,TY,TZ,QW,QX,QY,QZ" of `pose` to full precision, as --goal and --fMo take it.
inline std::string PoseText(const Eigen::Isometry3d& pose) {
  const Eigen::Vector4d q = eyeloop::QuaternionWxyz(pose.linear());
  char text[256];
  std::snprintf(text, sizeof(text), "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g",
                pose.translation().x(), pose.translation().y(), pose.translation().z(), q(0), q(1),
                q(2), q(3));
  return text;
}

}  // namespace eyeloop::test
