// LO-RANSAC for the fundamental matrix (Chum, Matas, Kittler, "Locally optimized RANSAC", 2003), MSAC-scored.
//
// Why LO-RANSAC: a 7-point hypothesis is fit to noisy points, so even an all-inlier sample leaves a model
// whose inlier set misses matches near the threshold. Re-fitting each new best model on its inliers (the LO
// step) recovers them, and lets the adaptive stopping rule use the true inlier ratio, so it stops sooner.
// The final Levenberg-Marquardt on the Sampson distances gives the maximum-likelihood-like model the
// accuracy comparison asks for, which plain RANSAC's final linear refit does not.
#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "stereo/geometry/geometry_internal.h"
#include "stereorig/core/error.h"

namespace stereorig {
namespace {

constexpr int kSampleSize = 7;

struct Score {
  double cost = std::numeric_limits<double>::infinity();  // MSAC: sum of min(d^2, t^2)
  int inliers = 0;
};

// MSAC score of F. Scoring stops early (exact: the cost only grows) once the cost exceeds `bail_out`;
// the partial score returned then compares as worse than `bail_out`.
Score Evaluate(const Eigen::Matrix3d& F, const Points2d& left, const Points2d& right, double t2,
               std::vector<std::uint8_t>* mask = nullptr, double bail_out = std::numeric_limits<double>::infinity()) {
  Score s;
  s.cost = 0.0;
  if (mask) mask->assign(left.size(), 0);
  for (std::size_t i = 0; i < left.size(); ++i) {
    if (s.cost > bail_out) return s;
    const double e = geometry::SampsonSquared(F, left[i], right[i]);
    if (e <= t2) {  // false for NaN
      s.cost += e;
      ++s.inliers;
      if (mask) (*mask)[i] = 1;
    } else {
      s.cost += t2;
    }
  }
  return s;
}

// Samples needed so that, with probability `confidence`, one of them is all inliers.
int RequiredIterations(int inliers, std::size_t n, double confidence, int max_iterations) {
  const double w = static_cast<double>(inliers) / static_cast<double>(n);
  const double all_inliers = std::pow(w, kSampleSize);
  if (all_inliers >= 1.0) return 1;
  if (all_inliers <= 0.0) return max_iterations;
  const double k = std::log(1.0 - confidence) / std::log(1.0 - all_inliers);
  if (!std::isfinite(k) || k >= max_iterations) return max_iterations;
  return std::max(1, static_cast<int>(std::ceil(k)));
}

template <typename T>
std::vector<T> Select(const std::vector<T>& all, const std::vector<std::uint8_t>& mask) {
  std::vector<T> out;
  for (std::size_t i = 0; i < all.size(); ++i)
    if (mask[i]) out.push_back(all[i]);
  return out;
}

// Linear 8-point refit (own normalization) on the masked matches; false when degenerate.
bool RefitOnInliers(const Points2d& left, const Points2d& right, const std::vector<std::uint8_t>& mask,
                    Eigen::Matrix3d* F) {
  const Points2d l = Select(left, mask), r = Select(right, mask);
  Eigen::Matrix3d T1, T2, Fn;
  if (l.size() < 8 || !geometry::HartleyNormalization(l, &T1) || !geometry::HartleyNormalization(r, &T2)) return false;
  if (!geometry::EightPointNormalized(geometry::Transform(T1, l), geometry::Transform(T2, r), &Fn)) return false;
  const Eigen::Matrix3d Fp = T2.transpose() * Fn * T1;
  *F = Fp / Fp.norm();
  return true;
}

// Fast least squares for the LO step: normal equations (9x9) of the masked matches in the global
// normalized coordinates, smallest eigenvector, rank 2, back to pixels. The squared conditioning costs
// digits the LO step does not need (the final refit uses the SVD).
bool LeastSquaresStep(const Points2d& ln, const Points2d& rn, const std::vector<std::uint8_t>& mask,
                      const Eigen::Matrix3d& T1, const Eigen::Matrix3d& T2, Eigen::Matrix3d* F) {
  Eigen::Matrix<double, 9, 9> M = Eigen::Matrix<double, 9, 9>::Zero();
  int count = 0;
  for (std::size_t i = 0; i < ln.size(); ++i) {
    if (!mask[i]) continue;
    const Eigen::Vector3d a = ln[i].homogeneous(), b = rn[i].homogeneous();
    Eigen::Matrix<double, 9, 1> row;
    row << b(0) * a, b(1) * a, b(2) * a;
    M.selfadjointView<Eigen::Lower>().rankUpdate(row);
    ++count;
  }
  if (count < 8) return false;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> eig(M.selfadjointView<Eigen::Lower>());
  if (eig.info() != Eigen::Success || !(eig.eigenvalues()(1) > 1e-12 * eig.eigenvalues()(8))) return false;
  const Eigen::Matrix<double, 9, 1> f = eig.eigenvectors().col(0);
  Eigen::Matrix3d Fn;
  Fn << f(0), f(1), f(2), f(3), f(4), f(5), f(6), f(7), f(8);
  const Eigen::Matrix3d Fp = T2.transpose() * geometry::EnforceRank2(Fn) * T1;
  *F = Fp / Fp.norm();
  return F->allFinite();
}

}  // namespace

FundamentalEstimate FindFundamentalRansac(const Points2d& left, const Points2d& right,
                                          const FundamentalRansacOptions& options) {
  geometry::CheckMatches(left, right, 8, "FindFundamentalRansac");
  Require(std::isfinite(options.threshold_px) && options.threshold_px > 0, "threshold_px",
          "a positive number of pixels");
  Require(options.confidence > 0 && options.confidence < 1, "confidence", "in (0, 1)");
  Require(options.max_iterations >= 1, "max_iterations", ">= 1");
  Eigen::Matrix3d T1, T2;
  if (!geometry::HartleyNormalization(left, &T1))
    throw CalibrationError("left: the points are collinear (or coincident); the fundamental matrix is not determined");
  if (!geometry::HartleyNormalization(right, &T2))
    throw CalibrationError("right: the points are collinear (or coincident); the fundamental matrix is not determined");
  const Points2d ln = geometry::Transform(T1, left), rn = geometry::Transform(T2, right);
  const std::size_t n = left.size();
  const double t2 = options.threshold_px * options.threshold_px;

  std::mt19937_64 rng(options.seed);
  Eigen::Matrix3d best_F = Eigen::Matrix3d::Zero();
  Score best;      // best model so far (after local optimization)
  Score best_raw;  // best plain 7-point hypothesis so far
  std::vector<std::uint8_t> mask;
  int needed = options.max_iterations, iterations = 0;
  Points2d sample_l(kSampleSize), sample_r(kSampleSize);
  std::size_t index[kSampleSize];
  while (iterations < needed) {
    ++iterations;
    for (int k = 0; k < kSampleSize; ++k) {
      bool fresh = false;
      while (!fresh) {
        index[k] = static_cast<std::size_t>(rng() % n);
        fresh = std::find(index, index + k, index[k]) == index + k;
      }
      sample_l[k] = ln[index[k]];
      sample_r[k] = rn[index[k]];
    }
    for (const Eigen::Matrix3d& Fn : geometry::SevenPointNormalized(sample_l, sample_r)) {
      Eigen::Matrix3d F = T2.transpose() * Fn * T1;
      F /= F.norm();
      // A hypothesis is worth polishing when it beats the best raw hypothesis, not only the best polished
      // model: otherwise an early polished model from a contaminated sample would shut out the raw (noisier,
      // hence costlier) hypotheses of later all-inlier samples.
      const double bound = std::max(best.cost, best_raw.cost);
      Score s = Evaluate(F, left, right, t2, nullptr, bound);
      if (s.cost >= bound) continue;
      if (s.cost < best_raw.cost) best_raw = s;
      // Local optimization: least squares on the inliers while it lowers the cost.
      for (int lo = 0; options.local_optimization && lo < 4 && s.inliers >= 8; ++lo) {
        Evaluate(F, left, right, t2, &mask);
        Eigen::Matrix3d F_lo;
        if (!LeastSquaresStep(ln, rn, mask, T1, T2, &F_lo)) break;
        const Score s_lo = Evaluate(F_lo, left, right, t2);
        if (s_lo.cost >= s.cost) break;
        F = F_lo;
        s = s_lo;
      }
      if (s.cost >= best.cost) continue;
      best = s;
      best_F = F;
      needed = std::min(needed, RequiredIterations(best.inliers, n, options.confidence, options.max_iterations));
    }
  }
  if (best.inliers < 8)
    throw CalibrationError("FindFundamentalRansac: no model with at least 8 inliers within " +
                           std::to_string(options.threshold_px) + " px after " + std::to_string(iterations) +
                           " samples (too many outliers, too small a threshold, or degenerate matches)");

  // Final model: linear refit on all inliers, then LM on their Sampson distances; the inlier set is
  // re-evaluated after each round and a round is kept only when it lowers the MSAC cost.
  Evaluate(best_F, left, right, t2, &mask);
  for (int round = 0; round < 3; ++round) {
    Eigen::Matrix3d F;
    if (!RefitOnInliers(left, right, mask, &F)) break;
    if (options.refine) F = RefineFundamental(F, Select(left, mask), Select(right, mask));
    std::vector<std::uint8_t> new_mask;
    const Score s = Evaluate(F, left, right, t2, &new_mask);
    if (s.cost >= best.cost || s.inliers < 8) break;
    best = s;
    best_F = F;
    const bool same = new_mask == mask;
    mask.swap(new_mask);
    if (same) break;
  }

  FundamentalEstimate out;
  out.F = best_F;
  out.iterations = iterations;
  const Score final_score = Evaluate(best_F, left, right, t2, &out.inliers);
  out.num_inliers = final_score.inliers;
  double sum = 0.0;
  for (std::size_t i = 0; i < n; ++i)
    if (out.inliers[i]) sum += geometry::SampsonSquared(best_F, left[i], right[i]);
  out.rms_sampson_px = std::sqrt(sum / std::max(1, out.num_inliers));
  return out;
}

}  // namespace stereorig
