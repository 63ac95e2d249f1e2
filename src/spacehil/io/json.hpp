#pragma once
// Eigen <-> JSON: a matrix is an array of rows, a vector a flat array.
#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace spacehil::io {

template <class Derived>
nlohmann::json to_json(const Eigen::MatrixBase<Derived>& m) {
  nlohmann::json j = nlohmann::json::array();
  if (m.cols() == 1) {
    for (Eigen::Index i = 0; i < m.rows(); ++i) j.push_back(m(i, 0));
    return j;
  }
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    j.push_back(std::move(row));
  }
  return j;
}

// Reads a matrix written by to_json; throws std::runtime_error naming `what` on a shape error.
Eigen::MatrixXd matrix_from_json(const nlohmann::json& j, const std::string& what);

}  // namespace spacehil::io
