// The parameters of one stage, read by name.
//
// Every stage twin (a law, a sensor, an actuator, a disturbance) is found
// in its kind's table by the name its Python class declares
// (`engine_name`), and the table entry lists the parameters it reads: for
// each, its name (the attribute of the Python object that holds it) and
// its kind. finite_time_ctrl._compiled_loop reads those attributes by
// those names and passes them as a dict; nothing is passed by position and
// no stage is known by a number. The entries are the one definition both
// sides read (the engine's stage_table() and law_table()).
#pragma once

#include <cstddef>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace ftc {

using Vec = Eigen::VectorXd;

// What a parameter is, as Python gives it.
enum class Kind {
  Joint,    // one float per velocity, (nv,); a scalar is broadcast
  Scalar,   // one float
  Numbers,  // float64 values of any count (an array, flattened)
  Word,     // a string (a TorqueDisturbance's kind)
  Law,      // another law (what a wrapper wraps)
  Plant,    // a plant (the model a sampled-data law predicts with)
  // float64 values (flattened) of the stage's method of that name called
  // at the loop's period: constants a stage derives from T, made once
  // per rollout by the Python stage itself (an observer's gains).
  PerPeriod,
};

// The names Python reads Kind by (finite_time_ctrl._compiled_loop).
const char *kind_name(Kind kind);

struct ParameterSpec {
  std::string name;
  Kind kind;
  bool optional = false;  // None in Python: not given
};

struct LawSpec;
struct PlantSpec;

// One stage's parameters, by name, as Python gave them.
struct Parameters {
  std::string owner;  // "the sensor 'noise'", for messages
  std::map<std::string, std::vector<double>> numbers;
  std::map<std::string, std::string> words;
  std::map<std::string, std::shared_ptr<const LawSpec>> laws;
  std::map<std::string, std::shared_ptr<const PlantSpec>> plants;

  bool has(const std::string &name) const;
  // The values of a Numbers, Joint or Scalar parameter; std::invalid_argument
  // names the owner and the parameter if it was not given.
  const std::vector<double> &values(const std::string &name) const;
  // A Joint parameter as a vector (nv,).
  Vec joint(const std::string &name, int nv) const;
  // A Scalar parameter.
  double scalar(const std::string &name) const;
  const std::string &word(const std::string &name) const;
  const LawSpec &law(const std::string &name) const;
  const PlantSpec &plant(const std::string &name) const;
};

// Throw std::invalid_argument unless `given` holds every parameter of
// `specs` of the right size (nv for Joint, 1 for Scalar), and only those.
void check_parameters(const Parameters &given,
                      const std::vector<ParameterSpec> &specs, int nv);

}  // namespace ftc
