// finite_time_ctrl's control loop in C++: one robot's law (and final
// saturation) stepped once per control period inside your own loop.
//
// The same law twins the Python package's compiled engine runs (the
// finite-time inverse dynamics controller of Su & Zheng (2011), Eq. (7),
// and the other built-in laws), compiled once into libfinite_time_ctrl,
// which the Python package ships and links its own module against. Find it
// with CMake:
//
//   cmake -DCMAKE_PREFIX_PATH="$(python -m finite_time_ctrl.cmake_dir)" ..
//   find_package(finite_time_ctrl CONFIG REQUIRED)
//   target_link_libraries(app PRIVATE finite_time_ctrl::control_loop)
//
// Build your program with the flags the library was built with (no
// -march=native): Eigen's alignment must agree with libpinocchio's.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <pinocchio/multibody/model.hpp>

namespace ftc {

// The reference at time t [s]: write q_d (nq,), v_d (nv,), a_d (nv,).
using ReferenceFunction = std::function<void(
    double t, Eigen::Ref<Eigen::VectorXd> q_d, Eigen::Ref<Eigen::VectorXd> v_d,
    Eigen::Ref<Eigen::VectorXd> a_d)>;

// Gains by the names of the Python law's attributes (FIDC: Kp, Kd, a1,
// a2), each one value per velocity (nv,) or one value for all.
using Gains = std::map<std::string, std::vector<double>>;

struct LoopOptions {
  // The final saturation's effort limits [N m], (nv,), or empty: none.
  // An entry 0 (a URDF's effort="0": unset) or inf is not clipped, as in
  // the Python package's actuators.Saturation.
  std::vector<double> effort_limit;
  // The law's model of viscous damping [N m s/rad] and Coulomb friction
  // [N m], (nv,); empty: the model's own (model.damping, model.friction),
  // as finite_time_ctrl.Robot reads them.
  std::vector<double> damping, coulomb_friction;
  // Regularisation velocity of the Coulomb friction model [rad/s].
  double coulomb_velocity = 1e-2;
};

// One robot's law at period dt, stepped once per control instant.
//
// step() allocates nothing: every buffer is sized at construction. The
// instant of a call is k = round(t / dt) (halves to even), at t_k = k dt,
// which the law and the reference see; t must advance by at least one
// period from call to call (a call that skips instants steps the law
// once: missed() counts them). Errors are std::invalid_argument naming
// the culprit; a refused call changes nothing.
class ControlLoop {
 public:
  // `law` is the engine's name of a law ("fidc", "idc", "ctsm", "cfpd",
  // "pid"; laws() lists them); the model is copied.
  ControlLoop(const pinocchio::Model &model, const std::string &law,
              const Gains &gains, double dt, ReferenceFunction reference,
              const LoopOptions &options = {});
  ~ControlLoop();
  ControlLoop(ControlLoop &&) noexcept;
  ControlLoop &operator=(ControlLoop &&) noexcept;

  // The torque [N m] of the instant t [s] at the measured q (nq,) and
  // v (nv,), written into tau_out (nv,).
  void step(double t, const Eigen::Ref<const Eigen::VectorXd> &q,
            const Eigen::Ref<const Eigen::VectorXd> &v,
            Eigen::Ref<Eigen::VectorXd> tau_out);

  // The law's state (an integral, a history) back to its start; the next
  // step may have any t.
  void reset();

  int nq() const;
  int nv() const;
  double dt() const;
  // The reference of the last instant.
  const Eigen::VectorXd &q_d() const;
  const Eigen::VectorXd &v_d() const;
  const Eigen::VectorXd &a_d() const;
  // The instants skipped so far: calls whose t passed more than one period.
  long missed() const;

  // The laws a ControlLoop can run.
  static std::vector<std::string> laws();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ftc
