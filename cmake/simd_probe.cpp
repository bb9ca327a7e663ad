// Configure-time probe (cmake/SimdTargets.cmake): prints the Highway targets this build could dispatch to
// but this CPU cannot run, as a HWY_DISABLED_TARGETS bit mask.
#define HWY_COMPILE_ALL_ATTAINABLE
#define HWY_WANT_AVX3_DL
#include <hwy/targets.h>

#include <cstdint>
#include <cstdio>

int main() {
  const int64_t supported = hwy::SupportedTargets();
  int64_t disabled = 0;
  for (int bit = 0; bit < 62; ++bit) {
    const int64_t target = int64_t{1} << bit;
    if ((HWY_ATTAINABLE_TARGETS & target) && !(supported & target)) disabled |= target;
  }
  std::printf("%lld", static_cast<long long>(disabled));
  return 0;
}
