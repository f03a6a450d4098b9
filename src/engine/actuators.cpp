// The actuator twins (finite_time_ctrl.actuators), each the same equation
// as its Python class.
#include "stages.hpp"

namespace ftc {

namespace {

// TorqueDelay: tau_k = tau_in of instant max(k - d, 0), kept in a ring of
// d torques (finite_time_ctrl._delay_line.delayed).
class TorqueDelay final : public ActuatorTwin {
 public:
  TorqueDelay(const Parameters &p, const Dynamics &dyn, double)
      : ring_(static_cast<size_t>(p.scalar("periods")), Vec(dyn.nv())),
        out_(dyn.nv()) {}

  void apply(const Clock &, Vec &tau) override {
    if (count_ < ring_.size()) {
      ring_[count_++] = tau;
      tau = ring_[0];
      return;
    }
    out_ = ring_[head_];
    ring_[head_] = tau;
    head_ = (head_ + 1) % ring_.size();
    tau = out_;
  }

 private:
  std::vector<Vec> ring_;
  size_t count_ = 0, head_ = 0;
  Vec out_;
};

// TorqueRateLimit: tau clipped to within r T of the torque put out at the
// previous instant (numpy.clip), none at k = 0.
class TorqueRateLimit final : public ActuatorTwin {
 public:
  TorqueRateLimit(const Parameters &p, const Dynamics &dyn, double)
      : rate_(p.joint("rate", dyn.nv())), last_(dyn.nv()) {}

  void apply(const Clock &clock, Vec &tau) override {
    if (started_) {
      for (int j = 0; j < tau.size(); ++j) {
        const double step = rate_[j] * clock.dt;
        tau[j] = clip(tau[j], last_[j] - step, last_[j] + step);
      }
    }
    started_ = true;
    last_ = tau;
  }

 private:
  Vec rate_, last_;
  bool started_ = false;
};

// Saturation: tau clipped to [-limit, limit]
// (numpy.minimum(numpy.maximum(tau, -limit), limit)).
class Saturation final : public ActuatorTwin {
 public:
  Saturation(const Parameters &p, const Dynamics &dyn, double)
      : limit_(p.joint("limit", dyn.nv())) {}

  void apply(const Clock &, Vec &tau) override {
    for (int j = 0; j < tau.size(); ++j)
      tau[j] = saturate(tau[j], -limit_[j], limit_[j]);
  }

 private:
  Vec limit_;
};

template <class Twin>
std::unique_ptr<ActuatorTwin> make(const Parameters &p, const Dynamics &dyn,
                                   double dt) {
  return std::make_unique<Twin>(p, dyn, dt);
}

}  // namespace

const std::vector<StageEntry<ActuatorTwin>> &actuators() {
  static const std::vector<StageEntry<ActuatorTwin>> table = {
      {"torque_delay", {{"periods", Kind::Scalar}}, 0, make<TorqueDelay>},
      {"torque_rate_limit", {{"rate", Kind::Joint}}, 0, make<TorqueRateLimit>},
      {"saturation", {{"limit", Kind::Joint}}, 0, make<Saturation>},
  };
  return table;
}

}  // namespace ftc
