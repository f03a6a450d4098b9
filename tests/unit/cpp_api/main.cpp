// Each case of ftc::ControlLoop's contract on one line, "name: outcome",
// for tests/unit/test_cpp_control_loop_api.py to check: the refusals
// (std::invalid_argument's message), and values to compare with Python.
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>

#include <pinocchio/parsers/urdf.hpp>

#include "finite_time_ctrl/control_loop.hpp"

namespace {

using Vec = Eigen::VectorXd;

void zero(double, Eigen::Ref<Vec> q_d, Eigen::Ref<Vec> v_d,
          Eigen::Ref<Vec> a_d) {
  q_d.setZero();
  v_d.setZero();
  a_d.setZero();
}

// q_d = t on every joint: what the last reference was is readable.
void ramp(double t, Eigen::Ref<Vec> q_d, Eigen::Ref<Vec> v_d,
           Eigen::Ref<Vec> a_d) {
  q_d.setConstant(t);
  v_d.setZero();
  a_d.setZero();
}

void refused(const char *name, const std::function<void()> &f) {
  try {
    f();
    std::printf("%s: accepted\n", name);
  } catch (const std::invalid_argument &err) {
    std::printf("%s: refused: %s\n", name, err.what());
  }
}

}  // namespace

int main(int argc, char **argv) {
  if (argc != 2) return 2;
  pinocchio::Model model;
  pinocchio::urdf::buildModel(argv[1], model, false, true);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const ftc::Gains fidc = {
      {"Kp", {50.0}}, {"Kd", {25.0}}, {"a1", {0.5}}, {"a2", {2.0 / 3.0}}};
  const double dt = 1e-3;
  refused("unknown law", [&] { ftc::ControlLoop(model, "fidcx", fidc, dt, zero); });
  refused("wrapping law",
          [&] { ftc::ControlLoop(model, "sampled_fidc", fidc, dt, zero); });
  refused("unknown gain", [&] {
    ftc::ControlLoop(model, "idc", {{"Kp", {1.0}}, {"Kq", {1.0}}}, dt, zero);
  });
  refused("missing gain", [&] {
    ftc::ControlLoop(model, "fidc", {{"Kp", {50.0}}, {"Kd", {25.0}}, {"a1", {0.5}}},
                     dt, zero);
  });
  refused("gain size", [&] {
    ftc::ControlLoop(model, "idc", {{"Kp", {1.0, 2.0, 3.0}}, {"Kd", {1.0}}},
                     dt, zero);
  });
  refused("zero dt", [&] { ftc::ControlLoop(model, "fidc", fidc, 0.0, zero); });
  refused("negative limit", [&] {
    ftc::LoopOptions options;
    options.effort_limit = {1.0, -1.0};
    ftc::ControlLoop(model, "fidc", fidc, dt, zero, options);
  });

  ftc::ControlLoop loop(model, "fidc", fidc, dt, zero);
  Vec q(2), v(2), tau(2);
  q << 0.3, -0.2;
  v << 0.1, 0.05;
  refused("q size", [&] { loop.step(0.0, Vec::Zero(3), v, tau); });
  refused("tau size", [&] {
    Vec out(3);
    loop.step(0.0, q, v, out);
  });
  refused("q nan", [&] { loop.step(0.0, Vec(Eigen::Vector2d(0.0, nan)), v, tau); });
  refused("v inf", [&] {
    loop.step(0.0, q, Vec(Eigen::Vector2d(HUGE_VAL, 0.0)), tau);
  });
  refused("t nan", [&] { loop.step(nan, q, v, tau); });
  loop.step(0.010, q, v, tau);
  std::printf("torque: %.17g %.17g\n", tau[0], tau[1]);
  refused("t again", [&] { loop.step(0.0104, q, v, tau); });
  refused("t back", [&] { loop.step(0.005, q, v, tau); });
  loop.step(0.013, q, v, tau);
  std::printf("missed: %ld\n", loop.missed());
  loop.reset();
  refused("t after reset", [&] { loop.step(0.0, q, v, tau); });
  std::printf("missed after reset: %ld\n", loop.missed());
  ftc::ControlLoop timed(model, "idc", {{"Kp", {1.0}}, {"Kd", {1.0}}}, dt,
                         ramp);
  timed.step(0.020, q, v, tau);
  refused("refused step", [&] { timed.step(0.021, Vec::Zero(2) * nan, v, tau); });
  refused("early step", [&] { timed.step(0.019, q, v, tau); });
  std::printf("q_d after refusals: %.17g\n", timed.q_d()[0]);
  std::string laws;
  for (const auto &name : ftc::ControlLoop::laws()) laws += " " + name;
  std::printf("laws:%s\n", laws.c_str());
  return 0;
}
