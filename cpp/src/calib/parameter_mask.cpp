#include "parameter_mask.h"

#include <algorithm>

#include "stereorig/core/error.h"

namespace stereorig::calib_internal {
namespace {

// Parameter indices of the radial coefficients in estimation order (k1, k2, k3, ...), and of p1, p2.
std::vector<int> RadialIndices(ModelId model) {
  switch (model) {
    case ModelId::kPlumbBob: return {4, 5, 8};
    case ModelId::kRationalPolynomial: return {4, 5, 8, 9, 10, 11};
    case ModelId::kEquidistant: return {4, 5, 6, 7};
    case ModelId::kPinhole: return {};
  }
  return {};
}

std::vector<int> TangentialIndices(ModelId model) {
  if (model == ModelId::kPlumbBob || model == ModelId::kRationalPolynomial) return {6, 7};
  return {};
}

}  // namespace

std::vector<int> ParameterMask::FixedIndices() const {
  std::vector<int> out;
  for (std::size_t i = 0; i < free.size(); ++i)
    if (!free[i]) out.push_back(static_cast<int>(i));
  return out;
}

int ParameterMask::NumFree() const { return static_cast<int>(std::count(free.begin(), free.end(), true)); }

ParameterMask MakeParameterMask(const CalibrateOptions& options, const std::vector<double>& initial_params) {
  const std::vector<std::string> names = ParameterNames(options.model);
  ParameterMask mask;
  mask.free.assign(names.size(), true);
  mask.zeroed.assign(names.size(), false);

  const std::vector<int> radial = RadialIndices(options.model);
  const int max_radial = static_cast<int>(radial.size());
  Require(options.num_radial >= -1 && options.num_radial <= max_radial, "num_radial",
          "-1 (all) or 0.." + std::to_string(max_radial) + " for " + ModelName(options.model));
  const int num_radial = options.num_radial < 0 ? max_radial : options.num_radial;
  for (int k = num_radial; k < max_radial; ++k)
    mask.zeroed[static_cast<std::size_t>(radial[static_cast<std::size_t>(k)])] = true;

  if (options.zero_tangent_dist) {
    const std::vector<int> tangential = TangentialIndices(options.model);
    Require(
        !tangential.empty(), "zero_tangent_dist",
        std::string("a model with tangential terms (plumb_bob, rational_polynomial), not ") + ModelName(options.model));
    for (int i : tangential) mask.zeroed[static_cast<std::size_t>(i)] = true;
  }
  for (std::size_t i = 0; i < names.size(); ++i)
    if (mask.zeroed[i]) mask.free[i] = false;

  if (options.fix_principal_point) mask.free[2] = mask.free[3] = false;
  if (options.fix_aspect_ratio) {
    mask.free[0] = false;  // fx follows fy
    mask.aspect_ratio = initial_params[0] / initial_params[1];
  }
  for (const std::string& name : options.fixed) {
    const auto it = std::find(names.begin(), names.end(), name);
    if (it == names.end()) {
      std::string all;
      for (const auto& n : names) all += (all.empty() ? "" : ", ") + n;
      throw InvalidArgument("fixed: unknown parameter '" + name + "' of " + ModelName(options.model) + " (one of " +
                            all + ")");
    }
    mask.free[static_cast<std::size_t>(it - names.begin())] = false;
  }
  Require(!(options.fix_aspect_ratio && !mask.free[1]), "fixed",
          "fy free when fix_aspect_ratio is set (fx follows fy)");
  return mask;
}

}  // namespace stereorig::calib_internal

namespace stereorig {

void CheckCalibrateOptions(const CalibrateOptions& options) {
  calib_internal::MakeParameterMask(options, std::vector<double>(ParameterNames(options.model).size(), 1.0));
}

std::vector<std::string> ParameterNames(ModelId model) {
  std::vector<std::string> names = {"fx", "fy", "cx", "cy"};
  switch (model) {
    case ModelId::kPinhole: break;
    case ModelId::kPlumbBob: names.insert(names.end(), {"k1", "k2", "p1", "p2", "k3"}); break;
    case ModelId::kRationalPolynomial:
      names.insert(names.end(), {"k1", "k2", "p1", "p2", "k3", "k4", "k5", "k6"});
      break;
    case ModelId::kEquidistant: names.insert(names.end(), {"k1", "k2", "k3", "k4"}); break;
  }
  return names;
}

}  // namespace stereorig
