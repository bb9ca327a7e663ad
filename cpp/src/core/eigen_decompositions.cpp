// The one instantiation of the decompositions declared extern in eigen_decompositions.h.
#include "core/eigen_decompositions.h"

template class Eigen::JacobiSVD<Eigen::MatrixXd>;
template class Eigen::ColPivHouseholderQR<Eigen::MatrixXd>;
