// The laws that know their torque is held over the period, twins of
// finite_time_ctrl.controllers: SampledDampingCompensation
// (sampled_damping.py) and the one-step predictive inversion of
// controllers/_sampled.py behind SampledFIDC and ImplicitCTSM. Each is
// written for one member, as its Python class computes a batch of one.
#include <math.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include <pinocchio/algorithm/crba.hpp>

#include "dissipation.hpp"
#include "laws.hpp"

namespace ftc {

namespace {

// Python's T ** n for a float T: libm's pow, which is not always T * T;
// called through a pointer the compiler cannot fold into a product.
double python_pow(double x, double n) {
  static double (*const volatile f)(double, double) = ::pow;
  return f(x, n);
}

// numpy.maximum(x, y) (NaN propagates).
double maximum(double x, double y) { return (x > y || x != x) ? x : y; }

// The Taylor coefficients of Phi(x) = x / (1 - e^-x) = 1 / phi_1(-x),
// b_0 = 1, b_1 = 1/2, b_k = B_k / k! (Bernoulli numbers), from
// Phi(x) g(x) = 1 with g(x) = (1 - e^-x) / x = sum_j (-x)^j / (j + 1)!;
// beta(x) = phi_2(-x) / phi_1(-x) = (Phi(x) - 1) / x has b_(k+1).
struct PhiSeries {
  static constexpr int kTerms = 40;
  double b[kTerms + 1];
  PhiSeries() {
    long double g[kTerms + 1], fact = 1.0L, c[kTerms + 1];
    for (int j = 0; j <= kTerms; ++j) {
      fact *= (j + 1);
      g[j] = ((j % 2) ? -1.0L : 1.0L) / fact;
    }
    c[0] = 1.0L;
    for (int k = 1; k <= kTerms; ++k) {
      long double sum = 0.0L;
      for (int j = 1; j <= k; ++j) sum += g[j] * c[k - j];
      c[k] = -sum;
    }
    for (int k = 0; k <= kTerms; ++k) b[k] = static_cast<double>(c[k]);
  }
};

const PhiSeries kPhi;

// Largest bound r >= T rho(A) for which the series are summed instead
// of decomposing A: there the terms fall by r / (2 pi) < 0.08 each and
// at most 16 of them are needed.
constexpr double kSeriesRadius = 0.5;

// Terms of the series of Phi for |T A| <= r: |b_k| <= 2 zeta(2) (2
// pi)^-k, so the tail after K terms is below 3.3 (r / 2 pi)^(K+1) /
// (1 - r / 2 pi); K makes it 2^-55 of the sum (whose first term is 1).
int series_terms(double r) {
  const double ratio = r / (2.0 * M_PI);
  double tail = 3.3 * ratio / (1.0 - ratio);
  int K = 0;
  while (tail > 0x1p-55 && K < PhiSeries::kTerms - 1) {
    tail *= ratio;
    ++K;
  }
  return K;
}

// SampledDampingCompensation.batch_torques: tau = rnea(q, v, Phi u_c)
// + D v + tau_f(v), Phi = phi_1(-T A)^-1, u_c the wrapped law's
// acceleration at the velocity error shifted by T (beta(TA) - 1/2) q̈_d,
// beta = phi_2 / phi_1, A = M^-1 D_eff linearised at the sample.
//
// The functions of T A are those of the reference: through the
// decomposition of A (dissipation.hpp), as NumPy computes them, or, where
// T trace(A) <= kSeriesRadius (mild damping: rho(A) <= trace(A), A being
// similar to a positive semi-definite matrix), by their Taylor series in
// T A applied to the vector (Horner's rule, each product by A two
// triangular solves with M's Cholesky factor), summed to below the
// rounding of either.
class SampledDamping final : public LawTwin {
 public:
  SampledDamping(const LawSpec &spec, const Dynamics &dyn, double dt)
      : inner_(make_acceleration(spec.params.law("inner"), dyn.nv())),
        dyn_(dyn), T_(dt), lin_(dyn.nv()), p1_(dyn.nv()), p2_(dyn.nv()),
        e_(dyn.nv()), de_(dyn.nv()), u_(dyn.nv()), m_(dyn.nv()),
        x_(dyn.nv()), d_(dyn.nv()), L_(Mat::Zero(dyn.nv(), dyn.nv())) {}

