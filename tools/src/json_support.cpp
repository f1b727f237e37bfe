#include "vine/tools/json_support.hpp"

namespace vine::tools {

nlohmann::json matrixRowsJson(const Eigen::MatrixXd& matrix) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index r = 0; r < matrix.rows(); ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index c = 0; c < matrix.cols(); ++c) row.push_back(matrix(r, c));
    rows.push_back(row);
  }
  return rows;
}

nlohmann::json vectorJson(const Eigen::Vector3d& v) { return {v[0], v[1], v[2]}; }

}  // namespace vine::tools
