// The fixed-step integrators of finite_time_ctrl.integrators, held torque:
// each step is the twin of its Python class's step(); and the exponential
// RK4 step a PinocchioPlant takes where its dissipation is stiff
// (finite_time_ctrl.plants._exponential, exponential.hpp).
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "dynamics.hpp"
#include "exponential.hpp"

namespace ftc {

enum class Method { RK4, Midpoint, SemiImplicitEuler, ExponentialRK4 };

// Every step the engine has, by name: an integrator's by the name of its
// Python class (Integrator.name), the exponential one by
// plants._exponential.NAME. The one table both sides read.
inline const std::vector<std::pair<std::string, Method>> &integrators() {
  static const std::vector<std::pair<std::string, Method>> table = {
      {"rk4", Method::RK4},
      {"midpoint", Method::Midpoint},
      {"euler", Method::SemiImplicitEuler},
      {"exponential_rk4", Method::ExponentialRK4},
  };
  return table;
}

// The integrator named `name`; std::invalid_argument if there is none.
inline Method method_named(const std::string &name) {
  std::string known;
  for (const auto &entry : integrators()) {
    if (entry.first == name) return entry.second;
    known += (known.empty() ? "" : ", ") + entry.first;
  }
  throw std::invalid_argument("the engine has no integrator named '" + name +
                              "'; it has " + known);
}

struct Integrator {
  Method method;
  Vec a1, a2, a3, a4, v2, v3, v4, qs, dv, t;

  std::unique_ptr<ExponentialRK4> exponential;

  Integrator(Method method_, int nq, int nv)
      : method(method_), a1(nv), a2(nv), a3(nv), a4(nv), v2(nv), v3(nv),
        v4(nv), qs(nq), dv(nv), t(nv) {
    if (method == Method::ExponentialRK4)
      exponential = std::make_unique<ExponentialRK4>(nq, nv);
  }

  // One step h [s] in place; false if a forward dynamics found a mass
  // matrix that is not positive definite.
  bool step(const Dynamics &dyn, Data &data, Vec &q, Vec &v, const Vec &tau,
            double h) {
    switch (method) {
      case Method::Midpoint:
        return midpoint(dyn, data, q, v, tau, h);
      case Method::SemiImplicitEuler:
        return euler(dyn, data, q, v, tau, h);
      case Method::ExponentialRK4:
        return exponential->step(dyn, data, q, v, tau, h);
      case Method::RK4:
        break;
    }
    return rk4(dyn, data, q, v, tau, h);
  }

  // Midpoint.step: v_mid = v + h/2 a(q, v), then the full step from the
  // midpoint's acceleration.
  bool midpoint(const Dynamics &dyn, Data &data, Vec &q, Vec &v,
                const Vec &tau, double h) {
    const double hh = 0.5 * h;
    bool ok = dyn.forward(data, q, v, tau, t, a1);
    v2 = v + hh * a1;
    dv = hh * v;
    dyn.move(q, dv, qs);
    ok &= dyn.forward(data, qs, v2, tau, t, a2);
    dv = h * v2;
    dyn.move(q, dv, qs);
    q = qs;
    v = v + h * a2;
    return ok;
  }

  // SemiImplicitEuler.step: the velocity first, then the position.
  bool euler(const Dynamics &dyn, Data &data, Vec &q, Vec &v, const Vec &tau,
             double h) {
    const bool ok = dyn.forward(data, q, v, tau, t, a1);
    v = v + h * a1;
    dv = h * v;
    dyn.move(q, dv, qs);
    q = qs;
    return ok;
  }

  // RK4.step: the classical tableau, each stage's configuration moved
  // from the start of the step.
  bool rk4(const Dynamics &dyn, Data &data, Vec &q, Vec &v, const Vec &tau,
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
