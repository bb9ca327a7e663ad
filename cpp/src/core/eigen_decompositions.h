#pragma once
// Eigen's run-time-sized decompositions that several files of the library use, compiled once
// (eigen_decompositions.cpp) instead of in every file: at -O3 a JacobiSVD<MatrixXd> alone costs about 7 s of
// compile time per translation unit. Include this instead of <Eigen/Dense> where one of them is used; the
// code is Eigen's own, so results are unchanged.
#include <Eigen/Dense>

extern template class Eigen::JacobiSVD<Eigen::MatrixXd>;
extern template class Eigen::ColPivHouseholderQR<Eigen::MatrixXd>;
