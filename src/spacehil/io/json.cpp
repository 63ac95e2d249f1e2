#include "spacehil/io/json.hpp"

#include <stdexcept>

namespace spacehil::io {

Eigen::MatrixXd matrix_from_json(const nlohmann::json& j, const std::string& what) {
  if (!j.is_array()) throw std::runtime_error(what + ": expected an array");
  if (j.empty()) return Eigen::MatrixXd(0, 0);
  if (!j[0].is_array()) {
    Eigen::MatrixXd v(j.size(), 1);
    for (size_t i = 0; i < j.size(); ++i) {
      if (!j[i].is_number()) throw std::runtime_error(what + ": entry " + std::to_string(i) + " is not a number");
      v(static_cast<Eigen::Index>(i), 0) = j[i].get<double>();
    }
    return v;
  }
  const size_t cols = j[0].size();
  Eigen::MatrixXd m(j.size(), cols);
  for (size_t r = 0; r < j.size(); ++r) {
    if (!j[r].is_array() || j[r].size() != cols)
      throw std::runtime_error(what + ": row " + std::to_string(r) + " has the wrong length");
    for (size_t c = 0; c < cols; ++c) {
      if (!j[r][c].is_number())
        throw std::runtime_error(what + ": entry (" + std::to_string(r) + "," + std::to_string(c) + ") is not a number");
      m(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = j[r][c].get<double>();
    }
  }
  return m;
}

}  // namespace spacehil::io
