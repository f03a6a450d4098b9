// The built-in control laws, the twins of finite_time_ctrl.controllers.
//
// Each law is the same equation as its Python class, which stays the
// readable reference; tests/unit/engine/test_agreement.py runs both and
// holds them to 1e-12. The gains of one member are a (P, nv) row-major
// block in the order of the class's gain_names.
#pragma once

#include <cmath>

#include "dynamics.hpp"

namespace ftc {

// The order is finite_time_ctrl.engine._plan.LAWS.
enum class Law : int { FIDC = 0, IDC = 1, CTSM = 2, CFPD = 3, PID = 4 };

// Gains of one member: gain(j) is the j-th gain of gain_names, (nv,).
struct Gains {
  const double *p;
  int nv;
  Eigen::Map<const Vec> operator()(int j) const {
    return Eigen::Map<const Vec>(p + j * nv, nv);
  }
};

// Scratch vectors of one thread, sized once.
struct Work {
  Vec e, de, a, zero;
  explicit Work(int nv) : e(nv), de(nv), a(nv), zero(Vec::Zero(nv)) {}
};

// Sig(x)^a of Eq. (6): |x|^a sgn(x), with sgn(0) = 0 (numpy.copysign).
// NumPy computes |x| ** 0.5 as a square root, so does this.
inline double sig(double x, double a) {
  const double m = std::abs(x);
  return std::copysign(a == 0.5 ? std::sqrt(m) : std::pow(m, a), x);
}

// The torque of law `law` at one state: Controller.torques for one row.
// z is the PID law's integral of the error (its state); others ignore it.
void law_torque(Law law, const Dynamics &dyn, Data &data, const Gains &g,
                const Vec &z, const Vec &q, const Vec &v, const Vec &q_d,
                const Vec &v_d, const Vec &a_d, Work &w, Vec &tau);

// Whether the law carries a state (the PID law's integral).
inline bool has_state(Law law) { return law == Law::PID; }

}  // namespace ftc
