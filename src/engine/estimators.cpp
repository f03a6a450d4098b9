// The estimator twins (finite_time_ctrl.estimators), each the same
// equation as its Python class, run in the same order on one member.
//
// The identity estimator has no twin: the loop skips it on both paths
// (the law reads the measurement itself).
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "stages.hpp"

namespace ftc {

namespace {

// Exponents below this are the set-valued sign (_injection._SIGN).
constexpr double kSign = 1e-12;
// Newton iterations at most (_injection._ITERATIONS).
constexpr int kIterations = 60;
constexpr double kInf = std::numeric_limits<double>::infinity();

// numpy.sign: -1, 0 or 1, NaN for NaN.
double sign_of(double x) {
  return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : (x == 0.0 ? 0.0 : x));
}

// The injection psi(e) = rho Sig(e/rho)^alpha, sgn(0) = 0, or rho sgn(e)
// at alpha = 0 (_injection.psi).
double psi(double e, double rho, double alpha) {
  if (alpha < kSign) return rho * sign_of(e);
  return rho * std::copysign(std::pow(std::abs(e / rho), alpha), e);
}

// HomogeneousObserver.estimate: the extended state observer of degree d
// in [-1/3, 0] on the double integrator q'' = a + w per joint, a the
// law's torque through the nominal forward dynamics at the estimates (the
// homogeneous observers of [AndrieuPralyAstolfi2008]; d = -1/3 is the
// robust exact differentiator of [Levant2003] with the model as input;
// docs/real_sensors.md). The prediction
// is the exact flow over the period T under the held acceleration,
//   q^- = q (+) (T v + T^2/2 a),  v^- = v + T a,  (a includes w),
// the correction Delta x = K psi(e^-) (explicit) or G psi(s) with
// s = e^- - (G psi(s))_1 (implicit, after [AcaryBrogliato2010]), e^- =
// q_m (-) q^- the innovation, psi_i of exponent 1 + i d. The gains K
// (n, nv) or G (n, n, nv) are the Python stage's correction_gains at the
// loop's period (observer_gains: Ackermann's formula by NumPy's LAPACK),
// given once per rollout, so both paths correct with the same bits.
class HomogeneousObserver final : public EstimatorTwin {
 public:
  HomogeneousObserver(const Parameters &p, const Dynamics &dyn, double dt)
      : nv_(dyn.nv()),
        rho_(p.joint("rho", dyn.nv())),
        alphas_(p.values("exponents")),
        n_(static_cast<int>(alphas_.size())),
        gains_(p.values("correction_gains")),
        dt_(dt),
        a_(dyn.nv()),
        t_(dyn.nv()),
        dq_(dyn.nv()),
        e_(dyn.nv()),
        q_pred_(dyn.nq()),
        v_pred_(dyn.nv()),
        c_(Mat::Zero(n_, dyn.nv())) {
    const std::string &kind = p.word("discretization");
    if (kind != "explicit" && kind != "implicit")
      throw std::invalid_argument(p.owner +
                                  ": discretization must be 'explicit' or "
                                  "'implicit'; got '" + kind + "'");
    implicit_ = kind == "implicit";
    disturbance_ = p.scalar("disturbance") != 0.0;
    if (n_ != (disturbance_ ? 3 : 2))
      throw std::invalid_argument(
          p.owner + ": exponents must have 3 values with the disturbance "
                    "channel, 2 without");
    const size_t size = static_cast<size_t>(n_) * (implicit_ ? n_ : 1) * nv_;
    if (gains_.size() != size)
      throw std::invalid_argument(
          p.owner + ": correction_gains must have " + std::to_string(size) +
          " values (n, " + (implicit_ ? "n, " : "") + "nv); got " +
          std::to_string(gains_.size()));
    x_.q.resize(dyn.nq());
    x_.v = Vec::Zero(nv_);
    x_.w = Vec::Zero(nv_);
    x_.has_w = disturbance_;
  }

  const Estimated &estimate(const Dynamics &dyn, Data &data, const Clock &,
                            const Measured &y, const Vec *command) override {
    if (!started_) {
      // The first estimate is the first measurement, at rest, with no
      // disturbance.
      x_.q = y.q;
      started_ = true;
      return x_;
    }
    if (command)
      dyn.forward(data, x_.q, x_.v, *command, t_, a_);  // NaN if singular
    else
      a_.setZero();
    if (disturbance_) a_ += x_.w;
    const double T = dt_, half = 0.5 * T * T;
    for (int j = 0; j < nv_; ++j) dq_[j] = T * x_.v[j] + half * a_[j];
    dyn.move(x_.q, dq_, q_pred_);
    for (int j = 0; j < nv_; ++j) v_pred_[j] = x_.v[j] + T * a_[j];
    dyn.error(y.q, q_pred_, e_);  // difference(q^-, q_m)
    for (int j = 0; j < nv_; ++j) {
      if (implicit_)
        implicit(j);
      else
        explicit_(j);
    }
    dq_ = c_.row(0).transpose();
    dyn.move(q_pred_, dq_, x_.q);
    for (int j = 0; j < nv_; ++j) x_.v[j] = v_pred_[j] + c_(1, j);
    if (disturbance_)
      for (int j = 0; j < nv_; ++j) x_.w[j] = x_.w[j] + c_(2, j);
    return x_;
  }

