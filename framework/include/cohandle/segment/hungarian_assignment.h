#pragma once
// hungarian_assignment: minimum-cost one-to-one assignment (Kuhn–Munkres).
#include <vector>

#include <Eigen/Core>

#include "cohandle/export.h"

namespace cohandle {

/// For a finite `cost` (rows x cols, any shape), the column assigned to each row, or -1 for
/// rows left over when rows > cols. Minimises the total cost of the min(rows, cols) pairs;
/// ties are broken deterministically. Throws std::invalid_argument for non-finite costs.
COHANDLE_EXPORT std::vector<int> hungarian_assignment(const Eigen::MatrixXd& cost);

}  // namespace cohandle
