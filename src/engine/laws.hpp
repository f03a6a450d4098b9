// The built-in control laws, the twins of finite_time_ctrl.controllers.
//
// Each law is the same equation as its Python class, which stays the
// readable reference; tests/unit/engine/test_agreement.py runs both and
// holds them to the agreement contract of docs/performance.md. The engine
// knows a law by the name its Python class declares (engine_name) and
// reads its gains by name: the table below is the one definition of both
// (laws()). Adding a law is one function and one entry of that table.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "dynamics.hpp"

namespace ftc {

// The gains of one member, each (nv,), in the order of its law's `params`.
struct Gains {
  const double *p;
  int nv;
  Eigen::Map<const Vec> operator()(int j) const {
    return Eigen::Map<const Vec>(p + j * nv, nv);
  }
};

// Scratch vectors of one thread, sized once. After a law's torque, e and
// de hold the errors of Eq. (5) at that state.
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

// The torque of a law at one state: Controller.batch_torques for one row.
// z is the law's state (zero-size for a stateless law).
using TorqueFn = void (*)(const Dynamics &dyn, Data &data, const Gains &g,
                          const Vec &z, const Vec &q, const Vec &v,
                          const Vec &q_d, const Vec &v_d, const Vec &a_d,
                          Work &w, Vec &tau);
// The state one period dt later (Controller.update_state), called after
// the torque of the same instant (w.e, w.de hold its errors).
using UpdateFn = void (*)(const Gains &g, const Work &w, double dt, Vec &z);

struct LawEntry {
  std::string name;                 // the Python class's engine_name
  std::vector<std::string> params;  // the gains it reads, by name
  TorqueFn torque;
  UpdateFn update;  // nullptr: the law has no state
};

// Every law the engine has.
const std::vector<LawEntry> &laws();

// The entry named `name`; std::invalid_argument (naming the known ones)
// if there is none.
const LawEntry &law_named(const std::string &name);

}  // namespace ftc