 private:
  double K(int i, int j) const { return gains_[i * nv_ + j]; }
  double G(int i, int l, int j) const {
    return gains_[(i * n_ + l) * nv_ + j];
  }

  // _injection.explicit: K_i psi_i(e^-).
  void explicit_(int j) {
    for (int i = 0; i < n_; ++i)
      c_(i, j) = K(i, j) * psi(e_[j], rho_[j], alphas_[i]);
  }

  // _injection.implicit on joint j: |s| + sum_l G_1l psi_l(|s|) = |e^-|
  // (less the jump G_1n rho of a set-valued last term) solved for u =
  // |s| by bracketed Newton, then G psi(s).
  void implicit(int j) {
    const double e = e_[j], rho = rho_[j];
    const bool set_valued = alphas_[n_ - 1] < kSign;
    const int smooth = set_valued ? n_ - 1 : n_;
    const double b = std::abs(e);
    const double jump = set_valued ? G(0, n_ - 1, j) * rho : 0.0;
    const double d = b - jump;
    const double target = (d >= 0.0 || d != d) ? d : 0.0;  // numpy.maximum
    const double u = solve(target, j, smooth);
    const double sign = sign_of(e);
    double values[3];
    for (int l = 0; l < smooth; ++l)
      values[l] = sign * rho * std::pow(u / rho, alphas_[l]);
    if (set_valued)
      // |e^-| within the jump: s = 0 and the sign term makes it so.
      values[n_ - 1] = target == 0.0 ? e / G(0, n_ - 1, j) : sign * rho;
    for (int i = 0; i < n_; ++i) {
      double sum = 0.0;
      for (int l = 0; l < n_; ++l) sum = sum + G(i, l, j) * values[l];
      c_(i, j) = sum;
    }
  }

  // _injection._solve for one entry: u >= 0 with u + sum_l c_l rho
  // (u/rho)^alpha_l = target, Newton's step where it stays in the
  // bracket, bisection where it leaves it, until the residual is at the
  // round-off of target.
  double solve(double target, int j, int smooth) const {
    const double rho = rho_[j];
    double lo = 0.0, hi = target;
    double c_sum = 0.0;
    for (int l = 0; l < smooth; ++l) c_sum = c_sum + G(0, l, j);
    double u = target / (1.0 + c_sum);  // the linear solution
    const double tol = 4e-16 * target;
    for (int it = 0; it < kIterations; ++it) {
      const double r = u / rho;
      double f = u - target, df = 1.0;
      for (int l = 0; l < smooth; ++l) {
        const double c = G(0, l, j), alpha = alphas_[l];
        f = f + c * rho * std::pow(r, alpha);
        df = df + c * alpha * (r > 0 ? std::pow(r, alpha - 1.0) : kInf);
      }
      if (std::abs(f) <= tol) break;
      if (f < 0) lo = u;
      if (f > 0) hi = u;
      const double step = u - f / df;
      const bool inside = step >= lo && step <= hi && step != u;
      u = inside ? step : 0.5 * (lo + hi);
    }
    return u;
  }

  int nv_;
  Vec rho_;
  std::vector<double> alphas_;
  int n_;
  std::vector<double> gains_;
  double dt_;
  bool implicit_ = false, disturbance_ = true, started_ = false;
  Estimated x_;
  Vec a_, t_, dq_, e_, q_pred_, v_pred_;
  Mat c_;  // the corrections, (n, nv)
};

template <class Twin>
std::unique_ptr<EstimatorTwin> make(const Parameters &p, const Dynamics &dyn,
                                    double dt) {
  return std::make_unique<Twin>(p, dyn, dt);
}

}  // namespace

const std::vector<StageEntry<EstimatorTwin>> &estimators() {
  static const std::vector<StageEntry<EstimatorTwin>> table = {
      {"homogeneous_observer",
       {{"rho", Kind::Joint},
        {"exponents", Kind::Numbers},
        {"disturbance", Kind::Scalar},
        {"discretization", Kind::Word},
        {"correction_gains", Kind::PerPeriod}},
       0,
       make<HomogeneousObserver>},
  };
  return table;
}

}  // namespace ftc
