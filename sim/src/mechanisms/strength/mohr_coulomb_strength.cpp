// Mohr–Coulomb in principal stresses (tension positive), with a size-dependent cohesion c = c_0 / r_eq:
// a rock breaks when (σ_I − σ_III)/2 >= c cos φ − (σ_I + σ_III)/2 sin φ. Expressed as the von Mises
// stress at which the condition is reached for this stress state's shape: σ scaled by t reaches it at
// t = c cos φ / ((σ_I − σ_III)/2 + (σ_I + σ_III)/2 sin φ), so the strength is t σ_vM.
#include <Eigen/Eigenvalues>
#include <cmath>

#include "ballast/sim/crushing.h"
#include "../entries.h"

namespace ballast::sim {
namespace {

class MohrCoulombStrength final : public StrengthLaw {
 public:
  MohrCoulombStrength(double c0, double phi_deg) : c0_(c0), phi_(phi_deg * M_PI / 180.0) {}
  const char* name() const override { return "mohr-coulomb"; }
  double strength_Pa(const Body& b, const Mat3& sigma) const override {
    Eigen::SelfAdjointEigenSolver<Mat3> eig(sigma, Eigen::EigenvaluesOnly);
    const double s1 = eig.eigenvalues()(2), s3 = eig.eigenvalues()(0);
    const double c = c0_ / b.shape->local.r_eq();
    const double load = 0.5 * (s1 - s3) + 0.5 * (s1 + s3) * std::sin(phi_);
    if (!(load > 0.0)) return std::numeric_limits<double>::infinity();
    return von_mises(sigma) * c * std::cos(phi_) / load;
  }

 private:
  double c0_, phi_;
};

}  // namespace

MechanismEntry<StrengthLaw> mohr_coulomb_strength_law() {
  return {"mohr-coulomb", "(s_I - s_III)/2 >= c cos(phi) - (s_I + s_III)/2 sin(phi), cohesion c = c0 / r_eq",
          {{"mc_c0_Pa_m", 3e4, "Pa m", "cohesion constant: c = c0 / r_eq", 0.0, std::numeric_limits<double>::infinity(),
            true, false},
           {"mc_phi_deg", 30.0, "degrees", "internal friction angle of the rock material", 0.0, 90.0, false, true}},
          [](const ParamValues& p) { return std::make_shared<MohrCoulombStrength>(p.at("mc_c0_Pa_m"), p.at("mc_phi_deg")); }};
}

}  // namespace ballast::sim
