#include "app/image_order.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <optional>
#include <set>
#include <utility>

namespace eyeloop::app {
namespace {

// The last run of digits of the file name without its extension, as a number; none when there is
// no digit or the run is too long to be an index.
std::optional<unsigned long long> IndexInName(const std::string& path) {
  const std::string stem = std::filesystem::path(path).stem().string();
  size_t end = stem.size();
  while (end > 0 && !std::isdigit(static_cast<unsigned char>(stem[end - 1]))) --end;
  size_t begin = end;
  while (begin > 0 && std::isdigit(static_cast<unsigned char>(stem[begin - 1]))) --begin;
  if (begin == end || end - begin > 18) return std::nullopt;
  return std::stoull(stem.substr(begin, end - begin));
}

}  // namespace

std::vector<std::string> OrderedByIndexInName(const std::vector<std::string>& paths) {
  std::vector<std::pair<unsigned long long, std::string>> indexed;
  std::set<unsigned long long> seen;
  for (const std::string& path : paths) {
    const std::optional<unsigned long long> index = IndexInName(path);
    if (!index || !seen.insert(*index).second) return paths;
    indexed.emplace_back(*index, path);
  }
  std::stable_sort(indexed.begin(), indexed.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<std::string> ordered;
  ordered.reserve(indexed.size());
  for (auto& [index, path] : indexed) ordered.push_back(std::move(path));
  return ordered;
}

}  // namespace eyeloop::app
