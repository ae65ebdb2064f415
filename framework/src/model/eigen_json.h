#pragma once
// JSON for Eigen values used by the data model: matrices as arrays of rows; and integers read
// with their range checked.
#include <cstdint>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace cohandle::detail {

/// The int in `j`: a JSON integer within int's range. nlohmann's get<int>() converts a float or
/// an integer of any size with a cast, which for 3e86 is undefined behaviour; stored stage results
/// are outside input, so every integer of the data model is read through this. Throws
/// nlohmann::json::type_error (302) otherwise.
inline int int_from_json(const nlohmann::json& j) {
  if (j.is_number_integer()) {
    const bool fits = j.is_number_unsigned()
                          ? j.get<std::uint64_t>() <= static_cast<std::uint64_t>(std::numeric_limits<int>::max())
                          : j.get<std::int64_t>() >= std::numeric_limits<int>::min() &&
                                j.get<std::int64_t>() <= std::numeric_limits<int>::max();
    if (fits) return static_cast<int>(j.get<std::int64_t>());
  }
  throw nlohmann::json::type_error::create(302, "expected an integer in the range of int, got " + j.dump(), &j);
}

/// An array of ints, each read by int_from_json. Throws nlohmann::json::type_error (302).
inline std::vector<int> ints_from_json(const nlohmann::json& j) {
  if (!j.is_array()) throw nlohmann::json::type_error::create(302, "expected an array of integers", &j);
  std::vector<int> out;
  out.reserve(j.size());
  for (const nlohmann::json& v : j) out.push_back(int_from_json(v));
  return out;
}

template <class Derived>
nlohmann::json matrix_to_json(const Eigen::MatrixBase<Derived>& M) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index k = 0; k < M.cols(); ++k) row.push_back(M(i, k));
    rows.push_back(std::move(row));
  }
  return rows;
}

/// Reads an array of rows into M; a fixed column count of M must match every row.
template <class Matrix>
void matrix_from_json(const nlohmann::json& j, Matrix& M) {
  using Scalar = typename Matrix::Scalar;
  if (!j.is_array()) throw nlohmann::json::type_error::create(302, "matrix must be an array of rows", &j);
  const Eigen::Index rows = static_cast<Eigen::Index>(j.size());
  Eigen::Index cols = Matrix::ColsAtCompileTime;
  if (cols == Eigen::Dynamic) cols = rows == 0 ? 0 : static_cast<Eigen::Index>(j[0].size());
  M.resize(rows, cols);
  for (Eigen::Index i = 0; i < rows; ++i) {
    const nlohmann::json& row = j[static_cast<std::size_t>(i)];
    if (!row.is_array() || static_cast<Eigen::Index>(row.size()) != cols) {
      throw nlohmann::json::type_error::create(302, "matrix row " + std::to_string(i) + " must have " +
                                                        std::to_string(cols) + " entries", &row);
    }
    for (Eigen::Index k = 0; k < cols; ++k) {
      const nlohmann::json& v = row[static_cast<std::size_t>(k)];
      if constexpr (std::is_integral_v<Scalar>) {
        M(i, k) = static_cast<Scalar>(int_from_json(v));
      } else {
        M(i, k) = v.get<Scalar>();
      }
    }
  }
}

inline nlohmann::json vec3_to_json(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

inline Eigen::Vector3d vec3_from_json(const nlohmann::json& j) {
  if (!j.is_array() || j.size() != 3) throw nlohmann::json::type_error::create(302, "expected [x, y, z]", &j);
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

}  // namespace cohandle::detail
