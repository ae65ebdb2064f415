#pragma once
// What the two mean-shift cores (constrained_mean_shift, hs19_mean_shift) do before they shift:
// check their input and number the groups.
#include <cstddef>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cohandle/cluster/constrained_mean_shift.h"

namespace cohandle::cluster_internal {

/// The groups of the points, numbered in order of first appearance.
struct MeanShiftGroups {
  std::vector<int> group_of;  ///< per point (row of X), its group's number
  std::size_t count = 0;      ///< how many groups
};

/// Throws std::invalid_argument "<who>: <reason>" when `options.is_valid` fails or `group` does
/// not have one id per row of X. For X without rows, `result` gets modes and end points with no
/// rows (and the caller returns it).
template <class Options>
MeanShiftGroups start_mean_shift(const char* who, const Options& options, const Eigen::MatrixXd& X,
                                 const std::vector<int>& group, MeanShiftResult& result) {
  std::string why;
  if (!options.is_valid(&why)) throw std::invalid_argument(std::string(who) + ": " + why);
  if (group.size() != static_cast<std::size_t>(X.rows())) {
    throw std::invalid_argument(std::string(who) + ": " + std::to_string(group.size()) + " group ids for " +
                                std::to_string(X.rows()) + " points");
  }
  if (X.rows() == 0) {
    result.modes = Eigen::MatrixXd(0, X.cols());
    result.end_points = Eigen::MatrixXd(0, X.cols());
  }
  MeanShiftGroups groups;
  std::map<int, int> number;
  groups.group_of.resize(group.size());
  for (std::size_t i = 0; i < group.size(); ++i) {
    groups.group_of[i] = number.emplace(group[i], static_cast<int>(number.size())).first->second;
  }
  groups.count = number.size();
  return groups;
}

}  // namespace cohandle::cluster_internal
