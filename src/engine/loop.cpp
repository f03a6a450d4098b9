#include "loop.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ftc {

namespace {

bool finite(const double *x, int n) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(x[i])) return false;
  return true;
}

}  // namespace

Loop::Loop(const Dynamics &law_dyn, const MemberSpec &spec, double dt)
    : law_dyn_(&law_dyn),
      spec_(spec),
      dt_(dt),
      member_(make_member(spec, law_dyn, dt)),
      data_(*law_dyn.model) {
  if (!spec.disturbances.empty())
    throw std::invalid_argument(
        "a control loop has no disturbances: they act in the plant");
  for (const auto &s : spec.sensors) draws_ |= s.feed >= 0;
  const int nq = law_dyn.nq(), nv = law_dyn.nv();
  for (Vec *x : {&q_, &q_d_, &y_.q}) x->setZero(nq);
  for (Vec *x : {&v_, &v_d_, &a_d_, &tau_, &y_.v}) x->setZero(nv);
  sat_.assign(nv, 0);
}

int64_t Loop::instant(double t) const {
  // nearbyint rounds halves to even in the default rounding mode, as
  // Python's round() does.
  return static_cast<int64_t>(std::nearbyint(t / dt_));
}

Refused Loop::step(double t, const double *q, const double *v,
                   const double *q_d, const double *v_d, const double *a_d,
                   double *tau, uint8_t *sat) {
  return run(t, q, v, q_d, v_d, a_d, tau, sat);
}

Refused Loop::step(double t, const double *q, const double *v, double *tau,
                   uint8_t *sat) {
  return run(t, q, v, nullptr, nullptr, nullptr, tau, sat);
}

Refused Loop::run(double t, const double *q, const double *v,
                  const double *q_d, const double *v_d, const double *a_d,
                  double *tau, uint8_t *sat) {
  // Every check first: a refused step changes nothing.
  const int nq_ = nq(), nv_ = nv();
  if (!std::isfinite(t)) return Refused::TimeNotFinite;
  const int64_t k = instant(t);
  if (started_ && k <= last_) return Refused::TimeNotAfter;
  const int64_t row = k - k0_;
  if (!q_d && (row < 0 || row >= rows_)) return Refused::NoReference;
  if (!finite(q, nq_)) return Refused::Q;
  if (v && !finite(v, nv_)) return Refused::V;
  if (draws_ && calls_ >= draw_rows_) return Refused::NoDraws;
  if (!q_d) {  // the table's row
    q_d = ref_q_.data() + row * nq_;
    v_d = ref_v_.data() + row * nv_;
    a_d = ref_a_.data() + row * nv_;
  }
  q_d_ = Eigen::Map<const Vec>(q_d, nq_);
  v_d_ = Eigen::Map<const Vec>(v_d, nv_);
  a_d_ = Eigen::Map<const Vec>(a_d, nv_);
  q_ = Eigen::Map<const Vec>(q, nq_);
  if (v) v_ = Eigen::Map<const Vec>(v, nv_);
  const Clock clock{static_cast<double>(k) * dt_, dt_, calls_};
  control(member_, *law_dyn_, data_, clock,
          {q_, v_, v != nullptr, q_d_, v_d_, a_d_}, true, y_, tau_, sat_);
  std::copy_n(tau_.data(), nv_, tau);
  if (sat) std::copy_n(sat_.data(), nv_, sat);
  if (started_) missed_ += k - last_ - 1;
  started_ = true;
  last_ = k;
  ++calls_;
  return Refused::None;
}

void Loop::set_reference(const double *q_d, const double *v_d,
                         const double *a_d, int64_t rows, int64_t k0) {
  const int64_t nq_ = nq(), nv_ = nv();
  ref_q_.assign(q_d, q_d + rows * nq_);
  ref_v_.assign(v_d, v_d + rows * nv_);
  ref_a_.assign(a_d, a_d + rows * nv_);
  rows_ = rows;
  k0_ = k0;
}

void Loop::bind(int feed, const double *p, int64_t width, int64_t rows) {
  for (size_t s = 0; s < member_.sensors.size(); ++s)
    if (member_.sensor_feed[s] == feed) member_.sensors[s]->bind({p, width});
  draw_rows_ = rows;
  calls_ = 0;
}

void Loop::reset() {
  member_ = make_member(spec_, *law_dyn_, dt_);
  std::fill(sat_.begin(), sat_.end(), 0);
  started_ = false;
  last_ = missed_ = 0;
  draw_rows_ = calls_ = 0;
}

}  // namespace ftc
