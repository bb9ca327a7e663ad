#pragma once
// Row-band parallelism for the simulator and the decoder's normalization: bands are fixed by the image (and
// `band` rows), not the thread count, and every band is computed independently, so results do not depend on
// how many threads run.
#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

namespace stereorig::speckle_detail {

template <typename F>
void ParallelRows(int rows, int num_threads, F&& fn, int band = 8) {
  const int bands = (rows + band - 1) / band;
  int threads = num_threads > 0 ? num_threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = std::max(1, std::min(threads, bands));
  std::atomic<int> next{0};
  auto worker = [&] {
    for (int b = next++; b < bands; b = next++) fn(b * band, std::min(rows, (b + 1) * band));
  };
  std::vector<std::thread> pool;
  for (int i = 1; i < threads; ++i) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
}

}  // namespace stereorig::speckle_detail