  void torque(Data &data, const LawInput &in, Vec &tau) override {
    dyn_.error(in.q, in.q_d, e_);
    de_ = in.v - in.v_d;
    if (!dyn_.has_damping && !dyn_.has_coulomb) {
      // The wrapped law itself (InverseDynamicsController.batch_torques).
      (*inner_)(e_, de_, in.a_d, u_);
      cancel_disturbance(in, u_);
      dyn_.inverse(data, in.q, in.v, u_, tau);
      return;
    }
    if (small(data, in)) {
      // shift = T (beta(TA) q̈_d - q̈_d / 2), added to the velocity error.
      series(1, in.a_d, x_);
      de_ = (de_.array() + T_ * (x_.array() - 0.5 * in.a_d.array())).matrix();
      (*inner_)(e_, de_, in.a_d, u_);
      cancel_disturbance(in, u_);
      series(0, u_, x_);  // Phi(TA) u_c
      dyn_.inverse(data, in.q, in.v, x_, tau);
      return;
    }
    lin_.compute(dyn_, data, in.q, in.v);
    double p[3];
    for (int j = 0; j < p1_.size(); ++j) {
      phis(2, T_ * lin_.rates[j], p);
      p1_[j] = p[1];
      p2_[j] = p[2];
    }
    lin_.modal(in.a_d, m_);
    m_ = ((p2_.array() / p1_.array()) * m_.array()).matrix();
    lin_.physical(m_, x_);
    de_ = (de_.array() + T_ * (x_.array() - 0.5 * in.a_d.array())).matrix();
    (*inner_)(e_, de_, in.a_d, u_);
    cancel_disturbance(in, u_);
    // Phi u_c = phi_1(-TA)^-1 u_c.
    lin_.modal(u_, m_);
    m_ = ((1.0 / p1_.array()) * m_.array()).matrix();
    lin_.physical(m_, x_);
    dyn_.inverse(data, in.q, in.v, x_, tau);
  }

 private:
  // Factor M(q) = L L^T, take D_eff(v) and bound T rho(A) by T trace(A)
  // = T sum_j d_j (M^-1)_jj, (M^-1)_jj = |L^-1 e_j|^2; true (and the
  // terms to sum) if the series serve, false where M is not positive
  // definite or A is stiff. Written out for the small sizes of an arm
  // (Eigen's blocked routines cost more than the arithmetic here).
  bool small(Data &data, const LawInput &in) {
    pinocchio::crba(*dyn_.model, data, CRef(in.q),
                    pinocchio::Convention::LOCAL);
    const int n = static_cast<int>(d_.size());
    const Mat &M = data.M;  // its upper triangle
    for (int j = 0; j < n; ++j) {
      double pivot = M(j, j);
      for (int k = 0; k < j; ++k) pivot -= L_(j, k) * L_(j, k);
      if (!(pivot > 0.0)) return false;
      const double root = std::sqrt(pivot);
      L_(j, j) = root;
      for (int i = j + 1; i < n; ++i) {
        double x = M(j, i);
        for (int k = 0; k < j; ++k) x -= L_(i, k) * L_(j, k);
        L_(i, j) = x / root;
      }
    }
    slopes(dyn_, in.v, d_);
    double trace = 0.0;
    for (int j = 0; j < n; ++j) {
      // x = L^-1 e_j, whose entries above j are zero.
      double norm2 = 0.0;
      for (int i = j; i < n; ++i) {
        double x = (i == j) ? 1.0 : 0.0;
        for (int k = j; k < i; ++k) x -= L_(i, k) * m_[k];
        m_[i] = x / L_(i, i);
        norm2 += m_[i] * m_[i];
      }
      trace += d_[j] * norm2;
    }
    const double r = T_ * trace;
    if (!(r <= kSeriesRadius)) return false;
    terms_ = series_terms(r);
    return true;
  }

