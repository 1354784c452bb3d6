// The names of a folder's pose files: a pattern with one "%d" for the index, as ViSP's hand-eye
// apps take them ("pose_fPe_%d.yaml", "franka_pose_rPe_%d.yaml", "franka_pose_cPo_%d.yaml"),
// given or found among the folder's files.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace eyeloop::io {

class PoseFilePattern {
 public:
  /// `text` with exactly one "%d" and no other '%' or '/', e.g. "franka_pose_rPe_%d.yaml".
  /// @throws InputError "<option>: ..." naming the problem.
  static PoseFilePattern Parse(const std::string& text, const std::string& option);

  /// The index of `name` (decimal digits where "%d" is, at most 1e9), or none.
  std::optional<long> Index(const std::string& name) const;
  /// The file name of `index`.
  std::string NameFor(long index) const;
  const std::string& text() const { return text_; }

 private:
  std::string text_, prefix_, suffix_;
};

/// The files of `folder` that `pattern` names, by index (increasing). Two names of one index
/// ("pose_cPo_1.yaml" and "pose_cPo_01.yaml") are refused.
/// @throws InputError "<folder>: ..." (missing, not a folder, unreadable) or naming both files.
std::map<long, std::string> FilesOfPattern(const std::string& folder,
                                           const PoseFilePattern& pattern);

/// The series of ViSP-style pose files in `folder`: every "<prefix>pose_<kind>_<i>.yaml", kind
/// one of `kinds` (e.g. {"fPe", "rPe"}), grouped by pattern ("franka_pose_rPe_%d.yaml") with its
/// file count.
std::map<std::string, int> FindPoseFileSeries(const std::string& folder,
                                              const std::vector<std::string>& kinds);

/// The regular files of `folder`, sorted, for a message: "a.yaml, b.txt" (at most 12, then
/// "and N more"), or "none".
std::string ListFolderFiles(const std::string& folder);

}  // namespace eyeloop::io
