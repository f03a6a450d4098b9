// Exponential RK4 (Cox and Matthews' ETDRK4): the plant's step with its
// dissipation integrated exactly, the twin of
// finite_time_ctrl.plants._exponential.exponential_rk4_step.
//
// Over one step from (q0, v0) the dissipation is linearised at its start,
// A = M(q0)^-1 D_eff(v0) (dissipation.hpp), the linear part integrated
// exactly and the rest N = a(q, v) + A v by ETDRK4, Eqs. (26)-(29) of
// [CoxMatthews2002], in the modal coordinates of A.
#pragma once

#include "dissipation.hpp"

namespace ftc {

class ExponentialRK4 {
 public:
  explicit ExponentialRK4(int nq, int nv);

  // One step h [s] in place; false if M(q) or a forward dynamics' mass
  // matrix is not positive definite (the state is then NaN).
  bool step(const Dynamics &dyn, Data &data, Vec &q, Vec &v, const Vec &tau,
            double h);

 private:
  // Modal N at (move(q, dq), w), dq and y modal, w = right y.
  bool rest(const Dynamics &dyn, Data &data, const Vec &q, const Vec &tau,
            const Vec &dq, const Vec &y, Vec &out);

  Linearisation lin;
  Vec p0c, p1c, p2c, p0h, p1h, p2h, p3h, p4h;
  Vec y0, n0, dq_v, v_half, dq_a, y_a, n_a, n_b, m, dq_c, n_c, n_ab, dq, y;
  Vec x, dq_j, w, a_w, a, t, qs, tmp;
};

}  // namespace ftc
