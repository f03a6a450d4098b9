// The sensor twins (finite_time_ctrl.sensors), each the same equation as
// its Python class. Configurations move on the joints' manifold through
// the law's Dynamics (move: Robot.integrate, error: Robot.difference).
#include <cmath>

#include <pinocchio/algorithm/joint-configuration.hpp>

#include "stages.hpp"

namespace ftc {

namespace {

// Quantization: theta = q - neutral on the manifold, q_m = neutral (+)
// s round(theta / s) (numpy.round: halves to even, as nearbyint).
class Quantization final : public SensorTwin {
 public:
  Quantization(const Parameters &p, const Dynamics &dyn, double)
      : step_(p.joint("step", dyn.nv())),
        zero_(pinocchio::neutral(*dyn.model)),
        theta_(dyn.nv()),
        qm_(dyn.nq()) {}

  void measure(const Dynamics &dyn, const Clock &, Measured &y) override {
    dyn.error(y.q, zero_, theta_);
    for (int j = 0; j < theta_.size(); ++j)
      theta_[j] = step_[j] * std::nearbyint(theta_[j] / step_[j]);
    dyn.move(zero_, theta_, qm_);
    y.q.swap(qm_);
  }

 private:
  Vec step_, zero_, theta_, qm_;
};

// Noise: q_m = q (+) sigma_q n_q, v_m = v + sigma_v n_v; the standard
// normals n are Noise.draws', nv for q then nv for v per instant.
class Noise final : public SensorTwin {
 public:
  Noise(const Parameters &p, const Dynamics &dyn, double)
      : q_noise_(p.joint("q_noise", dyn.nv())),
        v_noise_(p.joint("v_noise", dyn.nv())),
        dq_(dyn.nv()),
        qm_(dyn.nq()) {}

  void bind(const Draws &draws) override { draws_ = draws; }

  void measure(const Dynamics &dyn, const Clock &clock, Measured &y) override {
    const int nv = static_cast<int>(dq_.size());
    const double *z = draws_.at(clock.row);
    for (int j = 0; j < nv; ++j) dq_[j] = q_noise_[j] * z[j];
    dyn.move(y.q, dq_, qm_);
    y.q.swap(qm_);
    if (y.has_v)
      for (int j = 0; j < nv; ++j) y.v[j] = y.v[j] + v_noise_[j] * z[nv + j];
  }

 private:
  Vec q_noise_, v_noise_, dq_, qm_;
  Draws draws_;
};

// Offset: q_m = q (+) delta.
class Offset final : public SensorTwin {
 public:
  Offset(const Parameters &p, const Dynamics &dyn, double)
      : offset_(p.joint("offset", dyn.nv())), qm_(dyn.nq()) {}

  void measure(const Dynamics &dyn, const Clock &, Measured &y) override {
    dyn.move(y.q, offset_, qm_);
    y.q.swap(qm_);
  }

 private:
  Vec offset_, qm_;
};

// PositionsOnly: the velocity is dropped.
class PositionsOnly final : public SensorTwin {
 public:
  PositionsOnly(const Parameters &, const Dynamics &, double) {}
  void measure(const Dynamics &, const Clock &, Measured &y) override {
    y.has_v = false;
  }
};

// VelocityFromPositions: v_m,k = alpha v_m,k-1 + (1 - alpha)
// (q_k (-) q_k-1) / T, alpha = exp(-2 pi f_c T); at k = 0 the filter
// starts from the velocity received (zero if none).
class VelocityFromPositions final : public SensorTwin {
 public:
  VelocityFromPositions(const Parameters &p, const Dynamics &dyn, double dt)
      : alpha_(std::exp(-2.0 * M_PI * p.scalar("cutoff") * dt)),
        q_prev_(dyn.nq()),
        v_prev_(dyn.nv()),
        raw_(dyn.nv()) {}

  void measure(const Dynamics &dyn, const Clock &clock, Measured &y) override {
    if (!started_) {
      if (!y.has_v) y.v.setZero();
      started_ = true;
    } else {
      dyn.error(y.q, q_prev_, raw_);  // difference(q_prev, q)
      for (int j = 0; j < raw_.size(); ++j)
        y.v[j] = alpha_ * v_prev_[j] + (1.0 - alpha_) * (raw_[j] / clock.dt);
    }
    y.has_v = true;
    q_prev_ = y.q;
    v_prev_ = y.v;
  }

 private:
  double alpha_;
  bool started_ = false;
  Vec q_prev_, v_prev_, raw_;
};

// MeasurementDelay: the measurement of d instants ago, the first one held
// over the first d instants (finite_time_ctrl._delay_line.delayed), kept
// in a ring of d measurements.
class MeasurementDelay final : public SensorTwin {
 public:
  MeasurementDelay(const Parameters &p, const Dynamics &, double)
      : ring_(static_cast<size_t>(p.scalar("periods"))) {}

  void measure(const Dynamics &, const Clock &, Measured &y) override {
    if (count_ < ring_.size()) {
      ring_[count_++] = y;
      y = ring_[0];
      return;
    }
    out_ = ring_[head_];
    ring_[head_] = y;
    head_ = (head_ + 1) % ring_.size();
    y = out_;
  }

 private:
  std::vector<Measured> ring_;
  size_t count_ = 0, head_ = 0;
  Measured out_;
};

template <class Twin>
std::unique_ptr<SensorTwin> make(const Parameters &p, const Dynamics &dyn,
                                 double dt) {
  return std::make_unique<Twin>(p, dyn, dt);
}

}  // namespace

const std::vector<StageEntry<SensorTwin>> &sensors() {
  static const std::vector<StageEntry<SensorTwin>> table = {
      {"quantization", {{"step", Kind::Joint}}, 0, make<Quantization>},
      {"noise",
       {{"q_noise", Kind::Joint}, {"v_noise", Kind::Joint}},
       2,
       make<Noise>},
      {"offset", {{"offset", Kind::Joint}}, 0, make<Offset>},
      {"positions_only", {}, 0, make<PositionsOnly>},
      {"velocity_from_positions",
       {{"cutoff", Kind::Scalar}},
       0,
       make<VelocityFromPositions>},
      {"measurement_delay",
       {{"periods", Kind::Scalar}},
       0,
       make<MeasurementDelay>},
  };
  return table;
}

}  // namespace ftc
