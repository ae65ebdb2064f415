#include "cohandle/geometry/dominant_axis_tags.h"

#include <algorithm>
#include <stdexcept>
#include <tuple>

namespace cohandle {

std::vector<std::string> dominant_axis_tags(const std::vector<Eigen::Vector3d>& normals) {
  static const char* const kTags[6] = {"+x", "-x", "+y", "-y", "+z", "-z"};
  if (normals.size() > 6) {
    throw std::invalid_argument("at most 6 normals can get distinct axis tags, got " + std::to_string(normals.size()));
  }
  struct Candidate {
    double score;
    std::size_t normal;
    int tag;
  };
  std::vector<Candidate> candidates;
  for (std::size_t i = 0; i < normals.size(); ++i) {
    for (int t = 0; t < 6; ++t) {
      const double component = normals[i][t / 2];
      candidates.push_back({t % 2 == 0 ? component : -component, i, t});
    }
  }
  std::stable_sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
    return std::make_tuple(-a.score, a.normal, a.tag) < std::make_tuple(-b.score, b.normal, b.tag);
  });
  std::vector<std::string> tags(normals.size());
  bool used[6] = {false, false, false, false, false, false};
  for (const Candidate& c : candidates) {
    if (!tags[c.normal].empty() || used[c.tag]) continue;
    tags[c.normal] = kTags[c.tag];
    used[c.tag] = true;
  }
  return tags;
}

}  // namespace cohandle
