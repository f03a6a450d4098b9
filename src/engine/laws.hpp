// The built-in control laws, the twins of finite_time_ctrl.controllers.
//
// Each law is the same equation as its Python class, which stays the
// readable reference; tests/unit/engine/test_agreement.py runs both and
// holds them to the agreement contract of docs/performance.md. The engine
// knows a law by the name its Python class declares (engine_name) and
// reads its gains by name: the table below is the one definition of both
// (laws()). A member's law is a twin object holding its gains and its
// state (PID's integral, a sampled-data law's history), built once per
// rollout. Adding a law is one class and one entry of that table.
#pragma once

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "dynamics.hpp"
#include "integrator.hpp"
#include "parameters.hpp"

namespace ftc {

// Sig(x)^a of Eq. (6): |x|^a sgn(x), with sgn(0) = 0 (numpy.copysign).
// NumPy computes |x| ** 0.5 as a square root, so does this.
inline double sig(double x, double a) {
  const double m = std::abs(x);
  return std::copysign(a == 0.5 ? std::sqrt(m) : std::pow(m, a), x);
}

// What a law reads at one instant: the estimated state, the reference,
// the clock, and the estimated lumped acceleration disturbance w (nv,)
// [rad/s^2] of an estimator that has one, or nullptr (Controller rule 5).
struct LawInput {
  const Vec &q, &v, &q_d, &v_d, &a_d;
  double t, dt;
  const Vec *w = nullptr;
};

// u - w: the commanded acceleration cancels an estimated disturbance
// (InverseDynamicsController.batch_torques), in place; u itself without.
inline void cancel_disturbance(const LawInput &in, Vec &u) {
  if (in.w) u -= *in.w;
}

// One member's law.
class LawTwin {
 public:
  virtual ~LawTwin() = default;
  // Controller.batch_torques for one member: tau at its state.
  virtual void torque(Data &data, const LawInput &in, Vec &tau) = 0;
  // Controller.update_state, called after the torque of the same instant.
  virtual void update(const LawInput &) {}
  // The integral of a law whose state is one (PID's z, (nv,)), or nullptr:
  // what Controller.torque's one-state call passes in.
  virtual Vec *integral() { return nullptr; }
};

// A computed-torque law's commanded acceleration u(e, de, a_d), with its
// gains (InverseDynamicsController.acceleration): what a wrapper and a
// sampled-data law build on.
class Acceleration {
 public:
  virtual ~Acceleration() = default;
  virtual void operator()(const Vec &e, const Vec &de, const Vec &a_d,
                          Vec &a) const = 0;
};

// How a plant steps a period: the twin of a PinocchioPlant at the period
// the loop runs at (its dynamics, its step by name, its substeps).
struct PlantSpec {
  const Dynamics *dyn = nullptr;
  Method method = Method::RK4;
  int substeps = 1;
};

// A law and its parameters, as Python described it.
struct LawSpec {
  std::string name;
  Parameters params;
};

struct LawEntry {
  std::string name;  // the Python class's engine_name
  std::vector<ParameterSpec> params;
  // Whether Controller.torque may call it for one state with no period
  // and at most an integral for state (the single-state fast path).
  bool one_state;
  // Builds one member's law on the law's dynamics at period dt.
  std::unique_ptr<LawTwin> (*make)(const LawSpec &, const Dynamics &,
                                   double dt);
  // Builds its commanded acceleration, for a computed-torque law whose
  // torque is InverseDynamicsController's; nullptr for the others.
  std::unique_ptr<Acceleration> (*acceleration)(const Parameters &, int nv);
};

// Every law the engine has.
const std::vector<LawEntry> &laws();

// The entry named `name`; std::invalid_argument (naming the known ones)
// if there is none.
const LawEntry &law_named(const std::string &name);

// One member's law from its description (parameters checked against the
// entry): std::invalid_argument names what is missing or misshapen.
std::unique_ptr<LawTwin> make_law(const LawSpec &spec, const Dynamics &dyn,
                                  double dt);

// The acceleration of a computed-torque law's description;
// std::invalid_argument if the law is not one.
std::unique_ptr<Acceleration> make_acceleration(const LawSpec &spec, int nv);

// The laws beyond the paper's that build on a computed-torque law
// (sampled.cpp): their entries of laws().
LawEntry sampled_damping_entry();
LawEntry sampled_fidc_entry();
LawEntry implicit_ctsm_entry();

// The computed-torque laws' accelerations (laws.cpp), for sampled.cpp.
std::unique_ptr<Acceleration> fidc_acceleration(const Parameters &, int nv);
std::unique_ptr<Acceleration> ctsm_acceleration(const Parameters &, int nv);
std::unique_ptr<Acceleration> ofidc_acceleration(const Parameters &, int nv);

}  // namespace ftc
