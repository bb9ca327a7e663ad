#include "stereorig/camera/models.h"

#include "stereorig/core/error.h"

namespace stereorig {

int NumDistortion(ModelId id) {
  return DispatchModel(id, [](auto model) { return decltype(model)::kNumDist; });
}

const char* ModelName(ModelId id) {
  return DispatchModel(id, [](auto model) { return decltype(model)::kName; });
}

ModelId ParseModelName(const std::string& name, const char* argument) {
  for (ModelId id : {ModelId::kPinhole, ModelId::kPlumbBob, ModelId::kRationalPolynomial, ModelId::kEquidistant}) {
    if (name == ModelName(id)) return id;
  }
  if (name == "fisheye") return ModelId::kEquidistant;
  throw InvalidArgument(std::string(argument) + ": unknown camera model '" + name +
                        "', expected one of pinhole, plumb_bob, rational_polynomial, equidistant (alias fisheye)");
}

}  // namespace stereorig
