// Fundamental matrix from point matches: Hartley-normalized 8-point and 7-point solvers, Sampson errors
// and epipolar lines.
#include <Eigen/Dense>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/eigen_decompositions.h"
#include "stereo/geometry/geometry_internal.h"
#include "stereorig/core/error.h"

namespace stereorig {
namespace geometry {

void CheckFinite(const Eigen::MatrixXd& m, const char* argument) {
  Require(m.allFinite(), argument, "finite values (no NaN or infinity)");
}

void CheckMatches(const Points2d& left, const Points2d& right, std::size_t min_matches, const char* what) {
  Require(left.size() == right.size(), "right_points",
          "as many points as left_points (" + std::to_string(left.size()) + "), got " + std::to_string(right.size()));
  for (std::size_t i = 0; i < left.size(); ++i) {
    if (!left[i].allFinite()) Require(false, "left_points", "finite points; point " + std::to_string(i) + " is not");
    if (!right[i].allFinite()) Require(false, "right_points", "finite points; point " + std::to_string(i) + " is not");
  }
  if (left.size() < min_matches)
    throw CalibrationError(std::string(what) + ": needs at least " + std::to_string(min_matches) + " matches, got " +
                           std::to_string(left.size()));
}

bool HartleyNormalization(const Points2d& points, Eigen::Matrix3d* T) {
  if (points.empty()) return false;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  double mean_distance = 0.0;
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  for (const auto& p : points) {
    const Eigen::Vector2d d = p - mean;
    mean_distance += d.norm();
    scatter += d * d.transpose();
  }
  mean_distance /= static_cast<double>(points.size());
  if (!(mean_distance > 0.0)) return false;
  // Collinear points leave no spread across their line: a rank-1 scatter matrix.
  const Eigen::Vector2d eig =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(scatter, Eigen::EigenvaluesOnly).eigenvalues();
  if (!(eig(0) > 1e-10 * eig(1))) return false;
  const double s = std::sqrt(2.0) / mean_distance;
  *T << s, 0, -s * mean.x(), 0, s, -s * mean.y(), 0, 0, 1;
  return true;
}

Points2d Transform(const Eigen::Matrix3d& T, const Points2d& points) {
  Points2d out(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    out[i] = T.topLeftCorner<2, 2>() * points[i] + T.topRightCorner<2, 1>();
  return out;
}

Eigen::Matrix3d EnforceRank2(const Eigen::Matrix3d& F) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(F, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Vector3d s = svd.singularValues();
  s(2) = 0.0;
  Eigen::Matrix3d r = svd.matrixU() * s.asDiagonal() * svd.matrixV().transpose();
  return r / r.norm();
}

namespace {

// One row of the linear system x2^T F x1 = 0 in F's row-major entries.
Eigen::Matrix<double, 1, 9> EpipolarRow(const Eigen::Vector2d& x1, const Eigen::Vector2d& x2) {
  const double a[3] = {x1.x(), x1.y(), 1.0}, b[3] = {x2.x(), x2.y(), 1.0};
  Eigen::Matrix<double, 1, 9> row;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) row(3 * i + j) = b[i] * a[j];
  return row;
}

Eigen::Matrix3d RowMajor(const Eigen::Matrix<double, 9, 1>& f) {
  Eigen::Matrix3d F;
  F << f(0), f(1), f(2), f(3), f(4), f(5), f(6), f(7), f(8);
  return F;
}

// Real roots of c0 + c1 a + c2 a^2 + c3 a^3 (polished by Newton). `at_infinity` is set when c3 vanishes:
// then the direction of the parameterization itself is a solution.
std::vector<double> CubicRealRoots(const double c[4], bool* at_infinity) {
  const double scale = std::max({std::abs(c[0]), std::abs(c[1]), std::abs(c[2]), std::abs(c[3])});
  std::vector<double> roots;
  *at_infinity = false;
  if (!(scale > 0.0)) return roots;
  if (std::abs(c[3]) <= 1e-12 * scale) {
    *at_infinity = true;
    if (std::abs(c[2]) > 1e-12 * scale) {
      const double disc = c[1] * c[1] - 4 * c[2] * c[0];
      if (disc >= 0) {
        const double q = -0.5 * (c[1] + std::copysign(std::sqrt(disc), c[1]));
        roots.push_back(q / c[2]);
        if (q != 0.0) roots.push_back(c[0] / q);
      }
    } else if (std::abs(c[1]) > 1e-12 * scale) {
      roots.push_back(-c[0] / c[1]);
    }
    return roots;
  }
  Eigen::Matrix3d companion = Eigen::Matrix3d::Zero();
  companion(1, 0) = 1.0;
  companion(2, 1) = 1.0;
  for (int i = 0; i < 3; ++i) companion(i, 2) = -c[i] / c[3];
  const Eigen::Vector3cd ev = Eigen::EigenSolver<Eigen::Matrix3d>(companion, false).eigenvalues();
  for (int i = 0; i < 3; ++i) {
    if (std::abs(ev(i).imag()) > 1e-8 * (1.0 + std::abs(ev(i).real()))) continue;
    double a = ev(i).real();
    for (int k = 0; k < 2; ++k) {
      const double p = ((c[3] * a + c[2]) * a + c[1]) * a + c[0];
      const double dp = (3 * c[3] * a + 2 * c[2]) * a + c[1];
      if (dp == 0.0) break;
      a -= p / dp;
    }
    roots.push_back(a);
  }
  return roots;
}

}  // namespace

bool EightPointNormalized(const Points2d& left, const Points2d& right, Eigen::Matrix3d* F) {
  const Eigen::Index n = static_cast<Eigen::Index>(left.size());
  if (n < 8) return false;
  Eigen::Matrix<double, Eigen::Dynamic, 9> A(n, 9);
  for (Eigen::Index i = 0; i < n; ++i) A.row(i) = EpipolarRow(left[i], right[i]);
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
  const auto& s = svd.singularValues();
  // A unique solution needs rank 8: a second (near) null direction means a degenerate configuration.
  if (!(s(7) > 1e-10 * s(0))) return false;
  *F = EnforceRank2(RowMajor(svd.matrixV().col(8)));
  return F->allFinite();
}

std::vector<Eigen::Matrix3d> SevenPointNormalized(const Points2d& left, const Points2d& right) {
  std::vector<Eigen::Matrix3d> solutions;
  if (left.size() != 7) return solutions;
  Eigen::Matrix<double, 7, 9> A;
  for (int i = 0; i < 7; ++i) A.row(i) = EpipolarRow(left[i], right[i]);
  Eigen::JacobiSVD<Eigen::Matrix<double, 7, 9>> svd(A, Eigen::ComputeFullV);
  const auto& s = svd.singularValues();
  if (!(s(6) > 1e-10 * s(0))) return solutions;
  const Eigen::Matrix3d F1 = RowMajor(svd.matrixV().col(7)), F2 = RowMajor(svd.matrixV().col(8));
  // det(a F1 + (1 - a) F2) is a cubic in a: its coefficients from four exact evaluations.
  const Eigen::Matrix3d D = F1 - F2;
  const double p0 = F2.determinant(), p1 = F1.determinant(), pm1 = (F2 - D).determinant(),
               p2 = (F2 + 2.0 * D).determinant();
  double c[4];
  c[0] = p0;
  c[2] = 0.5 * (p1 + pm1) - p0;
  const double odd = 0.5 * (p1 - pm1);  // c1 + c3
  c[3] = (p2 - p0 - 4.0 * c[2] - 2.0 * odd) / 6.0;
  c[1] = odd - c[3];
  bool at_infinity = false;
  for (double a : CubicRealRoots(c, &at_infinity)) solutions.push_back(EnforceRank2(F2 + a * D));
  if (at_infinity && D.norm() > 0.0) solutions.push_back(EnforceRank2(D));
  solutions.erase(
      std::remove_if(solutions.begin(), solutions.end(), [](const Eigen::Matrix3d& F) { return !F.allFinite(); }),
      solutions.end());
  return solutions;
}

Eigen::Vector4d TriangulateOne(const Matrix34d& P1, const Matrix34d& P2, const Eigen::Vector2d& x1,
                               const Eigen::Vector2d& x2) {
  Eigen::Matrix4d A;
  A.row(0) = x1.x() * P1.row(2) - P1.row(0);
  A.row(1) = x1.y() * P1.row(2) - P1.row(1);
  A.row(2) = x2.x() * P2.row(2) - P2.row(0);
  A.row(3) = x2.y() * P2.row(2) - P2.row(1);
  Eigen::JacobiSVD<Eigen::Matrix4d> svd(A, Eigen::ComputeFullV);
  Eigen::Vector4d X = svd.matrixV().col(3);
  if (X(3) < 0) X = -X;
  return X;
}

namespace {

// Normalizes both images; throws CalibrationError for collinear points.
void NormalizeBoth(const Points2d& left, const Points2d& right, Eigen::Matrix3d* T1, Eigen::Matrix3d* T2) {
  if (!HartleyNormalization(left, T1))
    throw CalibrationError("left: the points are collinear (or coincident); the fundamental matrix is not determined");
  if (!HartleyNormalization(right, T2))
    throw CalibrationError("right: the points are collinear (or coincident); the fundamental matrix is not determined");
}

Eigen::Matrix3d Denormalize(const Eigen::Matrix3d& Fn, const Eigen::Matrix3d& T1, const Eigen::Matrix3d& T2) {
  const Eigen::Matrix3d F = T2.transpose() * Fn * T1;
  return F / F.norm();
}

}  // namespace
}  // namespace geometry

Eigen::Matrix3d FundamentalEightPoint(const Points2d& left, const Points2d& right) {
  geometry::CheckMatches(left, right, 8, "FundamentalEightPoint");
  Eigen::Matrix3d T1, T2, Fn;
  geometry::NormalizeBoth(left, right, &T1, &T2);
  if (!geometry::EightPointNormalized(geometry::Transform(T1, left), geometry::Transform(T2, right), &Fn))
    throw CalibrationError(
        "FundamentalEightPoint: degenerate matches (the linear system has more than one solution: too few distinct "
        "points, or all scene points on a plane or a critical surface)");
  return geometry::Denormalize(Fn, T1, T2);
}

std::vector<Eigen::Matrix3d> FundamentalSevenPoint(const Points2d& left, const Points2d& right) {
  geometry::CheckMatches(left, right, 7, "FundamentalSevenPoint");
  Require(left.size() == 7, "left_points", "exactly 7 matches, got " + std::to_string(left.size()));
  Eigen::Matrix3d T1, T2;
  geometry::NormalizeBoth(left, right, &T1, &T2);
  std::vector<Eigen::Matrix3d> out;
  for (const auto& Fn : geometry::SevenPointNormalized(geometry::Transform(T1, left), geometry::Transform(T2, right)))
    out.push_back(geometry::Denormalize(Fn, T1, T2));
  if (out.empty())
    throw CalibrationError("FundamentalSevenPoint: degenerate matches (the 7 equations are not independent)");
  return out;
}

double SampsonError(const Eigen::Matrix3d& F, const Eigen::Vector2d& left, const Eigen::Vector2d& right) {
  return geometry::SampsonSquared(F, left, right);
}

std::vector<double> SampsonDistances(const Eigen::Matrix3d& F, const Points2d& left, const Points2d& right) {
  geometry::CheckFinite(F, "F");
  geometry::CheckMatches(left, right, 0, "SampsonDistances");
  std::vector<double> d(left.size());
  for (std::size_t i = 0; i < left.size(); ++i) d[i] = std::sqrt(geometry::SampsonSquared(F, left[i], right[i]));
  return d;
}

std::vector<Eigen::Vector3d> EpipolarLines(const Eigen::Matrix3d& F, const Points2d& points, int image_of_points) {
  Require(image_of_points == 1 || image_of_points == 2, "image_of_points", "1 (left) or 2 (right)");
  geometry::CheckFinite(F, "F");
  const Eigen::Matrix3d M = image_of_points == 1 ? Eigen::Matrix3d(F) : Eigen::Matrix3d(F.transpose());
  std::vector<Eigen::Vector3d> lines(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d l = M * points[i].homogeneous();
    const double n = l.head<2>().norm();
    lines[i] = n > 0.0 ? Eigen::Vector3d(l / n) : Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  }
  return lines;
}

}  // namespace stereorig
