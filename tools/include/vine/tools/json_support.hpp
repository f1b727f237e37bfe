#pragma once
// Eigen values in the JSON the `vine` commands print and write.
#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace vine::tools {

nlohmann::json matrixRowsJson(const Eigen::MatrixXd& matrix);  // rows of columns
nlohmann::json vectorJson(const Eigen::Vector3d& vector);

}  // namespace vine::tools
