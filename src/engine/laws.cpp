#include "laws.hpp"

#include <pinocchio/algorithm/rnea.hpp>
#include <stdexcept>

namespace ftc {

namespace {

// FIDC, Eq. (7): q̈_d - Kp Sig(e)^a1 - Kd Sig(ė)^a2 (FIDC.acceleration).
class FIDC final : public Acceleration {
 public:
  FIDC(const Parameters &p, int nv)
      : FIDC(p.joint("Kp", nv), p.joint("Kd", nv), p.joint("a1", nv),
             p.joint("a2", nv)) {}
  FIDC(Vec Kp_, Vec Kd_, Vec a1_, Vec a2_)
      : Kp(std::move(Kp_)), Kd(std::move(Kd_)), a1(std::move(a1_)),
        a2(std::move(a2_)) {}
  void operator()(const Vec &e, const Vec &de, const Vec &a_d,
                  Vec &a) const override {
    for (int i = 0; i < a.size(); ++i)
      a[i] = a_d[i] - Kp[i] * sig(e[i], a1[i]) - Kd[i] * sig(de[i], a2[i]);
  }

 private:
  Vec Kp, Kd, a1, a2;
};

// IDC, Eq. (17): q̈_d - Kp e - Kd ė (IDC.acceleration).
class IDC final : public Acceleration {
 public:
  IDC(const Parameters &p, int nv)
      : Kp(p.joint("Kp", nv)), Kd(p.joint("Kd", nv)) {}
  void operator()(const Vec &e, const Vec &de, const Vec &a_d,
                  Vec &a) const override {
    for (int i = 0; i < a.size(); ++i)
      a[i] = a_d[i] - Kp[i] * e[i] - Kd[i] * de[i];
  }

 private:
  Vec Kp, Kd;
};

// CTSM, Eq. (18): s = e + beta Sig(ė)^gamma,
// q̈_d - [Sig(ė)^(2-gamma) / (beta gamma) + k1 s + k2 Sig(s)^r]
// (CTSM.acceleration).
class CTSM final : public Acceleration {
 public:
  CTSM(const Parameters &p, int nv)
      : beta(p.joint("beta", nv)), gamma(p.joint("gamma", nv)),
        k1(p.joint("k1", nv)), k2(p.joint("k2", nv)), r(p.joint("r", nv)) {}
  void operator()(const Vec &e, const Vec &de, const Vec &a_d,
                  Vec &a) const override {
    for (int i = 0; i < a.size(); ++i) {
      const double s = e[i] + beta[i] * sig(de[i], gamma[i]);
      a[i] = a_d[i] - (sig(de[i], 2.0 - gamma[i]) / (beta[i] * gamma[i]) +
                       k1[i] * s + k2[i] * sig(s, r[i]));
    }
  }

 private:
  Vec beta, gamma, k1, k2, r;
};

// InverseDynamicsController.batch_torques: rnea(q, v, u) + D v with the
// commanded acceleration u of the law.
class ComputedTorque final : public LawTwin {
 public:
  ComputedTorque(std::unique_ptr<Acceleration> u, const Dynamics &dyn)
      : u_(std::move(u)), dyn_(dyn), e_(dyn.nv()), de_(dyn.nv()),
        a_(dyn.nv()) {}
  void torque(Data &data, const LawInput &in, Vec &tau) override {
    dyn_.error(in.q, in.q_d, e_);
    de_ = in.v - in.v_d;
    (*u_)(e_, de_, in.a_d, a_);
    cancel_disturbance(in, a_);
    dyn_.inverse(data, in.q, in.v, a_, tau);
  }

 private:
  std::unique_ptr<Acceleration> u_;
  const Dynamics &dyn_;
  Vec e_, de_, a_;
};

// The computed-torque PID (PID.batch_torques): IDC's acceleration minus
// Ki z, z the integral of the error, advanced by PID.update_state:
// z + dt e(t_k), the rectangle rule over the period.
class PID final : public LawTwin {
 public:
  PID(const Parameters &p, const Dynamics &dyn)
      : dyn_(dyn), Kp(p.joint("Kp", dyn.nv())), Ki(p.joint("Ki", dyn.nv())),
        Kd(p.joint("Kd", dyn.nv())), z_(Vec::Zero(dyn.nv())), e_(dyn.nv()),
        de_(dyn.nv()), a_(dyn.nv()) {}
  void torque(Data &data, const LawInput &in, Vec &tau) override {
    dyn_.error(in.q, in.q_d, e_);
    de_ = in.v - in.v_d;
    for (int i = 0; i < a_.size(); ++i)
      a_[i] = (in.a_d[i] - Kp[i] * e_[i] - Kd[i] * de_[i]) - Ki[i] * z_[i];
    cancel_disturbance(in, a_);
    dyn_.inverse(data, in.q, in.v, a_, tau);
  }
  void update(const LawInput &in) override { z_ += in.dt * e_; }
  Vec *integral() override { return &z_; }

