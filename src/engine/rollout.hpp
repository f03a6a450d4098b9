// The sampled-data loop of finite_time_ctrl._loop.run_loop, in C++.
//
// At each control instant t_k a member's sensors measure its state, its
// estimator (if any: the identity is skipped) turns the measurement and
// the law's torque of the previous instant into the law's state, its
// law computes the torque from that and the reference, its actuators pass
// it on, clipped to its effort limits if it saturates; the
// torque plus the member's disturbances is held over [t_k, t_k+1) while
// the plant takes `substeps` steps (finite_time_ctrl.integrators' RK4,
// Midpoint or SemiImplicitEuler, or the exponential RK4 of stiff
// dissipation). A member whose state leaves STATE_BOUND (or stops being
// finite) stops there. Every member runs on its own: a batch is split
// across threads, each with its own pinocchio::Data.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "member.hpp"

namespace ftc {

// A strided view of a (rows, members, size) float64 array.
struct Block {
  double *p = nullptr;
  int64_t s0 = 0, s1 = 0;  // strides of rows and members, in elements
  double *at(int64_t row, int64_t member) const {
    return p + row * s0 + member * s1;
  }
};

// A chunk's draws of one group's stage: (k1 - k0, members of the group,
// width), C-contiguous.
struct Feed {
  const double *p = nullptr;
  int64_t members = 0, width = 0;
};

// One chunk of control instants k0 <= k < k1: the members' states
// (advanced in place), the reference, the draws and the record.
struct Chunk {
  // Where each member is: (N, nq), (N, nv).
  double *q, *v;
  // The reference of instants k0 <= k < k1, (k1 - k0, N or 1, .).
  Block ref_q, ref_v, ref_a;
  std::vector<Feed> feeds;
  int64_t k0, k1, n_steps;
  double state_bound;
  // The record: rows of instants 0, K, 2K, ... and n_steps.
  int64_t record_every;
  Block Q, V, TAU, RQ, RV, RA;
  uint8_t *SAT;  // (R, N, nv) or nullptr
  int64_t sat_s0, sat_s1;
  // Per member (N,): alive flag, rows stored, last instant, why it failed
  // (1 diverged, 2 mass matrix not positive definite), and the state it
  // failed with, (N, nq) and (N, nv).
  uint8_t *alive;
  int64_t *n_done, *last_step;
  int8_t *fail_code;
  double *fail_q, *fail_v;
};

// A rollout's members on one plant, at one period, laws on one robot.
class Batch {
 public:
  // std::invalid_argument names a stage or parameter the engine lacks.
  Batch(const Dynamics &law_dyn, const PlantSpec &plant, double dt,
        const std::vector<MemberSpec> &specs);

  // Run every member through the chunk on n_threads threads (the caller
  // holds no GIL).
  void run(const Chunk &c, int n_threads);

  int64_t size() const { return static_cast<int64_t>(members_.size()); }
  const Dynamics &law_dynamics() const { return *law_dyn_; }
  const PlantSpec &plant() const { return plant_; }

 private:
  void run_members(const Chunk &c, int64_t i0, int64_t i1);

  const Dynamics *law_dyn_;
  PlantSpec plant_;
  double dt_;
  std::vector<Member> members_;
};

}  // namespace ftc
