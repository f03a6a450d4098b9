// The classical RK4 of finite_time_ctrl.integrators.RK4, held torque.
#pragma once

#include "dynamics.hpp"

namespace ftc {

struct RK4 {
  Vec a1, a2, a3, a4, v2, v3, v4, qs, dv, t;

  RK4(int nq, int nv)
      : a1(nv), a2(nv), a3(nv), a4(nv), v2(nv), v3(nv), v4(nv), qs(nq),
        dv(nv), t(nv) {}

  // One step h [s] of q̇ = v, v̇ = a(q, v, tau), in place; the stages as in
  // RK4.step (each stage's configuration moves from the start of the
  // step). Returns false if a forward dynamics found a mass matrix that
  // is not positive definite.
  bool step(const Dynamics &dyn, Data &data, Vec &q, Vec &v, const Vec &tau,
            double h) {
    const double hh = 0.5 * h;
    bool ok = dyn.forward(data, q, v, tau, t, a1);
    v2 = v + hh * a1;
    dv = hh * v;
    dyn.move(q, dv, qs);
    ok &= dyn.forward(data, qs, v2, tau, t, a2);
    v3 = v + hh * a2;
    dv = hh * v2;
    dyn.move(q, dv, qs);
    ok &= dyn.forward(data, qs, v3, tau, t, a3);
    v4 = v + h * a3;
    dv = h * v3;
    dyn.move(q, dv, qs);
    ok &= dyn.forward(data, qs, v4, tau, t, a4);
    const double h6 = h / 6.0;
    dv = h6 * (v + 2.0 * (v2 + v3) + v4);
    dyn.move(q, dv, qs);
    q = qs;
    v = v + h6 * (a1 + 2.0 * (a2 + a3) + a4);
    return ok;
  }
};

}  // namespace ftc