 private:
  const Dynamics &dyn_;
  Vec Kp, Ki, Kd, z_, e_, de_, a_;
};

// CFPD+, Eq. (19): rnea(q, 0, q̈_d) + C(q, q̇) q̇_d + D q̇_d
// - Kp Sig(e)^a1 - Kd Sig(ė)^a2 (CFPDPlus.batch_torques); an estimated
// disturbance w is cancelled through the nominal inertia, q̈_d - w in
// place of q̈_d.
class CFPD final : public LawTwin {
 public:
  CFPD(const Parameters &p, const Dynamics &dyn)
      : dyn_(dyn), Kp(p.joint("Kp", dyn.nv())), Kd(p.joint("Kd", dyn.nv())),
        a1(p.joint("a1", dyn.nv())), a2(p.joint("a2", dyn.nv())),
        e_(dyn.nv()), de_(dyn.nv()), zero_(Vec::Zero(dyn.nv())),
        a_(dyn.nv()) {}
  void torque(Data &data, const LawInput &in, Vec &tau) override {
    dyn_.error(in.q, in.q_d, e_);
    de_ = in.v - in.v_d;
    const Vec *a = &in.a_d;
    if (in.w) {
      a_ = in.a_d - *in.w;
      a = &a_;
    }
    dyn_.inverse(data, in.q, zero_, *a, tau);
    pinocchio::computeCoriolisMatrix(*dyn_.model, data, in.q, in.v);
    tau.noalias() += data.C * in.v_d;
    tau += (dyn_.damping.array() * in.v_d.array()).matrix();
    for (int i = 0; i < tau.size(); ++i)
      tau[i] = tau[i] - Kp[i] * sig(e_[i], a1[i]) - Kd[i] * sig(de_[i], a2[i]);
  }

 private:
  const Dynamics &dyn_;
  Vec Kp, Kd, a1, a2, e_, de_, zero_, a_;
};

template <class U>
std::unique_ptr<Acceleration> acceleration_of(const Parameters &p, int nv) {
  return std::make_unique<U>(p, nv);
}

template <class U>
std::unique_ptr<LawTwin> computed_torque(const LawSpec &spec,
                                         const Dynamics &dyn, double) {
  return std::make_unique<ComputedTorque>(
      std::make_unique<U>(spec.params, dyn.nv()), dyn);
}

// OutputFeedbackFIDC: InverseDynamicsController.batch_torques with its
// acceleration, at the estimates (its observer is the estimator twin).
std::unique_ptr<LawTwin> ofidc_law(const LawSpec &spec, const Dynamics &dyn,
                                   double) {
  return std::make_unique<ComputedTorque>(
      ofidc_acceleration(spec.params, dyn.nv()), dyn);
}

template <class Law>
std::unique_ptr<LawTwin> torque_law(const LawSpec &spec, const Dynamics &dyn,
                                    double) {
  return std::make_unique<Law>(spec.params, dyn);
}

std::vector<ParameterSpec> joint_gains(std::vector<std::string> names) {
  std::vector<ParameterSpec> out;
  for (auto &name : names) out.push_back({std::move(name), Kind::Joint});
  return out;
}

}  // namespace

std::unique_ptr<Acceleration> fidc_acceleration(const Parameters &p, int nv) {
  return std::make_unique<FIDC>(p, nv);
}

std::unique_ptr<Acceleration> ctsm_acceleration(const Parameters &p, int nv) {
  return std::make_unique<CTSM>(p, nv);
}

// OutputFeedbackFIDC.acceleration: FIDC's Eq. (7) at the exponents its
// observer's degree d fixes, a1 = 1 + 2d and a2 = (1 + 2d) / (1 + d)
// (OutputFeedbackFIDC.a1, .a2: the same operations).
std::unique_ptr<Acceleration> ofidc_acceleration(const Parameters &p, int nv) {
  const Vec d = p.joint("degree", nv);
  Vec a1(nv), a2(nv);
  for (int i = 0; i < nv; ++i) {
    a1[i] = 1.0 + 2.0 * d[i];
    a2[i] = (1.0 + 2.0 * d[i]) / (1.0 + d[i]);
  }
  return std::make_unique<FIDC>(p.joint("Kp", nv), p.joint("Kd", nv), a1, a2);
}

const std::vector<LawEntry> &laws() {
  static const std::vector<LawEntry> table = {
      {"fidc", joint_gains({"Kp", "Kd", "a1", "a2"}), true,
       computed_torque<FIDC>, acceleration_of<FIDC>},
      {"idc", joint_gains({"Kp", "Kd"}), true, computed_torque<IDC>,
       acceleration_of<IDC>},
      {"ctsm", joint_gains({"beta", "gamma", "k1", "k2", "r"}), true,
       computed_torque<CTSM>, acceleration_of<CTSM>},
      {"cfpd", joint_gains({"Kp", "Kd", "a1", "a2"}), true, torque_law<CFPD>,
       nullptr},
      {"pid", joint_gains({"Kp", "Ki", "Kd"}), true, torque_law<PID>,
       nullptr},
      {"ofidc", joint_gains({"Kp", "Kd", "degree"}), true, ofidc_law,
       ofidc_acceleration},
      sampled_damping_entry(),
      sampled_fidc_entry(),
      implicit_ctsm_entry(),
  };
  return table;
}

const LawEntry &law_named(const std::string &name) {
  std::string known;
  for (const auto &entry : laws()) {
    if (entry.name == name) return entry;
    known += (known.empty() ? "" : ", ") + entry.name;
  }
  throw std::invalid_argument("the engine has no law named '" + name +
                              "'; it has " + known);
}

std::unique_ptr<LawTwin> make_law(const LawSpec &spec, const Dynamics &dyn,
                                  double dt) {
  const LawEntry &entry = law_named(spec.name);
  check_parameters(spec.params, entry.params, dyn.nv());
  return entry.make(spec, dyn, dt);
}

std::unique_ptr<Acceleration> make_acceleration(const LawSpec &spec, int nv) {
  const LawEntry &entry = law_named(spec.name);
  if (!entry.acceleration)
    throw std::invalid_argument("the engine's law '" + spec.name +
                                "' is not a computed-torque law (it has no "
                                "commanded acceleration to build on)");
  check_parameters(spec.params, entry.params, nv);
  return entry.acceleration(spec.params, nv);
}

}  // namespace ftc
