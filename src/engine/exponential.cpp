#include "exponential.hpp"

namespace ftc {

ExponentialRK4::ExponentialRK4(int nq, int nv)
    : lin(nv), p0c(nv), p1c(nv), p2c(nv), p0h(nv), p1h(nv), p2h(nv),
      p3h(nv), p4h(nv), y0(nv), n0(nv), dq_v(nv), v_half(nv), dq_a(nv),
      y_a(nv), n_a(nv), n_b(nv), m(nv), dq_c(nv), n_c(nv), n_ab(nv), dq(nv),
      y(nv), x(nv), dq_j(nv), w(nv), a_w(nv), a(nv), t(nv), qs(nq),
      tmp(nv) {}

bool ExponentialRK4::rest(const Dynamics &dyn, Data &data, const Vec &q,
                          const Vec &tau, const Vec &dq_m, const Vec &y_m,
                          Vec &out) {
  lin.physical(dq_m, dq_j);
  lin.physical(y_m, w);
  x = lin.rates.cwiseProduct(y_m);
  lin.physical(x, a_w);
  dyn.move(q, dq_j, qs);
  const bool ok = dyn.forward(data, qs, w, tau, t, a);
  tmp = a + a_w;
  lin.modal(tmp, out);
  return ok;
}

bool ExponentialRK4::step(const Dynamics &dyn, Data &data, Vec &q, Vec &v,
                          const Vec &tau, double h) {
  bool ok = lin.compute(dyn, data, q, v);
  const Vec &lam = lin.rates;
  const double c = 0.5 * h;
  double p[5];
  for (int j = 0; j < lam.size(); ++j) {
    phis(2, c * lam[j], p);
    p0c[j] = p[0], p1c[j] = p[1], p2c[j] = p[2];
    phis(4, h * lam[j], p);
    p0h[j] = p[0], p1h[j] = p[1], p2h[j] = p[2], p3h[j] = p[3], p4h[j] = p[4];
  }
  const auto A = [](const Vec &u) { return u.array(); };
  lin.modal(v, y0);
  ok &= dyn.forward(data, q, v, tau, t, a);
  lin.modal(a, n0);
  n0 = (A(n0) + A(lam) * A(y0)).matrix();
  // Stages a and b start from (q, v); stage c from a (Cox and Matthews).
  dq_v = ((c * A(p1c)) * A(y0)).matrix();
  v_half = (A(p0c) * A(y0)).matrix();
  dq_a = (A(dq_v) + ((c * c) * A(p2c)) * A(n0)).matrix();
  y_a = (A(v_half) + (c * A(p1c)) * A(n0)).matrix();
  ok &= rest(dyn, data, q, tau, dq_a, y_a, n_a);
  dq_c = (A(dq_v) + ((c * c) * A(p2c)) * A(n_a)).matrix();  // stage b's dq
  m = (A(v_half) + (c * A(p1c)) * A(n_a)).matrix();         // and its y
  ok &= rest(dyn, data, q, tau, dq_c, m, n_b);
  m = (2.0 * A(n_b) - A(n0)).matrix();
  dq_c = ((A(dq_a) + (c * A(p1c)) * A(y_a)) + ((c * c) * A(p2c)) * A(m))
             .matrix();
  y = (A(p0c) * A(y_a) + (c * A(p1c)) * A(m)).matrix();
  ok &= rest(dyn, data, q, tau, dq_c, y, n_c);
  n_ab = n_a + n_b;
  const auto P4 = A(p4h), P3 = A(p3h), P2 = A(p2h), P1 = A(p1h);
  dq = ((h * P1) * A(y0) +
        (h * h) * ((((P2 - 3.0 * P3) + 4.0 * P4) * A(n0) +
                    (2.0 * (P3 - 2.0 * P4)) * A(n_ab)) +
                   (4.0 * P4 - P3) * A(n_c)))
           .matrix();
  y = (A(p0h) * A(y0) +
       h * ((((P1 - 3.0 * P2) + 4.0 * P3) * A(n0) +
             (2.0 * (P2 - 2.0 * P3)) * A(n_ab)) +
            (4.0 * P3 - P2) * A(n_c)))
          .matrix();
  lin.physical(dq, dq_j);
  lin.physical(y, v);
  dyn.move(q, dq_j, qs);
  q = qs;
  return ok;
}

}  // namespace ftc
