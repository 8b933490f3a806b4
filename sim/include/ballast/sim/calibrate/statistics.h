// The statistics a calibration is made of, each small and deterministic (the same inputs give the same
// numbers on any machine: no library random distributions, fixed sequences):
//   designs     maximin Latin hypercubes and a Halton sequence in a box of the unit cube
//   surrogate   a quadratic response surface per feature, with its leave-one-out error
//   covariance  the scatter between packs, with its correlations shrunk towards zero by the
//               optimal intensity (Schäfer–Strimmer) with the jackknife's variance of each correlation
//   quantiles   of weighted samples
#pragma once
#include <Eigen/Dense>
#include <cstdint>
#include <vector>

namespace ballast::sim::stats {

struct Box {
  std::vector<double> lo, hi;  // in the unit cube
  static Box unit(size_t p) { return {std::vector<double>(p, 0.0), std::vector<double>(p, 1.0)}; }
  size_t dim() const { return lo.size(); }
};

// A counter-based generator (SplitMix64): the same seed gives the same numbers everywhere.
class SplitMix {
 public:
  explicit SplitMix(std::uint64_t seed) : s_(seed) {}
  std::uint64_t next();
  double uniform();  // [0, 1), 53 bits
 private:
  std::uint64_t s_;
};

// n points of a Latin hypercube in `box`, the best of `tries` by the smallest pairwise distance.
std::vector<std::vector<double>> maximin_lhs(size_t n, const Box& box, std::uint64_t seed, int tries = 200);
// The i-th point (i >= 1) of the Halton sequence in `box` (bases 2, 3, 5, ...), with a fixed shift
// (Cranley–Patterson, from `seed`) so that no point sits on the box's faces.
std::vector<double> halton(std::uint64_t i, const Box& box, std::uint64_t seed);

// Y (n x m) regressed on the quadratic (or, with too few points, linear) monomials of X (n x p).
class Surrogate {
 public:
  void fit(const std::vector<std::vector<double>>& x, const Eigen::MatrixXd& y);
  Eigen::VectorXd predict(const std::vector<double>& x) const;
  // Root mean square of the leave-one-out residuals per feature (PRESS), the surrogate's error.
  const Eigen::VectorXd& loo_rms() const { return loo_; }
  bool quadratic() const { return quadratic_; }
  size_t terms() const { return static_cast<size_t>(coef_.rows()); }
  static size_t quadratic_terms(size_t p) { return 1 + p + p * (p + 1) / 2; }

 private:
  Eigen::RowVectorXd basis(const std::vector<double>& x) const;
  bool quadratic_ = true;
  size_t p_ = 0;
  Eigen::MatrixXd coef_;
  Eigen::VectorXd loo_;
};

struct ShrunkCovariance {
  Eigen::MatrixXd cov;
  double intensity = 0.0;  // 0: the sample covariance; 1: its diagonal
  int samples = 0;
  bool jackknife = false;  // the intensity from the jackknife (more samples than features per block)
};
// The covariance of the rows of `x` (samples x features) with the correlations shrunk towards zero.
// `block` (empty, or one id per feature): the intensity is estimated from the pairs within a block
// only, the pairs whose covariance matters most (a calibration's blocks are its recordings: features
// of one recording share a pack, those of two recordings only the seed mean); all pairs are shrunk alike.
ShrunkCovariance shrunk_covariance(const Eigen::MatrixXd& x, const std::vector<int>& block = {});

// The median (the mean of the middle two for an even count); NaN for none.
double median(std::vector<double> v);

// The value below which `q` of the weight lies (weights need not be normalised).
double weighted_quantile(std::vector<std::pair<double, double>> value_weight, double q);

// min over x in the box [lo, hi] of |r - A x|^2, and the x that gives it (A: m x k, k at most 8). A
// convex quadratic over a box has its minimum on one face, where each variable is free or at one of
// its bounds: every face is tried (3^k), and the lowest minimum of the free variables that lies
// inside the box is the answer. Exact, and cheap for the few parameters of a screening.
double box_least_squares(const Eigen::MatrixXd& A, const Eigen::VectorXd& r, const Eigen::VectorXd& lo,
                         const Eigen::VectorXd& hi, Eigen::VectorXd& best_x);

}  // namespace ballast::sim::stats
