// The twins of the loop's stages other than the law: sensors, estimators,
// actuators, disturbances (finite_time_ctrl.sensors, .estimators,
// .actuators, .disturbances).
//
// Each twin is the same equation as its Python class, which stays the
// readable reference; tests/unit/engine/test_stage_agreement.py runs both.
// A twin is one member's stage with its own state (a delay line, the
// previous torque), built once per rollout from the parameters its
// table entry names. Chains (SensorChain, ActuatorChain, DisturbanceSum)
// are opened by finite_time_ctrl._compiled_loop: a member holds the list
// of its stages in the order they run. Adding a stage is one class and
// one entry of its kind's table.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "dynamics.hpp"
#include "parameters.hpp"

namespace ftc {

// The clock the loop gives every stage: t_k = k dt, and the row of the
// instant in the current chunk (what a stage reads its draws at).
struct Clock {
  double t, dt;
  int64_t row;
};

// What the sensors pass on: configurations, and velocities unless a
// stage dropped them (Measurement.v is None).
struct Measured {
  Vec q, v;
  bool has_v = true;
};

// Random numbers a stage reads per instant, drawn in Python a chunk at a
// time by the stage's own `draws` (finite_time_ctrl.sensors.Noise), so
// that both paths see the same samples: `width` values of this member
// for the chunk's instant `row` start at p + row * stride.
struct Draws {
  const double *p = nullptr;
  int64_t stride = 0;
  const double *at(int64_t row) const { return p + row * stride; }
};

class SensorTwin {
 public:
  virtual ~SensorTwin() = default;
  // Sensor.measure for one member, in place.
  virtual void measure(const Dynamics &dyn, const Clock &clock,
                       Measured &y) = 0;
  // Where this chunk's draws are (stages that read draws only).
  virtual void bind(const Draws &) {}
};

// What an estimator gives the law (finite_time_ctrl.estimators.Estimate):
// the estimated state, and a lumped acceleration disturbance w [rad/s^2]
// where has_w (None in Python otherwise).
struct Estimated {
  Vec q, v, w;
  bool has_w = false;
};

class EstimatorTwin {
 public:
  virtual ~EstimatorTwin() = default;
  // Estimator.estimate for one member: the estimate from this instant's
  // measurement and the law's torque over the previous period (command,
  // nullptr at the first instant: PipelineState.command), on the law's
  // dynamics with the law's Data. The estimate is the twin's own, valid
  // until its next call.
  virtual const Estimated &estimate(const Dynamics &dyn, Data &data,
                                    const Clock &clock, const Measured &y,
                                    const Vec *command) = 0;
};

class ActuatorTwin {
 public:
  virtual ~ActuatorTwin() = default;
  // Actuator.apply for one member, in place.
  virtual void apply(const Clock &clock, Vec &tau) = 0;
};

class DisturbanceTwin {
 public:
  virtual ~DisturbanceTwin() = default;
  // Disturbance.torque for one member, added to d.
  virtual void add(const Clock &clock, Vec &d) = 0;
};

// One entry of a kind's table: what Python reads (the name, the
// parameters by name and kind, the draws per velocity and instant) and
// how a member's twin is built.
template <class Twin>
struct StageEntry {
  std::string name;  // the Python class's engine_name
  std::vector<ParameterSpec> params;
  int draws_per_joint = 0;  // random numbers per velocity and instant
  std::unique_ptr<Twin> (*make)(const Parameters &p, const Dynamics &dyn,
                                double dt);
};

const std::vector<StageEntry<SensorTwin>> &sensors();
const std::vector<StageEntry<EstimatorTwin>> &estimators();
const std::vector<StageEntry<ActuatorTwin>> &actuators();
const std::vector<StageEntry<DisturbanceTwin>> &disturbances();

// The entry named `name` of `table`; std::invalid_argument names the kind
// and the known entries if there is none.
template <class Entry>
const Entry &entry_named(const std::vector<Entry> &table,
                         const std::string &kind, const std::string &name) {
  std::string known;
  for (const auto &entry : table) {
    if (entry.name == name) return entry;
    known += (known.empty() ? "" : ", ") + entry.name;
  }
  throw std::invalid_argument("the engine has no " + kind + " named '" +
                              name + "'; it has " + known);
}

// x clipped to [lo, hi] as numpy.clip does (NaN propagates; x is kept
// where it equals a bound, its sign of zero included).
inline double clip(double x, double lo, double hi) {
  const double up = (x < lo) ? lo : x;
  return (up > hi) ? hi : up;
}

// numpy.minimum(numpy.maximum(x, lo), hi): Saturation.apply (NaN
// propagates; where x equals a bound, the bound is kept).
inline double saturate(double x, double lo, double hi) {
  const double up = (x > lo || x != x) ? x : lo;
  return (up < hi || up != up) ? up : hi;
}

}  // namespace ftc
