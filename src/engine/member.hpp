// One member of the loop: its law and stage twins, and one control
// instant of its pipeline (finite_time_ctrl.pipeline.Pipeline.control).
//
// The rollout (rollout.cpp) runs a member through chunks of instants
// against the plant; a ControlLoop (loop.cpp) steps it one instant at a
// time inside a user's own loop. Both build it with make_member and run
// its instant with control(): the one place the stages' order is written
// in C++.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "laws.hpp"
#include "stages.hpp"

namespace ftc {

// One stage of a member as Python described it: its twin by name, its
// parameters by name, and where its draws are (the index of the chunk's
// draws array of its group, and the member's row in it), or feed -1.
struct StageSpec {
  std::string name;
  Parameters params;
  int feed = -1;
  int64_t row = 0;
};

// One member as Python described it.
struct MemberSpec {
  LawSpec law;
  std::vector<StageSpec> sensors, actuators, disturbances;
  std::vector<double> limit;  // the final saturation's, or empty: none
  std::optional<StageSpec> estimator;  // none: the identity
};

// A member's twins and their state.
struct Member {
  std::unique_ptr<LawTwin> law;
  std::vector<std::unique_ptr<SensorTwin>> sensors;
  std::vector<int> sensor_feed;
  std::vector<int64_t> sensor_row;
  std::vector<std::unique_ptr<ActuatorTwin>> actuators;
  std::vector<std::unique_ptr<DisturbanceTwin>> disturbances;
  Vec limit;
  bool saturates = false;
  // The estimator (nullptr: the identity) and what it is told: the law's
  // torque of the last instant, before the actuators (PipelineState.
  // command), none before the first.
  std::unique_ptr<EstimatorTwin> estimator;
  Vec command;
  bool commanded = false;
};

// The twins of `spec` on the law's dynamics at period dt, each checked
// against its table entry: std::invalid_argument names a stage or a
// parameter the engine lacks or a misshapen limit.
Member make_member(const MemberSpec &spec, const Dynamics &law_dyn, double dt);

// What one control instant reads: the plant's state (v is read only if
// has_v; an encoder-only pipeline's sensors make their own) and the
// reference.
struct Instant {
  const Vec &q, &v;
  bool has_v;
  const Vec &q_d, &v_d, &a_d;
};

// Pipeline.control for one member at one instant: the sensors measure
// (into y), the estimator estimates the law's state from y and the law's
// torque of the last instant, the law computes the torque
// and, if `update`, advances its state with the same samples, the
// actuators pass it on and the final saturation clips it (sat[j] = 1
// where it did). Writes tau (nv,) and sat (nv,); allocates nothing once
// y, tau and sat have their sizes.
void control(Member &m, const Dynamics &law_dyn, Data &law_data,
             const Clock &clock, const Instant &in, bool update, Measured &y,
             Vec &tau, std::vector<uint8_t> &sat);

}  // namespace ftc
