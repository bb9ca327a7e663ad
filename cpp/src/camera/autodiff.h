#pragma once
// Forward-mode dual numbers for the templated camera models: Eigen's AutoDiffScalar, plus the one
// function it lacks in Eigen 3.4 (atan, needed by the equidistant model). Found by ADL in namespace Eigen.
#include <cmath>
#include <unsupported/Eigen/AutoDiff>

namespace Eigen {

template <typename DerType>
AutoDiffScalar<typename internal::remove_all<DerType>::type::PlainObject> atan(const AutoDiffScalar<DerType>& x) {
  using Plain = typename internal::remove_all<DerType>::type::PlainObject;
  const auto v = x.value();
  return AutoDiffScalar<Plain>(std::atan(v), x.derivatives() / (1 + v * v));
}

}  // namespace Eigen
