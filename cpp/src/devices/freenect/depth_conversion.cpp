#include "devices/freenect/depth_conversion.h"

#include <cmath>

namespace stereorig::devices::freenect {

double RawToMillimetres(int raw) {
  if (raw < 0 || raw >= kNoMeasurementRaw) return 0.0;
  const double inverse_depth = kC1 * raw + kC0;  // 1/m
  if (inverse_depth <= 0.0) return 0.0;
  const double mm = 1000.0 / inverse_depth;
  return mm > kMaxDepthMm ? 0.0 : mm;
}

double MillimetresToRaw(double mm) { return (1000.0 / mm - kC0) / kC1; }

RawToMmTable::RawToMmTable() {
  for (std::size_t raw = 0; raw < table_.size(); ++raw)
    table_[raw] = static_cast<std::uint16_t>(std::lround(RawToMillimetres(static_cast<int>(raw))));
}

void RawToMmTable::Convert(const std::uint16_t* raw, std::uint16_t* mm, std::size_t count) const {
  for (std::size_t i = 0; i < count; ++i) mm[i] = (*this)[raw[i]];
}

}  // namespace stereorig::devices::freenect
