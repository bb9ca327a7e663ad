// Reads frame sets from a device URI as fast as it delivers them, in C++: the floor that benchmarks/devices.py
// compares the Python loop with (same file, same run). Prints "sets N", "seconds S", "dropped D".
//   bench_devices URI [max_sets]   e.g. bench_devices "openni2:///tmp/x.oni?speed=0"
#include <cstdio>
#include <cstdlib>
#include <string>

#include "stereorig/core/error.h"
#include "stereorig/devices/device.h"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s URI [max_sets]\n", argv[0]);
    return 2;
  }
  const long max_sets = argc > 2 ? std::atol(argv[2]) : 1000000;
  try {
    auto device = stereorig::OpenDevice(argv[1]);
    stereorig::StartOptions options;
    options.streams[stereorig::StreamType::kDepth] = {};
    options.streams[stereorig::StreamType::kColor] = {};
    device->Start(options);
    long sets = 0;
    double checksum = 0;
    const double start = stereorig::MonotonicSeconds();
    while (sets < max_sets) {
      auto set = device->Read(5.0);
      if (!set) break;
      // Touch one pixel of each frame, as the Python loop does when it builds its arrays.
      for (const auto& f : set->frames) checksum += f.data.get()[0];
      ++sets;
    }
    const double seconds = stereorig::MonotonicSeconds() - start;
    std::printf("sets %ld\nseconds %.6f\ndropped %lld\nchecksum %.0f\n", sets, seconds,
                static_cast<long long>(device->Stats().dropped), checksum);
    device->Close();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_devices: %s\n", e.what());
    return 1;
  }
  return 0;
}
