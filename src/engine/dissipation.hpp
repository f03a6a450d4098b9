// The linear part of a robot's dissipation and functions of it: the twin
// of finite_time_ctrl._dissipation, read by the exponential plant
// (exponential.hpp) and the sampled damping compensation (laws).
//
// Damping and regularised Coulomb friction linearised about a velocity v0
// act as D_eff(v0) = D + diag(F_c sech^2(v0 / v_s) / v_s); the velocities
// then relax as dv/dt = -A v, A = M^-1 D_eff, similar to the symmetric
// S = L^-1 D_eff L^-T (M = L L^T) = U diag(rates) U^T, so that
// f(A) x = right (f(rates) * (left x)), right = L^-T U, left = U^T L^T.
// The phi-functions of exponential integrators, phi_0(z) = e^z,
// phi_(k+1)(z) = (phi_k(z) - 1/k!) / z, are evaluated at z = -h rates.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "dynamics.hpp"

namespace ftc {

// The diagonal of D_eff at the velocity v: _dissipation.slopes.
void slopes(const Dynamics &dyn, const Vec &v, Vec &d);

// phi_k(-x) for k = 0 .. k_max (k_max <= 8) into out[0 .. k_max]:
// _dissipation.phis for one argument x >= 0 (its series below x = 1, its
// recurrence from e^-x above).
void phis(int k_max, double x, double *out);

// The decomposition of M(q)^-1 D_eff(v) of one state, with the scratch it
// needs (sized once): _dissipation.linearisation for one member.
class Linearisation {
 public:
  explicit Linearisation(int nv);

  // Decompose at (q, v); false (and NaN rates) if M(q) is not positive
  // definite.
  bool compute(const Dynamics &dyn, Data &data, const Vec &q, const Vec &v);

  // out = left x: modal coordinates.
  void modal(const Vec &x, Vec &out) const { out.noalias() = left * x; }
  // out = right y: back to joint coordinates.
  void physical(const Vec &y, Vec &out) const { out.noalias() = right * y; }

  Vec rates;  // the eigenvalues of A, ascending [1/s]
  Mat right, left;

 private:
  Mat M, L, Linv, S;
  Vec d;
  Eigen::LLT<Mat> llt;
  Eigen::SelfAdjointEigenSolver<Mat> eigen;
};

}  // namespace ftc
