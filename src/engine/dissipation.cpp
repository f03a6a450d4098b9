#include "dissipation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <pinocchio/algorithm/crba.hpp>

namespace ftc {

namespace {

// _dissipation's constants: the series of phi_kmax below x = 1, with 16
// terms; e^-x taken as 0 beyond x = 50.
constexpr double kSeriesBelow = 1.0;
constexpr int kSeriesTerms = 16;
constexpr double kNegligible = 50.0;

// 1/j!, j = 0 .. 24, as Python computes 1.0 / math.factorial(j): j! exact,
// rounded once to a double.
struct InverseFactorials {
  double value[25];
  InverseFactorials() {
    unsigned __int128 f = 1;
    for (int j = 0; j < 25; ++j) {
      if (j > 0) f *= static_cast<unsigned>(j);
      value[j] = 1.0 / static_cast<double>(f);
    }
  }
};

const InverseFactorials kInverseFactorial;

}  // namespace

void slopes(const Dynamics &dyn, const Vec &v, Vec &d) {
  d = dyn.damping;
  if (!dyn.has_coulomb) return;
  const double vs = dyn.coulomb_velocity;
  for (int j = 0; j < d.size(); ++j) {
    // sech^2 x = 4 e^-2|x| / (1 + e^-2|x|)^2, 0 beyond |x| = 25.
    const double a = std::abs(v[j] / vs);
    const double t = std::exp(-2.0 * std::min(a, 0.5 * kNegligible));
    const double sech2 =
        (2.0 * a > kNegligible) ? 0.0 : 4.0 * t / ((1.0 + t) * (1.0 + t));
    d[j] = d[j] + (dyn.coulomb[j] / vs) * sech2;
  }
}

void phis(int k_max, double x, double *out) {
  const double *inv = kInverseFactorial.value;
  if (x < kSeriesBelow) {
    // Horner's rule on the series of phi_kmax, then the downward
    // recurrence phi_k = 1/k! - x phi_(k+1).
    double acc = inv[kSeriesTerms + k_max];
    for (int n = kSeriesTerms - 1; n >= 0; --n) acc = inv[n + k_max] - x * acc;
    out[k_max] = acc;
    for (int k = k_max - 1; k >= 0; --k) out[k] = inv[k] - x * out[k + 1];
    return;
  }
  // e^-x, 0 beyond kNegligible (never a subnormal number), then upward.
  out[0] = (x > kNegligible) ? 0.0 : std::exp(-std::min(x, kNegligible));
  for (int k = 0; k < k_max; ++k) out[k + 1] = (inv[k] - out[k]) / x;
}

Linearisation::Linearisation(int nv)
    : rates(nv), right(nv, nv), left(nv, nv), M(nv, nv), L(nv, nv),
      Linv(nv, nv), S(nv, nv), d(nv), llt(nv), eigen(nv) {}

bool Linearisation::compute(const Dynamics &dyn, Data &data, const Vec &q,
                            const Vec &v) {
  const int n = static_cast<int>(rates.size());
  // CRBA fills the upper triangle; M is its symmetric completion, as
  // pin.crba returns it.
  pinocchio::crba(*dyn.model, data, CRef(q), pinocchio::Convention::LOCAL);
  M = data.M;
  M.triangularView<Eigen::StrictlyLower>() = M.transpose();
  slopes(dyn, v, d);
  llt.compute(M);
  if (llt.info() != Eigen::Success) {
    rates.setConstant(std::numeric_limits<double>::quiet_NaN());
    right.setIdentity();
    left.setIdentity();
    return false;
  }
  L = llt.matrixL();
  Linv.setIdentity(n, n);
  L.triangularView<Eigen::Lower>().solveInPlace(Linv);
  // S = L^-1 diag(d) L^-T, symmetric to round-off.
  S.noalias() = Linv * d.asDiagonal() * Linv.transpose();
  S = 0.5 * (S + S.transpose()).eval();
  eigen.compute(S, Eigen::ComputeEigenvectors);
  // S is positive semi-definite: a rate below 0 is round-off.
  rates = eigen.eigenvalues().cwiseMax(0.0);
  const Mat &U = eigen.eigenvectors();
  left.noalias() = U.transpose() * L.transpose();
  right.noalias() = Linv.transpose() * U;
  return true;
}

}  // namespace ftc
