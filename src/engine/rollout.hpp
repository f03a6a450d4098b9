// The sampled-data loop of finite_time_ctrl._loop.run_loop, in C++.
//
// At each control instant t_k the law reads the member's state and
// reference; its torque, clipped to the effort limits if asked, is held
// over [t_k, t_k+1) while the plant takes `substeps` steps of its
// integrator (finite_time_ctrl.integrators: RK4, Midpoint or
// SemiImplicitEuler). A member whose state leaves
// STATE_BOUND (or stops being finite) stops there. Every member runs on
// its own: a batch is split across threads, each with its own
// pinocchio::Data.
#pragma once

#include <cstdint>
#include <vector>

#include "integrator.hpp"
#include "laws.hpp"

namespace ftc {

// The laws of a batch: each member's table entry and its gains, read by
// the names the entry lists.
struct Members {
  std::vector<const LawEntry *> entry;  // (N,)
  std::vector<double> gains;            // every member's gains, packed
  std::vector<size_t> offset;           // where member i's gains start
};

// A strided view of a (rows, members, size) float64 array.
struct Block {
  double *p = nullptr;
  int64_t s0 = 0, s1 = 0;  // strides of rows and members, in elements
  double *at(int64_t row, int64_t member) const {
    return p + row * s0 + member * s1;
  }
};

struct Rollout {
  // What is simulated.
  const Dynamics *law_dyn;    // the controller's model
  const Dynamics *plant_dyn;  // the plant's
  const Members *members;     // each member's law and gains
  // Where each member is, advanced in place: (N, nq), (N, nv), (N, nv).
  double *q, *v, *z;
  // The reference of instants k0 <= k < k1, (k1 - k0, N or 1, .).
  Block ref_q, ref_v, ref_a;
  int64_t k0, k1, n_steps;
  double dt;
  int substeps;
  Method method;
  const double *limit;  // (nv,) or nullptr: no saturation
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

// Run members [i0, i1) from k0 to k1 (or their failure).
void run_members(const Rollout &r, int64_t i0, int64_t i1);

// Run every member on n_threads threads (the caller holds no GIL).
void run(const Rollout &r, int64_t n_members, int n_threads);

}  // namespace ftc