  // out = M^-1 (d * x): the product by A, two triangular solves.
  void times_a(const Vec &x, Vec &out) const {
    const int n = static_cast<int>(x.size());
    for (int i = 0; i < n; ++i) {
      double y = d_[i] * x[i];
      for (int k = 0; k < i; ++k) y -= L_(i, k) * out[k];
      out[i] = y / L_(i, i);
    }
    for (int i = n - 1; i >= 0; --i) {
      double y = out[i];
      for (int k = i + 1; k < n; ++k) y -= L_(k, i) * out[k];
      out[i] = y / L_(i, i);
    }
  }

  // out = f(TA) x by Horner's rule, f = Phi (shift 0) or beta (shift 1):
  // sum_k b_(k+shift) (TA)^k x.
  void series(int shift, const Vec &x, Vec &out) {
    out = kPhi.b[terms_ + shift] * x;
    for (int k = terms_ - 1; k >= 0; --k) {
      times_a(out, m_);
      out = kPhi.b[k + shift] * x + T_ * m_;
    }
  }

  std::unique_ptr<Acceleration> inner_;
  const Dynamics &dyn_;
  double T_;
  Linearisation lin_;
  Vec p1_, p2_, e_, de_, u_, m_, x_, d_;
  Mat L_;  // M's Cholesky factor, in the lower triangle
  int terms_ = 0;
};

// SampledData.batch_torques for one member (controllers/_sampled.py):
// the torque whose predicted output e + T/2 ė at t_k+1, by the law's
// model stepped as the plant is, meets one implicit step of the law's
// own error dynamics, with the hold-induced velocity offset J T^2/12
// estimated from the last two periods and removed.
class SampledData final : public LawTwin {
 public:
  // Newton steps on the torque and Illinois iterations, at most
  // (_sampled.MAX_NEWTON, MAX_IMPLICIT).
  static constexpr int kMaxNewton = 6;
  static constexpr int kMaxImplicit = 200;

  SampledData(std::unique_ptr<Acceleration> u, const LawSpec &spec,
              const Dynamics &dyn, double dt)
      : u_(std::move(u)), dyn_(dyn),
        model_(spec.params.plant("prediction_plant")), T_(dt),
        T2_(python_pow(dt, 2.0)), T3_(python_pow(dt, 3.0)),
        integrator_(model_.method, dyn.nq(), dyn.nv()) {
    const int nq = dyn.nq(), nv = dyn.nv();
    for (Vec *x : {&e1_, &de1_, &e2_, &de2_, &a1_, &a2_}) x->setZero(nv);
    for (Vec *x : {&e_, &de_, &off_now_, &off_next_, &v_d1_, &jerk_, &snap_,
                   &dq_, &de_m_, &e_star_, &de_star_, &y_star_, &u_cmd_,
                   &v1_, &e_p_, &de_p_, &r_, &zero_, &a_, &b_, &ga_, &gb_,
                   &x_, &gx_, &tol_, &arg_e_, &acc_, &j1_, &j2_})
      x->setZero(nv);
    for (Vec *x : {&q_d1_, &q1_}) x->setZero(nq);
    done_.assign(nv, false);
  }

  void torque(Data &data, const LawInput &in, Vec &tau) override {
    const double T = T_;
    dyn_.error(in.q, in.q_d, e_);
    de_ = in.v - in.v_d;
    hold_offset();
    reference_next(in);
    // Positions round at 1e-16 |q|: a velocity finer than that over T/2
    // cannot show in y.
    double top = 0.0;
    for (int j = 0; j < q_d1_.size(); ++j)
      top = maximum(top, std::abs(q_d1_[j]));
    const double tol = 8e-16 * (1.0 + top);
    de_m_ = de_ - off_now_;
    implicit_step(tol / T);
    y_star_ = e_star_ + (0.5 * T) * (de_star_ + off_next_);
    u_cmd_ = (in.a_d + (0.5 * T) * jerk_) + (de_star_ - (de_ - off_now_)) / T;
    for (int it = 0; it < kMaxNewton; ++it) {
      dyn_.inverse(data, in.q, in.v, u_cmd_, tau);
      q1_ = in.q;
      v1_ = in.v;
      const double h = T / model_.substeps;
      for (int s = 0; s < model_.substeps; ++s)
        integrator_.step(*model_.dyn, data, q1_, v1_, tau, h);
      dyn_.error(q1_, q_d1_, e_p_);
      de_p_ = v1_ - v_d1_;
      r_ = y_star_ - (e_p_ + (0.5 * T) * de_p_);
      bool met = true;
      for (int j = 0; j < r_.size(); ++j) met &= std::abs(r_[j]) <= tol;
      if (met) return;
      u_cmd_ = u_cmd_ + r_ / T2_;
    }
    dyn_.inverse(data, in.q, in.v, u_cmd_, tau);
  }

