// The disturbance twins (finite_time_ctrl.disturbances), each the same
// equation as its Python class; a DisturbanceSum is opened into its
// stages, whose torques the loop adds in order.
#include <cmath>
#include <stdexcept>

#include "stages.hpp"

namespace ftc {

namespace {

// TorqueDisturbance.torque_at: d(t) on the chosen joints, zero on the
// others (scale = amplitude * mask), of one of five kinds.
class TorqueDisturbance final : public DisturbanceTwin {
 public:
  enum class Shape { Constant, Step, Sine, Impulse, Random };

  TorqueDisturbance(const Parameters &p, const Dynamics &dyn, double)
      : shape_(shape_named(p.word("kind"))),
        scale_(Vec::Zero(dyn.nv())),
        frequency_(p.scalar("frequency")),
        phase_(p.scalar("phase")),
        start_(p.scalar("start")),
        width_(p.scalar("width")),
        periodic_(p.has("every")),
        every_(periodic_ ? p.scalar("every") : 0.0),
        components_(static_cast<int>(p.scalar("components"))),
        freqs_(p.values("multisine_frequencies")),
        phases_(p.values("multisine_phases")),
        sum_(dyn.nv()) {
    const int nv = dyn.nv();
    const Vec amplitude = p.joint("amplitude", nv);
    Vec mask = Vec::Zero(nv);
    for (double j : p.values("joints")) {
      if (!(j >= 0 && j < nv))
        throw std::invalid_argument(p.owner +
                                    ": a joint index is outside [0, nv)");
      mask[static_cast<int>(j)] = 1.0;
    }
    scale_ = (amplitude.array() * mask.array()).matrix();
    if (freqs_.size() != static_cast<size_t>(components_ * nv) ||
        phases_.size() != freqs_.size())
      throw std::invalid_argument(
          p.owner + ": the multisine has components * nv frequencies and "
                    "phases");
  }

  void add(const Clock &clock, Vec &d) override {
    const double t = clock.t;
    switch (shape_) {
      case Shape::Constant:
        d += scale_;
        return;
      case Shape::Step: {
        // Half a nanosecond of slack: t_k = k T is rounded.
        const bool on = t - start_ + 5e-10 >= 0;
        d += scale_ * (on ? 1.0 : 0.0);
        return;
      }
      case Shape::Sine: {
        const double w = 2.0 * M_PI * frequency_;
        d += scale_ * std::sin(w * t + phase_);
        return;
      }
      case Shape::Impulse: {
        double s = t - start_ + 5e-10;
        if (periodic_ && s >= 0) s -= every_ * std::floor(s / every_);
        d += scale_ * ((0 <= s && s < width_) ? 1.0 : 0.0);
        return;
      }
      case Shape::Random:
        break;
    }
    // A * sqrt(2/M) * sum_i cos(2 pi f_i t + phi_i), summed over i in
    // order (numpy's reduction over the leading axis).
    const int nv = static_cast<int>(d.size());
    const double two_pi = 2.0 * M_PI;
    for (int j = 0; j < nv; ++j)
      sum_[j] = std::cos(two_pi * freqs_[j] * t + phases_[j]);
    for (int i = 1; i < components_; ++i)
      for (int j = 0; j < nv; ++j) {
        const size_t at = static_cast<size_t>(i) * nv + j;
        sum_[j] += std::cos(two_pi * freqs_[at] * t + phases_[at]);
      }
    const double root = std::sqrt(2.0 / components_);
    for (int j = 0; j < nv; ++j) d[j] += scale_[j] * root * sum_[j];
  }

 private:
  static Shape shape_named(const std::string &kind) {
    if (kind == "constant") return Shape::Constant;
    if (kind == "step") return Shape::Step;
    if (kind == "sine") return Shape::Sine;
    if (kind == "impulse") return Shape::Impulse;
    if (kind == "random") return Shape::Random;
    throw std::invalid_argument("the engine's TorqueDisturbance has no kind '" +
                                kind +
                                "'; it has constant, step, sine, impulse, "
                                "random");
  }

  Shape shape_;
  Vec scale_;
  double frequency_, phase_, start_, width_;
  bool periodic_;
  double every_;
  int components_;
  std::vector<double> freqs_, phases_;
  Vec sum_;
};

std::unique_ptr<DisturbanceTwin> make_torque(const Parameters &p,
                                             const Dynamics &dyn, double dt) {
  return std::make_unique<TorqueDisturbance>(p, dyn, dt);
}

}  // namespace

const std::vector<StageEntry<DisturbanceTwin>> &disturbances() {
  static const std::vector<StageEntry<DisturbanceTwin>> table = {
      {"torque",
       {{"kind", Kind::Word},
        {"amplitude", Kind::Joint},
        {"joints", Kind::Numbers},
        {"frequency", Kind::Scalar},
        {"phase", Kind::Scalar},
        {"start", Kind::Scalar},
        {"width", Kind::Scalar},
        {"every", Kind::Scalar, true},
        {"components", Kind::Scalar},
        {"multisine_frequencies", Kind::Numbers},
        {"multisine_phases", Kind::Numbers}},
       0,
       make_torque},
  };
  return table;
}

}  // namespace ftc
