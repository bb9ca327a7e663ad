#pragma once
// The library's one parallel loop. Every parallel kernel (matchers, detection, the speckle simulator and decoder)
// runs through ParallelFor, so they share one rule for the thread count and one for errors.
#include <algorithm>
#include <functional>

namespace stereorig {

// The threads a request stands for: `requested` when positive, every hardware thread for 0 (at least 1).
int ThreadCount(int requested);

// fn(i) for every i in [0, n), on up to ThreadCount(threads) threads, the calling thread one of them. Tasks are
// handed out in order by one counter, so which task runs where never changes what a task computes: a kernel whose
// task i writes only its own outputs gives bit-identical results for any thread count. The first exception stops
// the handing out of further tasks and is rethrown to the caller once every thread has finished.
void ParallelFor(int n, int threads, const std::function<void(int)>& fn);

// fn(y0, y1) over rows [0, rows) in bands of `band` rows (the bands are fixed by the image, not the threads).
template <typename F>
void ParallelRows(int rows, int threads, F&& fn, int band = 8) {
  const int bands = (rows + band - 1) / band;
  ParallelFor(bands, threads, [&](int b) { fn(b * band, std::min(rows, (b + 1) * band)); });
}

}  // namespace stereorig