  // SampledData.update_state: the history one period later.
  void update(const LawInput &in) override {
    ++count_;
    e2_.swap(e1_);
    de2_.swap(de1_);
    a2_.swap(a1_);
    e1_ = e_;
    de1_ = de_;
    a1_ = in.a_d;
  }

 private:
  // _jerk: the constant jerk of the cubic through two samples.
  void jerk(const Vec &e0, const Vec &de0, const Vec &e1, const Vec &de1,
            Vec &out) const {
    out = ((6.0 * (de1 - de0)) / T2_ - (12.0 * ((e1 - e0) - T_ * de0)) / T3_)
              .eval();
  }

  // _hold_offset: J T^2/12 now and next.
  void hold_offset() {
    if (count_ == 0) {
      off_now_.setZero();
      off_next_.setZero();
      return;
    }
    jerk(e1_, de1_, e_, de_, j1_);
    if (count_ == 1) {
      off_now_ = (j1_ * T2_) / 12.0;
      off_next_ = off_now_;
      return;
    }
    jerk(e2_, de2_, e1_, de1_, j2_);
    // j1, j2 are J at the middles of the last two periods: extrapolated
    // to t_k and t_k+1.
    off_now_ = ((3.0 * j1_ - j2_) * T2_) / 24.0;
    off_next_ = ((5.0 * j1_ - 3.0 * j2_) * T2_) / 24.0;
  }

  // _reference_next: the reference at t_k+1 from the accelerations of the
  // last two samples (jerk and snap by differences).
  void reference_next(const LawInput &in) {
    const double T = T_;
    if (count_ >= 2) {
      snap_ = ((in.a_d - 2.0 * a1_) + a2_) / T2_;
      jerk_ = (in.a_d - a1_) / T + (0.5 * T) * snap_;
    } else if (count_ == 1) {
      snap_.setZero();
      jerk_ = (in.a_d - a1_) / T;
    } else {
      snap_.setZero();
      jerk_.setZero();
    }
    const auto a_d = in.a_d.array(), v_d = in.v_d.array();
    const auto J = jerk_.array(), S = snap_.array();
    dq_ = (T * (v_d + T * (a_d / 2 + T * (J / 6 + (T * S) / 24)))).matrix();
    v_d1_ = (v_d + T * (a_d + T * (J / 2 + (T * S) / 6))).matrix();
    dyn_.move(in.q_d, dq_, q_d1_);
    jerk_ = jerk_ + (0.5 * T) * snap_;  // the jerk averaged over the period
  }

  // g(x) = x - ė - T F(e + T/2 (ė + x), x), F(e, ė) = -u(e, ė, 0).
  void g(const Vec &e, const Vec &de, const Vec &x, Vec &out) {
    const double T = T_;
    arg_e_ = e + (0.5 * T) * (de + x);
    (*u_)(arg_e_, x, zero_, acc_);
    out = (x - de) - T * acc_;
  }

