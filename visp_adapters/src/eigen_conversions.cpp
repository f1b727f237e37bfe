#include "vine/visp/eigen_conversions.hpp"

#include <visp3/core/vpEigenConversion.h>

namespace vine::visp {

vpMatrix toVisp(const Eigen::MatrixXd& matrix) {
  vpMatrix out;
  vp::eigen2visp(matrix, out);
  return out;
}

vpColVector toVispVector(const Eigen::VectorXd& vector) {
  vpColVector out;
  vp::eigen2visp(vector, out);
  return out;
}

Eigen::MatrixXd toEigen(const vpMatrix& matrix) {
  Eigen::MatrixXd out(matrix.getRows(), matrix.getCols());
  vp::visp2eigen(matrix, out);
  return out;
}

Eigen::VectorXd toEigen(const vpColVector& vector) {
  Eigen::VectorXd out;
  vp::visp2eigen(vector, out);
  return out;
}

}  // namespace vine::visp
