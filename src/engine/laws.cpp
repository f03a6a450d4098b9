#include "laws.hpp"

#include <pinocchio/algorithm/rnea.hpp>

namespace ftc {

namespace {

// FIDC, Eq. (7): q̈_d - Kp Sig(e)^a1 - Kd Sig(ė)^a2 (FIDC.acceleration).
// Gains: Kp, Kd, a1, a2.
void fidc(const Gains &g, const Vec &e, const Vec &de, const Vec &a_d,
          Vec &a) {
  const auto Kp = g(0), Kd = g(1), a1 = g(2), a2 = g(3);
  for (int i = 0; i < a.size(); ++i)
    a[i] = a_d[i] - Kp[i] * sig(e[i], a1[i]) - Kd[i] * sig(de[i], a2[i]);
}

// IDC, Eq. (17): q̈_d - Kp e - Kd ė (IDC.acceleration). Gains: Kp, Kd.
void idc(const Gains &g, const Vec &e, const Vec &de, const Vec &a_d,
         Vec &a) {
  const auto Kp = g(0), Kd = g(1);
  for (int i = 0; i < a.size(); ++i)
    a[i] = a_d[i] - Kp[i] * e[i] - Kd[i] * de[i];
}

// CTSM, Eq. (18): s = e + beta Sig(ė)^gamma,
// q̈_d - [Sig(ė)^(2-gamma) / (beta gamma) + k1 s + k2 Sig(s)^r]
// (CTSM.acceleration). Gains: beta, gamma, k1, k2, r.
void ctsm(const Gains &g, const Vec &e, const Vec &de, const Vec &a_d,
          Vec &a) {
  const auto beta = g(0), gamma = g(1), k1 = g(2), k2 = g(3), r = g(4);
  for (int i = 0; i < a.size(); ++i) {
    const double s = e[i] + beta[i] * sig(de[i], gamma[i]);
    a[i] = a_d[i] - (sig(de[i], 2.0 - gamma[i]) / (beta[i] * gamma[i]) +
                     k1[i] * s + k2[i] * sig(s, r[i]));
  }
}

}  // namespace

void law_torque(Law law, const Dynamics &dyn, Data &data, const Gains &g,
                const Vec &z, const Vec &q, const Vec &v, const Vec &q_d,
                const Vec &v_d, const Vec &a_d, Work &w, Vec &tau) {
  dyn.error(q, q_d, w.e);
  w.de = v - v_d;
  switch (law) {
    case Law::FIDC:
      fidc(g, w.e, w.de, a_d, w.a);
      break;
    case Law::IDC:
      idc(g, w.e, w.de, a_d, w.a);
      break;
    case Law::CTSM:
      ctsm(g, w.e, w.de, a_d, w.a);
      break;
    case Law::PID: {
      // The computed-torque PID (PID.torques): IDC's acceleration minus
      // Ki z. Gains: Kp, Ki, Kd.
      const auto Kp = g(0), Ki = g(1), Kd = g(2);
      for (int i = 0; i < w.a.size(); ++i)
        w.a[i] = (a_d[i] - Kp[i] * w.e[i] - Kd[i] * w.de[i]) - Ki[i] * z[i];
      break;
    }
    case Law::CFPD: {
      // CFPD+, Eq. (19): rnea(q, 0, q̈_d) + C(q, q̇) q̇_d + D q̇_d
      // - Kp Sig(e)^a1 - Kd Sig(ė)^a2 (CFPDPlus.torques).
      // Gains: Kp, Kd, a1, a2.
      dyn.inverse(data, q, w.zero, a_d, tau);
      pinocchio::computeCoriolisMatrix(*dyn.model, data, q, v);
      tau.noalias() += data.C * v_d;
      tau += (dyn.damping.array() * v_d.array()).matrix();
      const auto Kp = g(0), Kd = g(1), a1 = g(2), a2 = g(3);
      for (int i = 0; i < tau.size(); ++i)
        tau[i] = tau[i] - Kp[i] * sig(w.e[i], a1[i]) -
                 Kd[i] * sig(w.de[i], a2[i]);
      return;
    }
  }
  dyn.inverse(data, q, v, w.a, tau);
}

}  // namespace ftc