  // SampledData.implicit_step on (e_, de_m_): one implicit step of the
  // error dynamics by a safeguarded secant (Illinois) iteration per joint,
  // every joint iterated until all have converged.
  void implicit_step(double atol) {
    const double T = T_;
    const Vec &e = e_, &de = de_m_;
    const int nv = static_cast<int>(e.size());
    a_ = de;
    arg_e_ = e + T * de;
    (*u_)(arg_e_, de, zero_, acc_);
    b_ = de + T * acc_;
    g(e, de, a_, ga_);
    g(e, de, b_, gb_);
    for (int j = 0; j < nv; ++j)
      tol_[j] = maximum(4e-16 * (std::abs(a_[j]) + std::abs(b_[j] - a_[j])),
                        atol);
    for (int it = 0; it < kMaxImplicit; ++it) {
      bool all = true;
      for (int j = 0; j < nv; ++j) {
        done_[j] = (std::abs(gb_[j]) <= tol_[j]) ||
                   (std::abs(b_[j] - a_[j]) <= tol_[j]);
        all &= done_[j];
      }
      if (all) break;
      for (int j = 0; j < nv; ++j) {
        const double denom = gb_[j] - ga_[j];
        const double x =
            b_[j] - (gb_[j] * (b_[j] - a_[j])) / (denom != 0.0 ? denom : 1.0);
        x_[j] = done_[j] ? b_[j] : x;
      }
      g(e, de, x_, gx_);
      for (int j = 0; j < nv; ++j) {
        // Illinois: keep a bracket with g(a) g(b) <= 0.
        const bool same = std::signbit(gx_[j]) == std::signbit(gb_[j]);
        ga_[j] = same ? 0.5 * ga_[j] : gb_[j];
        a_[j] = same ? a_[j] : b_[j];
        b_[j] = x_[j];
        gb_[j] = gx_[j];
      }
    }
    for (int j = 0; j < nv; ++j)
      de_star_[j] = (std::abs(ga_[j]) < std::abs(gb_[j])) ? a_[j] : b_[j];
    e_star_ = e + (0.5 * T) * (de + de_star_);
  }

  std::unique_ptr<Acceleration> u_;
  const Dynamics &dyn_;
  const PlantSpec model_;  // a copy: the description does not outlive the build
  double T_, T2_, T3_;
  Integrator integrator_;
  // The history (_sampled.History): samples seen, e, ė and q̈_d of the
  // last two instants.
  int64_t count_ = 0;
  Vec e1_, de1_, e2_, de2_, a1_, a2_;
  // Scratch.
  Vec e_, de_, off_now_, off_next_, q_d1_, v_d1_, jerk_, snap_, dq_, de_m_,
      e_star_, de_star_, y_star_, u_cmd_, q1_, v1_, e_p_, de_p_, r_, zero_,
      a_, b_, ga_, gb_, x_, gx_, tol_, arg_e_, acc_, j1_, j2_;
  std::vector<bool> done_;
};

std::unique_ptr<LawTwin> make_sampled_damping(const LawSpec &spec,
                                              const Dynamics &dyn, double dt) {
  return std::make_unique<SampledDamping>(spec, dyn, dt);
}

template <std::unique_ptr<Acceleration> (*U)(const Parameters &, int)>
std::unique_ptr<LawTwin> make_sampled(const LawSpec &spec, const Dynamics &dyn,
                                      double dt) {
  const PlantSpec &model = spec.params.plant("prediction_plant");
  // The prediction runs on the law's own pinocchio::Data.
  if (model.dyn->model != dyn.model)
    throw std::invalid_argument("the engine's law '" + spec.name +
                                "' predicts with a model other than its "
                                "own robot's");
  return std::make_unique<SampledData>(U(spec.params, dyn.nv()), spec, dyn,
                                       dt);
}

}  // namespace

LawEntry sampled_damping_entry() {
  return {"sampled_damping", {{"inner", Kind::Law}}, false,
          make_sampled_damping, nullptr};
}

LawEntry sampled_fidc_entry() {
  return {"sampled_fidc",
          {{"Kp", Kind::Joint},
           {"Kd", Kind::Joint},
           {"a1", Kind::Joint},
           {"a2", Kind::Joint},
           {"prediction_plant", Kind::Plant}},
          false,
          make_sampled<fidc_acceleration>,
          nullptr};
}

LawEntry implicit_ctsm_entry() {
  return {"implicit_ctsm",
          {{"beta", Kind::Joint},
           {"gamma", Kind::Joint},
           {"k1", Kind::Joint},
           {"k2", Kind::Joint},
           {"r", Kind::Joint},
           {"prediction_plant", Kind::Plant}},
          false,
          make_sampled<ctsm_acceleration>,
          nullptr};
}

}  // namespace ftc
