#pragma once
// Under AddressSanitizer + UBSan (make test-asan, STEREORIG_SANITIZER_BUILD) the code runs 5-20x slower. The
// heaviest tests there keep every code path and every assertion but repeat them fewer times (fewer distances,
// poses or frames): the statistics are the release run's job (make test-cpp), memory and undefined-behaviour
// errors the sanitizer run's.
#include <initializer_list>
#include <vector>

namespace stereorig::test_support {

#ifdef STEREORIG_SANITIZER_BUILD
inline constexpr bool kSanitizerBuild = true;
#else
inline constexpr bool kSanitizerBuild = false;
#endif

// `full` in the release tests, `sanitized` (a subset of it) under the sanitizers.
template <typename T>
std::vector<T> FullOrSanitized(std::initializer_list<T> full, std::initializer_list<T> sanitized) {
  return kSanitizerBuild ? std::vector<T>(sanitized) : std::vector<T>(full);
}

}  // namespace stereorig::test_support
