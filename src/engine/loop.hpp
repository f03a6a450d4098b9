// One member stepped one control instant at a time: the engine's side of
// finite_time_ctrl.ControlLoop and of the C++ library's ftc::ControlLoop
// (include/finite_time_ctrl/control_loop.hpp), for a user's own loop.
//
// It holds the member's twins (member.hpp, the ones a rollout runs), a
// pinocchio::Data and every buffer an instant needs, sized once: a step
// allocates nothing. The instant of a call at time t is k = round(t / dt)
// (halves to even, as Python's round), at t_k = k dt, which every stage
// sees; it must come after the last call's. The reference is given per
// instant, or read from a table of instants the caller fills
// (set_reference), which is how Python samples its trajectory a chunk at
// a time, as the rollout does.
#pragma once

#include <cstdint>
#include <vector>

#include "member.hpp"

namespace ftc {

// Why a step was refused (nothing is changed then), or None: done.
enum class Refused : int {
  None = 0,
  Q = 1,              // q is not finite
  V = 2,              // v is not finite
  TimeNotFinite = 5,  // t is not finite
  TimeNotAfter = 6,   // t's instant is not after the last call's
  NoReference = 7,    // the table has no row for t's instant
  NoDraws = 8,        // the stages' draws are used up
};

class Loop {
 public:
  // std::invalid_argument names a stage or parameter the engine lacks.
  Loop(const Dynamics &law_dyn, const MemberSpec &spec, double dt);

  // The instant of time t [s].
  int64_t instant(double t) const;

  // One instant at time t, the reference q_d (nq,), v_d, a_d (nv,): the
  // torque into tau (nv,) and, if sat is not null, which entries the
  // final saturation clipped (nv,). v may be null: the sensors make their
  // own velocity (the caller has checked that they do).
  Refused step(double t, const double *q, const double *v, const double *q_d,
               const double *v_d, const double *a_d, double *tau,
               uint8_t *sat);
  // The same with the reference of the table.
  Refused step(double t, const double *q, const double *v, double *tau,
               uint8_t *sat);

  // The reference table: `rows` instants from k0 of q_d (rows, nq), v_d
  // and a_d (rows, nv), C-contiguous, copied.
  void set_reference(const double *q_d, const double *v_d, const double *a_d,
                     int64_t rows, int64_t k0);

  // The draws of the sensors that read them (feed f of the description):
  // `rows` instants of `width` numbers, C-contiguous, not copied (kept
  // alive by the caller until the next bind); the next call reads row 0.
  void bind(int feed, const double *p, int64_t width, int64_t rows);

  // Every stage back to its initial state (the twins are built again);
  // the next step may have any t, and the draws must be bound again.
  void reset();

  int nq() const { return law_dyn_->nq(); }
  int nv() const { return law_dyn_->nv(); }
  double dt() const { return dt_; }
  bool saturates() const { return member_.saturates; }
  bool draws() const { return draws_; }
  bool started() const { return started_; }
  // The last instant stepped (if started).
  int64_t last() const { return last_; }
  // Instants skipped: calls whose instant came more than one after the
  // last (the stages stepped once).
  int64_t missed() const { return missed_; }
  // The reference of the last instant.
  const Vec &q_d() const { return q_d_; }
  const Vec &v_d() const { return v_d_; }
  const Vec &a_d() const { return a_d_; }

 private:
  Refused run(double t, const double *q, const double *v, const double *q_d,
              const double *v_d, const double *a_d, double *tau,
              uint8_t *sat);

  const Dynamics *law_dyn_;
  MemberSpec spec_;
  double dt_;
  Member member_;
  bool draws_ = false;  // whether a stage reads draws
  Data data_;
  Measured y_;
  Vec q_, v_, q_d_, v_d_, a_d_, tau_;
  std::vector<uint8_t> sat_;
  std::vector<double> ref_q_, ref_v_, ref_a_;
  int64_t rows_ = 0, k0_ = 0;
  int64_t draw_rows_ = 0, calls_ = 0;
  bool started_ = false;
  int64_t last_ = 0, missed_ = 0;
};

}  // namespace ftc
