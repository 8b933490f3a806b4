// The statistics a calibration is made of, each small and deterministic (the same inputs give the same
// numbers on any machine: no library random distributions, fixed sequences):
//   designs     maximin Latin hypercubes and a Halton sequence in a box of the unit cube
//   surrogate   a quadratic response surface per feature, with its leave-one-out error
//   covariance  the scatter between packs, with its correlations shrunk towards zero by the
//               optimal intensity (Schäfer–Strimmer) with the jackknife's variance of each correlation
//   quantiles   of weighted samples
//   feasibility where in the unit cube the model can run, as far as the runs so far tell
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

// The scatter between packs as a multivariate t (heavy tails: most packs close together, now and then
// one far off, as a layer that gives way): mean, scale matrix Ψ (its correlations shrunk by
// `shrinkage`, as shrunk_covariance's) and degrees of freedom ν. ν and the scale's size are chosen by
// leave-one-out prediction: each sample is predicted by the t fitted (EM) to the others, with its
// scale times c (1 + 1/(n - 1)), and (ν, c) maximise the sum of the left-out samples' log densities
// over ν in {1, 1.5, 2, 3, 4, 6, 8, 12, 20, 40, ∞} (∞: the Gaussian) and c on a geometric grid
// 0.03-4. That sum for the best Gaussian is kept beside it: their difference says how much the tails
// matter. Needs n >= 4 samples; features without spread get the floor of the others' smallest
// variance times 1e-6.
struct HeavyTailedScatter {
  double nu = 0.0;                     // the degrees of freedom (infinity: Gaussian)
  Eigen::VectorXd mean;
  Eigen::MatrixXd scale;               // Ψ, in the samples' units (covariance Ψ ν / (ν - 2) for ν > 2)
  double loo_log_likelihood = 0.0;     // at the chosen ν and c
  double gaussian_loo_log_likelihood = 0.0;
  int samples = 0;
};
HeavyTailedScatter heavy_tailed_scatter(const Eigen::MatrixXd& x, double shrinkage);

// Where the model can run, from the points run so far (their place in the unit cube, and whether
// they ran on every packing seed): a logistic regression of "ran" on the centred coordinates, with a
// small ridge (1e-3) on all but the constant. The runs are often separable (samples pulverise beyond
// some stiffness and strength): the ridge keeps the coefficients finite and puts the boundary between
// the points that ran and those that failed, about as far from both as it can (the maximum-margin
// plane, as the ridge goes to zero). A place is feasible where the probability that its runs succeed
// is at least one half. A plane learns which parameters matter, where a nearest-neighbour rule is
// blurred by those that do not; it cannot draw a curved or closed region, which a quadratic could,
// but from a few tens of points a quadratic draws feasible pockets beyond the failures, where no
// point has been run. With no failed point everything is feasible; with no point that ran nothing is
// known, and everything is too.
class Feasibility {
 public:
  Feasibility() = default;
  Feasibility(const std::vector<std::vector<double>>& u, const std::vector<bool>& ran);
  double probability(const std::vector<double>& u) const;
  bool feasible(const std::vector<double>& u) const { return probability(u) >= 0.5; }
  bool constrains() const { return coef_.size() > 0; }  // some point failed and some ran

 private:
  Eigen::VectorXd coef_;  // constant, then one per coordinate (of u - 0.5)
};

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
