#include "laws.hpp"

#include <pinocchio/algorithm/rnea.hpp>
#include <stdexcept>

namespace ftc {

namespace {

// FIDC, Eq. (7): q̈_d - Kp Sig(e)^a1 - Kd Sig(ė)^a2 (FIDC.acceleration).
void fidc(const Gains &g, const Vec &e, const Vec &de, const Vec &a_d,
          Vec &a) {
  const auto Kp = g(0), Kd = g(1), a1 = g(2), a2 = g(3);
  for (int i = 0; i < a.size(); ++i)
    a[i] = a_d[i] - Kp[i] * sig(e[i], a1[i]) - Kd[i] * sig(de[i], a2[i]);
}

// IDC, Eq. (17): q̈_d - Kp e - Kd ė (IDC.acceleration).
void idc(const Gains &g, const Vec &e, const Vec &de, const Vec &a_d,
         Vec &a) {
  const auto Kp = g(0), Kd = g(1);
  for (int i = 0; i < a.size(); ++i)
    a[i] = a_d[i] - Kp[i] * e[i] - Kd[i] * de[i];
}

// CTSM, Eq. (18): s = e + beta Sig(ė)^gamma,
// q̈_d - [Sig(ė)^(2-gamma) / (beta gamma) + k1 s + k2 Sig(s)^r]
// (CTSM.acceleration).
void ctsm(const Gains &g, const Vec &e, const Vec &de, const Vec &a_d,
          Vec &a) {
  const auto beta = g(0), gamma = g(1), k1 = g(2), k2 = g(3), r = g(4);
  for (int i = 0; i < a.size(); ++i) {
    const double s = e[i] + beta[i] * sig(de[i], gamma[i]);
    a[i] = a_d[i] - (sig(de[i], 2.0 - gamma[i]) / (beta[i] * gamma[i]) +
                     k1[i] * s + k2[i] * sig(s, r[i]));
  }
}

// The computed-torque PID (PID.acceleration): IDC's acceleration minus
// Ki z, z the integral of the error.
void pid(const Gains &g, const Vec &z, const Vec &e, const Vec &de,
         const Vec &a_d, Vec &a) {
  const auto Kp = g(0), Ki = g(1), Kd = g(2);
  for (int i = 0; i < a.size(); ++i)
    a[i] = (a_d[i] - Kp[i] * e[i] - Kd[i] * de[i]) - Ki[i] * z[i];
}

using Acceleration = void (*)(const Gains &, const Vec &, const Vec &,
                              const Vec &, Vec &);

// InverseDynamicsController.batch_torques: rnea(q, v, u) + D v with the
// commanded acceleration u of the law F.
template <Acceleration F>
void computed_torque(const Dynamics &dyn, Data &data, const Gains &g,
                     const Vec &, const Vec &q, const Vec &v, const Vec &q_d,
                     const Vec &v_d, const Vec &a_d, Work &w, Vec &tau) {
  dyn.error(q, q_d, w.e);
  w.de = v - v_d;
  F(g, w.e, w.de, a_d, w.a);
  dyn.inverse(data, q, v, w.a, tau);
}

void pid_torque(const Dynamics &dyn, Data &data, const Gains &g,
                const Vec &z, const Vec &q, const Vec &v, const Vec &q_d,
                const Vec &v_d, const Vec &a_d, Work &w, Vec &tau) {
  dyn.error(q, q_d, w.e);
  w.de = v - v_d;
  pid(g, z, w.e, w.de, a_d, w.a);
  dyn.inverse(data, q, v, w.a, tau);
}

// PID.update_state: z + dt e(t_k), the rectangle rule over the period.
void integrate_error(const Gains &, const Work &w, double dt, Vec &z) {
  z += dt * w.e;
}

// CFPD+, Eq. (19): rnea(q, 0, q̈_d) + C(q, q̇) q̇_d + D q̇_d
// - Kp Sig(e)^a1 - Kd Sig(ė)^a2 (CFPDPlus.batch_torques).
void cfpd(const Dynamics &dyn, Data &data, const Gains &g, const Vec &,
          const Vec &q, const Vec &v, const Vec &q_d, const Vec &v_d,
          const Vec &a_d, Work &w, Vec &tau) {
  dyn.error(q, q_d, w.e);
  w.de = v - v_d;
  dyn.inverse(data, q, w.zero, a_d, tau);
  pinocchio::computeCoriolisMatrix(*dyn.model, data, q, v);
  tau.noalias() += data.C * v_d;
  tau += (dyn.damping.array() * v_d.array()).matrix();
  const auto Kp = g(0), Kd = g(1), a1 = g(2), a2 = g(3);
  for (int i = 0; i < tau.size(); ++i)
    tau[i] = tau[i] - Kp[i] * sig(w.e[i], a1[i]) - Kd[i] * sig(w.de[i], a2[i]);
}

}  // namespace

const std::vector<LawEntry> &laws() {
  static const std::vector<LawEntry> table = {
      {"fidc", {"Kp", "Kd", "a1", "a2"}, computed_torque<fidc>, nullptr},
      {"idc", {"Kp", "Kd"}, computed_torque<idc>, nullptr},
      {"ctsm", {"beta", "gamma", "k1", "k2", "r"}, computed_torque<ctsm>,
       nullptr},
      {"cfpd", {"Kp", "Kd", "a1", "a2"}, cfpd, nullptr},
      {"pid", {"Kp", "Ki", "Kd"}, pid_torque, integrate_error},
  };
  return table;
}

const LawEntry &law_named(const std::string &name) {
  std::string known;
  for (const auto &entry : laws()) {
    if (entry.name == name) return entry;
    known += (known.empty() ? "" : ", ") + entry.name;
  }
  throw std::invalid_argument("the engine has no law named '" + name +
                              "'; it has " + known);
}

}  // namespace ftc
