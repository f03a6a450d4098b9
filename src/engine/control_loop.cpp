// ftc::ControlLoop (include/finite_time_ctrl/control_loop.hpp): a Loop
// (loop.hpp) on its own copy of the model, its reference a function.
#include "finite_time_ctrl/control_loop.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "loop.hpp"

namespace ftc {

namespace {

// The laws the C++ loop runs: those of plain gains. Not a law that wraps
// another or a plant model, nor output-feedback FIDC: it runs with an
// observer of its own (Controller.default_estimator in Python), which
// this loop, having no estimator stage, could not give it; at the (q, v)
// the caller passes it would not be the law.
bool simple(const LawEntry &entry) {
  if (entry.name == "ofidc") return false;
  for (const auto &p : entry.params)
    if (p.kind == Kind::Law || p.kind == Kind::Plant) return false;
  return true;
}

std::string known_laws() {
  std::string out;
  for (const auto &name : ControlLoop::laws())
    out += (out.empty() ? "" : ", ") + name;
  return out;
}

// The law's description: every gain its entry lists, a single value
// broadcast to (nv,) for a per-joint gain.
LawSpec law_spec(const std::string &name, const Gains &gains, int nv) {
  const LawEntry &entry = law_named(name);
  if (!simple(entry))
    throw std::invalid_argument("ftc::ControlLoop runs " + known_laws() +
                                "; the law '" + name +
                                "' wraps another law or a plant model");
  LawSpec spec{name, {}};
  spec.params.owner = "the law '" + name + "'";
  for (const auto &[gain, values] : gains) {
    bool listed = false;
    for (const auto &p : entry.params) {
      if (p.name != gain) continue;
      listed = true;
      if (p.kind == Kind::Joint && values.size() == 1)
        spec.params.numbers[gain].assign(nv, values[0]);
      else
        spec.params.numbers[gain] = values;
    }
    if (!listed) {
      std::string names;
      for (const auto &p : entry.params)
        names += (names.empty() ? "" : ", ") + p.name;
      throw std::invalid_argument("the law '" + name + "' has no gain '" +
                                  gain + "'; its gains are " + names);
    }
    for (double x : values)
      if (!std::isfinite(x))
        throw std::invalid_argument("the gain " + gain + " of the law '" +
                                    name + "' must be finite");
  }
  return spec;
}

Vec or_model(const std::vector<double> &given, const Vec &model,
             const char *what) {
  if (given.empty()) return model;
  if (given.size() != static_cast<size_t>(model.size()))
    throw std::invalid_argument(std::string(what) + " has " +
                                std::to_string(given.size()) +
                                " entries but the model has nv=" +
                                std::to_string(model.size()));
  return Eigen::Map<const Vec>(given.data(), model.size());
}

void check_size(const Eigen::Ref<const Eigen::VectorXd> &x, int size,
                const char *name, const char *size_name) {
  if (x.size() != size)
    throw std::invalid_argument(std::string(name) + " has " +
                                std::to_string(x.size()) +
                                " entries but the robot has " + size_name +
                                "=" + std::to_string(size));
}

[[noreturn]] void not_finite(const Eigen::Ref<const Eigen::VectorXd> &x,
                             const char *name) {
  int i = 0;
  while (i < x.size() && std::isfinite(x[i])) ++i;
  throw std::invalid_argument(std::string(name) + " must be finite; " +
                              name + "[" + std::to_string(i) + "] = " +
                              std::to_string(x[i]));
}

}  // namespace

struct ControlLoop::Impl {
  pinocchio::Model model;
  Dynamics dyn;
  ReferenceFunction reference;
  std::unique_ptr<Loop> loop;
  Vec q_d, v_d, a_d;
};

ControlLoop::ControlLoop(const pinocchio::Model &model, const std::string &law,
                         const Gains &gains, double dt,
                         ReferenceFunction reference,
                         const LoopOptions &options)
    : impl_(std::make_unique<Impl>()) {
  if (!(std::isfinite(dt) && dt > 0))
    throw std::invalid_argument("dt must be a finite period > 0 [s]; got " +
                                std::to_string(dt));
  if (!reference)
    throw std::invalid_argument("the reference function is empty");
  if (!(options.coulomb_velocity > 0))
    throw std::invalid_argument("coulomb_velocity must be > 0 [rad/s]");
  Impl &m = *impl_;
  m.model = model;
  m.dyn.model = &m.model;
  m.dyn.damping = or_model(options.damping, model.damping, "damping");
  m.dyn.coulomb =
      or_model(options.coulomb_friction, model.friction, "coulomb_friction");
  m.dyn.coulomb_velocity = options.coulomb_velocity;
  m.dyn.has_damping = (m.dyn.damping.array() != 0.0).any();
  m.dyn.has_coulomb = (m.dyn.coulomb.array() != 0.0).any();
  m.dyn.euclidean = model.nq == model.nv;
  m.dyn.mimic = !model.mimicking_joints.empty();
  m.reference = std::move(reference);
  MemberSpec spec;
  spec.law = law_spec(law, gains, model.nv);
  if (!options.effort_limit.empty()) {
    or_model(options.effort_limit, model.effortLimit, "effort_limit");
    for (double x : options.effort_limit) {
      if (!(x >= 0))
        throw std::invalid_argument(
            "effort_limit entries must be >= 0 [N m] (0 or inf: not "
            "clipped); got " + std::to_string(x));
      // A URDF's effort="0" means unset, as for the Python Saturation.
      spec.limit.push_back(x == 0.0 ? HUGE_VAL : x);
    }
  }
  m.loop = std::make_unique<Loop>(m.dyn, spec, dt);
  m.q_d.setZero(model.nq);
  m.v_d.setZero(model.nv);
  m.a_d.setZero(model.nv);
}

ControlLoop::~ControlLoop() = default;
ControlLoop::ControlLoop(ControlLoop &&) noexcept = default;
ControlLoop &ControlLoop::operator=(ControlLoop &&) noexcept = default;

void ControlLoop::step(double t, const Eigen::Ref<const Eigen::VectorXd> &q,
                       const Eigen::Ref<const Eigen::VectorXd> &v,
                       Eigen::Ref<Eigen::VectorXd> tau_out) {
  Impl &m = *impl_;
  Loop &loop = *m.loop;
  check_size(q, m.model.nq, "q", "nq");
  check_size(v, m.model.nv, "v", "nv");
  check_size(tau_out, m.model.nv, "tau_out", "nv");
  const double dt = loop.dt();
  // Every check before the reference is asked for: a refused call
  // changes nothing, the last reference included.
  if (!q.allFinite()) not_finite(q, "q");
  if (!v.allFinite()) not_finite(v, "v");
  if (!std::isfinite(t))
    throw std::invalid_argument("t must be finite; got " + std::to_string(t));
  if (loop.started() && loop.instant(t) <= loop.last())
    throw std::invalid_argument(
        "t=" + std::to_string(t) + " s is not after the last call's "
        "instant t=" + std::to_string(loop.last() * dt) +
        " s: t must advance by at least dt=" + std::to_string(dt) +
        " s (reset() to start again)");
  m.reference(static_cast<double>(loop.instant(t)) * dt, m.q_d, m.v_d, m.a_d);
  // Eigen::Ref of a VectorXd is contiguous: its data() is the vector's.
  if (loop.step(t, q.data(), v.data(), m.q_d.data(), m.v_d.data(),
                m.a_d.data(), tau_out.data(), nullptr) != Refused::None)
    throw std::logic_error("ftc::ControlLoop: a checked step was refused");
}

void ControlLoop::reset() { impl_->loop->reset(); }

int ControlLoop::nq() const { return impl_->model.nq; }
int ControlLoop::nv() const { return impl_->model.nv; }
double ControlLoop::dt() const { return impl_->loop->dt(); }
const Eigen::VectorXd &ControlLoop::q_d() const { return impl_->q_d; }
const Eigen::VectorXd &ControlLoop::v_d() const { return impl_->v_d; }
const Eigen::VectorXd &ControlLoop::a_d() const { return impl_->a_d; }
long ControlLoop::missed() const {
  return static_cast<long>(impl_->loop->missed());
}

std::vector<std::string> ControlLoop::laws() {
  std::vector<std::string> out;
  for (const auto &entry : ftc::laws())
    if (simple(entry)) out.push_back(entry.name);
  return out;
}

}  // namespace ftc
