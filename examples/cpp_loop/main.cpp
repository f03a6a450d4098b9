// A 1 kHz finite-time inverse dynamics loop (Su & Zheng 2011, Eq. (7)) in
// C++ on finite_time_ctrl's library, against a plant simulated with
// Pinocchio: its forward dynamics (ABA, or CRBA and a Cholesky solve for
// mimic joints) and the classical RK4 over each period, the torque held.
//
//   cpp_loop URDF [t_final=3] [dt=0.001] [Kp=50] [Kd=25] [a1=0.5]
//            [amplitude=0.5] [frequency=2] [q0=0.2,-0.1]
//
// The reference is q_d(t) = A sin(w t) on every joint (the Python
// package's trajectories.Sinusoid about the neutral configuration). The
// torque is clipped to the URDF's effort limits. It prints the final
// tracking error q - q_d per joint [rad] and its largest magnitude.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/parsers/urdf.hpp>

#include "finite_time_ctrl/control_loop.hpp"

namespace {

using Vec = Eigen::VectorXd;
// The argument type of libpinocchio's explicit instantiations.
using CRef = Eigen::Ref<const Vec>;

std::vector<double> numbers(const std::string &text) {
  std::vector<double> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) out.push_back(std::stod(item));
  return out;
}

// The plant's joint accelerations under tau: ABA, or for a model with
// mimic joints (which ABA refuses) M(q) a = tau - h(q, v), M from CRBA.
Vec acceleration(const pinocchio::Model &model, pinocchio::Data &data,
                 const Vec &q, const Vec &v, const Vec &tau) {
  if (model.mimicking_joints.empty())
    return pinocchio::aba(model, data, CRef(q), CRef(v), CRef(tau),
                          pinocchio::Convention::WORLD);
  pinocchio::crba(model, data, CRef(q), pinocchio::Convention::LOCAL);
  data.M.triangularView<Eigen::StrictlyLower>() =
      data.M.transpose().triangularView<Eigen::StrictlyLower>();
  const Vec nle = pinocchio::nonLinearEffects(model, data, q, v);
  return data.M.llt().solve(tau - nle);
}

// The plant: one RK4 step of h [s] under the held torque tau, in place.
void rk4(const pinocchio::Model &model, pinocchio::Data &data, Vec &q, Vec &v,
         const Vec &tau, double h) {
  auto accel = [&](const Vec &qs, const Vec &vs) -> Vec {
    return acceleration(model, data, qs, vs, tau);
  };
  const Vec a1 = accel(q, v);
  const Vec v2 = v + 0.5 * h * a1;
  const Vec a2 = accel(pinocchio::integrate(model, q, 0.5 * h * v), v2);
  const Vec v3 = v + 0.5 * h * a2;
  const Vec a3 = accel(pinocchio::integrate(model, q, 0.5 * h * v2), v3);
  const Vec v4 = v + h * a3;
  const Vec a4 = accel(pinocchio::integrate(model, q, h * v3), v4);
  q = pinocchio::integrate(model, q, (h / 6.0) * (v + 2.0 * (v2 + v3) + v4));
  v = v + (h / 6.0) * (a1 + 2.0 * (a2 + a3) + a4);
}

}  // namespace

int main(int argc, char **argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s URDF [name=value ...]\n", argv[0]);
    return 2;
  }
  std::map<std::string, std::string> opt = {
      {"t_final", "3"}, {"dt", "0.001"},       {"Kp", "50"},
      {"Kd", "25"},     {"a1", "0.5"},         {"amplitude", "0.5"},
      {"frequency", "2"}, {"q0", "0.2,-0.1"}};
  for (int i = 2; i < argc; ++i) {
    const std::string arg = argv[i];
    const auto eq = arg.find('=');
    if (eq == std::string::npos || !opt.count(arg.substr(0, eq))) {
      std::fprintf(stderr, "unknown argument '%s'\n", arg.c_str());
      return 2;
    }
    opt[arg.substr(0, eq)] = arg.substr(eq + 1);
  }
  try {
    pinocchio::Model model;
    // mimic=true: a <mimic> joint follows its leader (the paper's arm has
    // one, a rotor turning at half its joint's rate), as the Python
    // package loads it.
    pinocchio::urdf::buildModel(argv[1], model, false, true);
    pinocchio::Data data(model);
    const double dt = std::stod(opt["dt"]);  // [s]
    const double t_final = std::stod(opt["t_final"]);  // [s]
    const double A = std::stod(opt["amplitude"]);  // [rad]
    const double w = std::stod(opt["frequency"]);  // [rad/s]
    const double a1 = std::stod(opt["a1"]);
    // FIDC's gains, Eq. (7): a2 = 2 a1 / (1 + a1) makes the closed loop
    // homogeneous of degree a1 - 1 (the paper's choice, FIDC's default).
    const ftc::Gains gains = {{"Kp", {std::stod(opt["Kp"])}},   // [1/s^2]
                              {"Kd", {std::stod(opt["Kd"])}},   // [1/s]
                              {"a1", {a1}},
                              {"a2", {2.0 * a1 / (1.0 + a1)}}};
    const Vec centre = pinocchio::neutral(model);
    auto reference = [&](double t, Eigen::Ref<Vec> q_d, Eigen::Ref<Vec> v_d,
                         Eigen::Ref<Vec> a_d) {
      for (int j = 0; j < model.nv; ++j) {
        const double s = std::sin(w * t), c = std::cos(w * t);
        q_d[j] = centre[j] + A * s;
        v_d[j] = A * w * c;
        a_d[j] = -A * (w * w) * s;
      }
    };
    ftc::LoopOptions options;
    options.effort_limit.assign(model.effortLimit.data(),
                                model.effortLimit.data() + model.nv);
    ftc::ControlLoop loop(model, "fidc", gains, dt, reference, options);

    const std::vector<double> q0 = numbers(opt["q0"]);
    if (static_cast<int>(q0.size()) != model.nq)
      throw std::invalid_argument("q0 needs nq values");
    Vec q = Eigen::Map<const Vec>(q0.data(), model.nq);
    Vec v = Vec::Zero(model.nv), tau(model.nv);
    const long n_steps = std::lround(t_final / dt);
    for (long k = 0; k <= n_steps; ++k) {
      loop.step(k * dt, q, v, tau);  // the torque of instant t_k
      if (k == n_steps) break;
      rk4(model, data, q, v, tau, dt);  // held over [t_k, t_k + dt)
    }
    // The error at the last instant, against the reference it was given.
    Vec e(model.nv);
    pinocchio::difference(model, loop.q_d(), q, e);
    std::printf("final tracking error at t=%.6g s [rad]:", n_steps * dt);
    for (int j = 0; j < model.nv; ++j) std::printf(" %.17g", e[j]);
    std::printf("\nlargest |q - q_d|: %.3e rad\n", e.cwiseAbs().maxCoeff());
  } catch (const std::exception &err) {
    std::fprintf(stderr, "cpp_loop: %s\n", err.what());
    return 1;
  }
  return 0;
}
