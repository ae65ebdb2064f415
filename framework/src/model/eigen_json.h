#pragma once
// JSON for Eigen values used by the data model: matrices as arrays of rows.
#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace cohandle::detail {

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
    for (Eigen::Index k = 0; k < cols; ++k) M(i, k) = row[static_cast<std::size_t>(k)].get<Scalar>();
  }
}

inline nlohmann::json vec3_to_json(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

inline Eigen::Vector3d vec3_from_json(const nlohmann::json& j) {
  if (!j.is_array() || j.size() != 3) throw nlohmann::json::type_error::create(302, "expected [x, y, z]", &j);
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

}  // namespace cohandle::detail
