#include "parameters.hpp"

#include <stdexcept>

namespace ftc {

const char *kind_name(Kind kind) {
  switch (kind) {
    case Kind::Joint:
      return "joint";
    case Kind::Scalar:
      return "scalar";
    case Kind::Numbers:
      return "numbers";
    case Kind::Word:
      return "word";
    case Kind::Law:
      return "law";
    case Kind::PerPeriod:
      return "per_period";
    case Kind::Plant:
      break;
  }
  return "plant";
}

namespace {

[[noreturn]] void missing(const Parameters &p, const std::string &name) {
  throw std::invalid_argument(p.owner + " reads the parameter '" + name +
                              "', which was not given");
}

}  // namespace

bool Parameters::has(const std::string &name) const {
  return numbers.count(name) || words.count(name) || laws.count(name) ||
         plants.count(name);
}

const std::vector<double> &Parameters::values(const std::string &name) const {
  const auto it = numbers.find(name);
  if (it == numbers.end()) missing(*this, name);
  return it->second;
}

Vec Parameters::joint(const std::string &name, int nv) const {
  const auto &x = values(name);
  if (x.size() != static_cast<size_t>(nv))
    throw std::invalid_argument(owner + ": the parameter '" + name +
                                "' must have shape (nv,) = (" +
                                std::to_string(nv) + ",); got " +
                                std::to_string(x.size()) + " values");
  return Eigen::Map<const Vec>(x.data(), nv);
}

double Parameters::scalar(const std::string &name) const {
  const auto &x = values(name);
  if (x.size() != 1)
    throw std::invalid_argument(owner + ": the parameter '" + name +
                                "' is one number; got " +
                                std::to_string(x.size()));
  return x[0];
}

const std::string &Parameters::word(const std::string &name) const {
  const auto it = words.find(name);
  if (it == words.end()) missing(*this, name);
  return it->second;
}

const LawSpec &Parameters::law(const std::string &name) const {
  const auto it = laws.find(name);
  if (it == laws.end()) missing(*this, name);
  return *it->second;
}

const PlantSpec &Parameters::plant(const std::string &name) const {
  const auto it = plants.find(name);
  if (it == plants.end()) missing(*this, name);
  return *it->second;
}

void check_parameters(const Parameters &given,
                      const std::vector<ParameterSpec> &specs, int nv) {
  size_t count = 0;
  for (const auto &spec : specs) {
    if (!given.has(spec.name)) {
      if (spec.optional) continue;
      missing(given, spec.name);
    }
    ++count;
    switch (spec.kind) {
      case Kind::Joint:
        given.joint(spec.name, nv);
        break;
      case Kind::Scalar:
        given.scalar(spec.name);
        break;
      case Kind::Numbers:
      case Kind::PerPeriod:
        given.values(spec.name);
        break;
      case Kind::Word:
        given.word(spec.name);
        break;
      case Kind::Law:
        given.law(spec.name);
        break;
      case Kind::Plant:
        given.plant(spec.name);
        break;
    }
  }
  const size_t total = given.numbers.size() + given.words.size() +
                       given.laws.size() + given.plants.size();
  if (total != count)
    throw std::invalid_argument(given.owner +
                                " was given a parameter its table does not "
                                "list");
}

}  // namespace ftc
