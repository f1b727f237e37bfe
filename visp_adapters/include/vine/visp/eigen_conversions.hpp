#pragma once
// Eigen <-> ViSP matrices (copies; for adapters and tests, not for the 30 Hz step).
#include <visp3/core/vpColVector.h>
#include <visp3/core/vpMatrix.h>

#include <Eigen/Core>

namespace vine::visp {

vpMatrix toVisp(const Eigen::MatrixXd& matrix);
vpColVector toVispVector(const Eigen::VectorXd& vector);
Eigen::MatrixXd toEigen(const vpMatrix& matrix);
Eigen::VectorXd toEigen(const vpColVector& vector);

}  // namespace vine::visp
