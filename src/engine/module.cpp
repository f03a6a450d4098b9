// finite_time_ctrl.engine._core: the compiled rollout engine's bindings.
//
// nanobind binds the functions (its calls cost well under a microsecond,
// which the single-state torque() needs, and its ndarray views let the
// loop write straight into the Rollout's arrays); Boost.Python, which
// Pinocchio's own bindings are made with, is used for one thing only:
// taking the C++ pinocchio::Model out of a Python pin.Model.
#include <boost/python.hpp>
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <chrono>
#include <limits>
#include <memory>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

#include "compiled.hpp"
#include "laws.hpp"
#include "loop.hpp"
#include "rollout.hpp"
#include "stages.hpp"

namespace nb = nanobind;
using namespace nb::literals;

namespace {

using Array1 = nb::ndarray<const double, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using Array2 = nb::ndarray<double, nb::ndim<2>, nb::c_contig, nb::device::cpu>;
using CArray2 = nb::ndarray<const double, nb::ndim<2>, nb::c_contig, nb::device::cpu>;
using Array3 = nb::ndarray<double, nb::ndim<3>, nb::device::cpu>;
using CArray3 = nb::ndarray<const double, nb::ndim<3>, nb::c_contig, nb::device::cpu>;

const pinocchio::Model &model_of(nb::handle obj) {
  namespace bp = boost::python;
  bp::object o{bp::handle<>(bp::borrowed(obj.ptr()))};
  bp::extract<pinocchio::Model &> model(o);
  if (!model.check())
    throw nb::type_error("expected a pinocchio.Model (pin.Model)");
  return model();
}

ftc::Vec vec(const Array1 &a) {
  return Eigen::Map<const ftc::Vec>(a.data(), static_cast<Eigen::Index>(a.shape(0)));
}

// A Robot's dynamics; keeps its pin.Model (and its compiled kernels, if
// it uses them) alive.
struct PyDynamics {
  nb::object owner, kernels_owner;
  ftc::Dynamics dyn;

  PyDynamics(nb::handle model, const Array1 &damping, const Array1 &coulomb,
             double coulomb_velocity, bool mimic)
      : owner(nb::borrow(model)) {
    dyn.model = &model_of(model);
    const auto nv = static_cast<size_t>(dyn.model->nv);
    if (damping.shape(0) != nv || coulomb.shape(0) != nv)
      throw std::invalid_argument("damping and coulomb must have shape (nv,)");
    dyn.damping = vec(damping);
    dyn.coulomb = vec(coulomb);
    dyn.coulomb_velocity = coulomb_velocity;
    dyn.has_damping = (dyn.damping.array() != 0.0).any();
    dyn.has_coulomb = (dyn.coulomb.array() != 0.0).any();
    dyn.mimic = mimic;
    dyn.euclidean = dyn.model->nq == dyn.model->nv;
  }

  // Dispatch to kernels compiled for this model (finite_time_ctrl.codegen
  // has checked them against generic Pinocchio); before any rollout uses
  // this handle.
  void use_kernels(nb::handle kernels) {
    const auto &k = nb::cast<const ftc::Kernels &>(kernels);
    if (k.nq != dyn.nq() || k.nv != dyn.nv() || (!dyn.mimic && !k.aba))
      throw std::invalid_argument(
          "use_kernels: " + k.path + " was compiled for another model");
    kernels_owner = nb::borrow(kernels);
    dyn.kernels = &k;
  }
};

using Numbers =
    nb::ndarray<const double, nb::ndim<1>, nb::c_contig, nb::device::cpu>;

// The Python objects a description refers to (Dynamics handles), kept
// alive as long as what was built from it.
using Owners = std::vector<nb::object>;

ftc::PlantSpec parse_plant(nb::handle obj, Owners &owners) {
  const auto d = nb::cast<nb::dict>(obj);
  for (const char *key : {"dynamics", "integrator", "substeps"})
    if (!d.contains(key))
      throw std::invalid_argument(std::string("a plant is described by "
                                              "dynamics, integrator and "
                                              "substeps; ") +
                                  key + " is missing");
  nb::object dynamics = d["dynamics"];
  owners.push_back(dynamics);
  ftc::PlantSpec plant;
  plant.dyn = &nb::cast<PyDynamics &>(dynamics).dyn;
  plant.method = ftc::method_named(nb::cast<std::string>(d["integrator"]));
  plant.substeps = nb::cast<int>(d["substeps"]);
  if (plant.substeps < 1)
    throw std::invalid_argument("a plant takes substeps >= 1 per period");
  return plant;
}

ftc::LawSpec parse_law(nb::handle obj, Owners &owners);

// The parameters of `owner`, read by the names and kinds of its table
// entry from `given` (name -> value); the table drives the reading, and a
// name it does not list is refused.
ftc::Parameters parse_parameters(const std::string &owner,
                                 const std::vector<ftc::ParameterSpec> &specs,
                                 const nb::dict &given, Owners &owners) {
  ftc::Parameters p;
  p.owner = owner;
  size_t used = 0;
  for (const auto &spec : specs) {
    const char *name = spec.name.c_str();
    if (!given.contains(name) || given[name].is_none()) {
      if (given.contains(name)) ++used;
      if (spec.optional) continue;
      throw std::invalid_argument(owner + " reads the parameter '" +
                                  spec.name + "', which was not given");
    }
    ++used;
    nb::handle value = given[name];
    switch (spec.kind) {
      case ftc::Kind::Joint:
      case ftc::Kind::Scalar:
      case ftc::Kind::Numbers:
      case ftc::Kind::PerPeriod: {
        Numbers a;
        if (!nb::try_cast(value, a))
          throw std::invalid_argument(owner + ": the parameter '" +
                                      spec.name +
                                      "' must be a float64 vector");
        p.numbers[spec.name].assign(a.data(), a.data() + a.shape(0));
        break;
      }
      case ftc::Kind::Word:
        p.words[spec.name] = nb::cast<std::string>(value);
        break;
      case ftc::Kind::Law:
        p.laws[spec.name] =
            std::make_shared<const ftc::LawSpec>(parse_law(value, owners));
        break;
      case ftc::Kind::Plant:
        p.plants[spec.name] =
            std::make_shared<const ftc::PlantSpec>(parse_plant(value, owners));
        break;
    }
  }
  if (used != given.size())
    throw std::invalid_argument(owner +
                                " was given a parameter its table does not "
                                "list");
  return p;
}

// {"name": ..., "parameters": {...}}: the twin's name and its parameters.
std::pair<std::string, nb::dict> named(nb::handle obj) {
  const auto d = nb::cast<nb::dict>(obj);
  if (!d.contains("name") || !d.contains("parameters"))
    throw std::invalid_argument("a stage is described by its name and its "
                                "parameters");
  return {nb::cast<std::string>(d["name"]),
          nb::cast<nb::dict>(d["parameters"])};
}

ftc::LawSpec parse_law(nb::handle obj, Owners &owners) {
  auto [name, given] = named(obj);
  const ftc::LawEntry &entry = ftc::law_named(name);
  return {name, parse_parameters("the engine's law '" + name + "'",
                                 entry.params, given, owners)};
}

template <class Twin>
ftc::StageSpec parse_stage(const std::vector<ftc::StageEntry<Twin>> &table,
                           const char *kind, nb::handle obj, Owners &owners) {
  auto [name, given] = named(obj);
  const auto &entry = ftc::entry_named(table, kind, name);
  ftc::StageSpec spec;
  spec.name = name;
  spec.params = parse_parameters(
      std::string("the engine's ") + kind + " '" + name + "'", entry.params,
      given, owners);
  const auto d = nb::cast<nb::dict>(obj);
  if (d.contains("draws")) {
    const auto where = nb::cast<std::pair<int, int64_t>>(d["draws"]);
    spec.feed = where.first;
    spec.row = where.second;
  }
  return spec;
}

template <class Twin>
std::vector<ftc::StageSpec> parse_stages(
    const std::vector<ftc::StageEntry<Twin>> &table, const char *kind,
    const nb::dict &member, const char *key, Owners &owners) {
  std::vector<ftc::StageSpec> out;
  if (!member.contains(key)) return out;
  for (nb::handle item : nb::cast<nb::list>(member[key]))
    out.push_back(parse_stage(table, kind, item, owners));
  return out;
}

// One member from its description (a dict: law, sensors, actuators,
// disturbances, saturation).
ftc::MemberSpec parse_member(nb::handle item, Owners &owners) {
  const auto d = nb::cast<nb::dict>(item);
  ftc::MemberSpec m;
  m.law = parse_law(d["law"], owners);
  m.sensors = parse_stages(ftc::sensors(), "sensor", d, "sensors", owners);
  if (d.contains("estimator") && !d["estimator"].is_none())
    m.estimator =
        parse_stage(ftc::estimators(), "estimator", d["estimator"], owners);
  m.actuators =
      parse_stages(ftc::actuators(), "actuator", d, "actuators", owners);
  m.disturbances = parse_stages(ftc::disturbances(), "disturbance", d,
                                "disturbances", owners);
  if (d.contains("saturation") && !d["saturation"].is_none()) {
    const auto lim = nb::cast<Numbers>(d["saturation"]);
    m.limit.assign(lim.data(), lim.data() + lim.shape(0));
  }
  return m;
}

// One controller's law at one state: Controller.torque on the engine.
struct PyLaw {
  Owners owners;  // the PyDynamics
  const ftc::Dynamics *dyn;
  std::unique_ptr<ftc::LawTwin> law;
  ftc::Data data;
  ftc::Vec q, v, q_d, v_d, a_d, tau;

  PyLaw(nb::handle dynamics, const std::string &name, const nb::dict &given)
      : owners{nb::borrow(dynamics)},
        dyn(&nb::cast<PyDynamics &>(dynamics).dyn),
        data(*dyn->model),
        q(dyn->nq()), v(dyn->nv()), q_d(dyn->nq()), v_d(dyn->nv()),
        a_d(dyn->nv()), tau(dyn->nv()) {
    const ftc::LawEntry &entry = ftc::law_named(name);
    if (!entry.one_state)
      throw std::invalid_argument("the engine's law '" + name +
                                  "' needs the loop's period and state; it "
                                  "has no one-state call");
    ftc::LawSpec spec{name, parse_parameters("the engine's law '" + name + "'",
                                             entry.params, given, owners)};
    law = ftc::make_law(spec, *dyn, std::numeric_limits<double>::quiet_NaN());
  }

  // Copy n float64 between `data` and a C-contiguous float64 buffer of n
  // entries, into the buffer if `to_buffer`, through the buffer protocol
  // (a tenth of the cost of a general ndarray cast, which the single-state
  // call cannot afford); false if `obj` is not such a buffer.
  static bool transfer(nb::handle obj, double *data, Py_ssize_t n,
                       bool to_buffer) {
    Py_buffer view;
    const int flags =
        PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (to_buffer ? PyBUF_WRITABLE : 0);
    if (PyObject_GetBuffer(obj.ptr(), &view, flags) != 0) {
      PyErr_Clear();
      return false;
    }
    const bool ok = view.format && view.format[0] == 'd' &&
                    view.format[1] == 0 &&
                    view.len == n * static_cast<Py_ssize_t>(sizeof(double));
    if (ok && to_buffer)
      std::copy_n(data, n, static_cast<double *>(view.buf));
    else if (ok)
      std::copy_n(static_cast<const double *>(view.buf), n, data);
    PyBuffer_Release(&view);
    return ok;
  }

  static bool read(nb::handle obj, ftc::Vec &x) {
    return transfer(obj, x.data(), x.size(), false);
  }

  // Controller.torque's fast path: the torque written into `out`; False
  // (nothing computed) if an argument is not a float64 vector of the
  // robot's size, for the checked Python path to say what is wrong.
  bool into(nb::handle q_, nb::handle v_, nb::handle q_d_, nb::handle v_d_,
            nb::handle a_d_, nb::handle z_, nb::handle out) {
    if (!(read(q_, q) && read(v_, v) && read(q_d_, q_d) && read(v_d_, v_d) &&
          read(a_d_, a_d)))
      return false;
    ftc::Vec *z = law->integral();
    if (z_.is_none()) {
      if (z) z->setZero();
    } else if (!z || !read(z_, *z)) {
      return false;
    }
    const ftc::LawInput in{q, v, q_d, v_d, a_d, 0.0,
                           std::numeric_limits<double>::quiet_NaN()};
    law->torque(data, in, tau);
    return transfer(out, tau.data(), tau.size(), true);
  }
};

ftc::Block block(Array3 &a) {
  return {a.data(), a.stride(0), a.stride(1)};
}

ftc::Block ref_block(const CArray3 &a) {
  // A reference shared by every member has one member column.
  return {const_cast<double *>(a.data()), a.stride(0),
          a.shape(1) == 1 ? 0 : a.stride(1)};
}

// A rollout's members on the engine, built once: the twins of each
// member's law and stages, read by name from its description (a dict:
// law, sensors, estimator (None: the identity), actuators, disturbances,
// saturation), and their state,
// kept from chunk to chunk.
struct PyBatch {
  Owners owners;
  std::unique_ptr<ftc::Batch> batch;
  size_t nq, nv;

  PyBatch(nb::handle law_dynamics, const nb::dict &plant, double dt,
          const nb::list &members) {
    owners.push_back(nb::borrow(law_dynamics));
    const ftc::Dynamics &law_dyn = nb::cast<PyDynamics &>(law_dynamics).dyn;
    const ftc::PlantSpec plant_spec = parse_plant(plant, owners);
    std::vector<ftc::MemberSpec> specs;
    specs.reserve(members.size());
    for (nb::handle item : members) specs.push_back(parse_member(item, owners));
    batch = std::make_unique<ftc::Batch>(law_dyn, plant_spec, dt, specs);
    nq = law_dyn.nq();
    nv = law_dyn.nv();
  }

  void run_chunk(Array2 q, Array2 v, CArray3 ref_q, CArray3 ref_v,
                 CArray3 ref_a, const nb::list &feeds, int64_t k0, int64_t k1,
                 int64_t n_steps, double state_bound, int64_t record_every,
                 Array3 Q, Array3 V, Array3 TAU, Array3 RQ, Array3 RV,
                 Array3 RA,
                 std::optional<nb::ndarray<uint8_t, nb::ndim<3>>> SAT,
                 nb::ndarray<uint8_t, nb::ndim<1>, nb::c_contig> alive,
                 nb::ndarray<int64_t, nb::ndim<1>, nb::c_contig> n_done,
                 nb::ndarray<int64_t, nb::ndim<1>, nb::c_contig> last_step,
                 nb::ndarray<int8_t, nb::ndim<1>, nb::c_contig> fail_code,
                 Array2 fail_q, Array2 fail_v, int n_threads) {
    const int64_t n = batch->size();
    const auto rows = static_cast<size_t>(k1 - k0);
    if (q.shape(0) != static_cast<size_t>(n) || q.shape(1) != nq ||
        v.shape(0) != static_cast<size_t>(n) || v.shape(1) != nv ||
        ref_q.shape(0) != rows || ref_q.shape(2) != nq ||
        ref_v.shape(2) != nv || ref_a.shape(2) != nv || record_every < 1 ||
        alive.shape(0) != static_cast<size_t>(n))
      throw std::invalid_argument("run_chunk: inconsistent array shapes");
    ftc::Chunk c{};
    for (nb::handle f : feeds) {
      const auto a = nb::cast<CArray3>(f);
      if (a.shape(0) != rows)
        throw std::invalid_argument("run_chunk: draws of another chunk");
      c.feeds.push_back({a.data(), static_cast<int64_t>(a.shape(1)),
                         static_cast<int64_t>(a.shape(2))});
    }
    c.q = q.data();
    c.v = v.data();
    c.ref_q = ref_block(ref_q);
    c.ref_v = ref_block(ref_v);
    c.ref_a = ref_block(ref_a);
    c.k0 = k0;
    c.k1 = k1;
    c.n_steps = n_steps;
    c.state_bound = state_bound;
    c.record_every = record_every;
    c.Q = block(Q);
    c.V = block(V);
    c.TAU = block(TAU);
    c.RQ = block(RQ);
    c.RV = block(RV);
    c.RA = block(RA);
    c.SAT = SAT ? SAT->data() : nullptr;
    c.sat_s0 = SAT ? SAT->stride(0) : 0;
    c.sat_s1 = SAT ? SAT->stride(1) : 0;
    c.alive = alive.data();
    c.n_done = n_done.data();
    c.last_step = last_step.data();
    c.fail_code = fail_code.data();
    c.fail_q = fail_q.data();
    c.fail_v = fail_v.data();
    nb::gil_scoped_release release;
    batch->run(c, n_threads);
  }
};

// One member stepped an instant at a time (finite_time_ctrl.ControlLoop
// on the engine): the arrays are read and written through the buffer
// protocol, as PyLaw's, and the call returns a small int, so a step makes
// no Python object at all.
struct PyLoop {
  Owners owners;
  std::unique_ptr<ftc::Loop> loop;
  std::vector<nb::object> draws;  // the bound draws, kept alive
  ftc::Vec q, v;

  PyLoop(nb::handle law_dynamics, nb::handle member, double dt) {
    owners.push_back(nb::borrow(law_dynamics));
    const ftc::Dynamics &dyn = nb::cast<PyDynamics &>(law_dynamics).dyn;
    loop = std::make_unique<ftc::Loop>(dyn, parse_member(member, owners), dt);
    q.setZero(dyn.nq());
    v.setZero(dyn.nv());
  }

  // Step the instant of t with the reference of the table: 0 done (tau
  // written into `out`, the clipped entries into `sat` unless it is
  // None); otherwise nothing is changed and the code says why, for the
  // checked Python path to name the culprit: 1 q, 2 v (not finite, or not
  // a float64 vector of the robot's size), 3 out, 4 sat, and ftc::Refused's
  // 5 to 8 (t, the reference table, the draws).
  int step(double t, nb::handle q_, nb::handle v_, nb::handle out,
           nb::handle sat) {
    if (!read_vector(q_, q)) return 1;
    const bool has_v = !v_.is_none();
    if (has_v && !read_vector(v_, v)) return 2;
    Py_buffer tau_view, sat_view;
    if (!writable(out, tau_view, 'd', v.size() * sizeof(double))) return 3;
    const Released tau_release{&tau_view};
    const bool with_sat = !sat.is_none();
    if (with_sat && !writable(sat, sat_view, '?', v.size())) return 4;
    const Released sat_release{with_sat ? &sat_view : nullptr};
    return static_cast<int>(loop->step(
        t, q.data(), has_v ? v.data() : nullptr,
        static_cast<double *>(tau_view.buf),
        with_sat ? static_cast<uint8_t *>(sat_view.buf) : nullptr));
  }

  // A one-dimensional C-contiguous float64 buffer of x's size into x.
  static bool read_vector(nb::handle obj, ftc::Vec &x) {
    Py_buffer view;
    if (PyObject_GetBuffer(obj.ptr(), &view,
                           PyBUF_C_CONTIGUOUS | PyBUF_FORMAT) != 0) {
      PyErr_Clear();
      return false;
    }
    const Released release{&view};
    const bool ok = view.ndim == 1 && view.format &&
                    view.format[0] == 'd' && view.format[1] == 0 &&
                    view.len == static_cast<Py_ssize_t>(x.size() *
                                                        sizeof(double));
    if (ok)
      std::copy_n(static_cast<const double *>(view.buf), x.size(), x.data());
    return ok;
  }

  // Releases a buffer view when it goes out of scope.
  struct Released {
    Py_buffer *view;
    ~Released() {
      if (view) PyBuffer_Release(view);
    }
  };

  static bool writable(nb::handle obj, Py_buffer &view, char format,
                       size_t bytes) {
    if (PyObject_GetBuffer(obj.ptr(), &view,
                           PyBUF_C_CONTIGUOUS | PyBUF_FORMAT |
                               PyBUF_WRITABLE) != 0) {
      PyErr_Clear();
      return false;
    }
    const bool ok = view.ndim == 1 && view.format &&
                    view.format[0] == format && view.format[1] == 0 &&
                    view.len == static_cast<Py_ssize_t>(bytes);
    if (!ok) PyBuffer_Release(&view);
    return ok;
  }

  void set_reference(CArray2 q_d, CArray2 v_d, CArray2 a_d, int64_t k0) {
    const auto rows = q_d.shape(0);
    if (q_d.shape(1) != static_cast<size_t>(loop->nq()) ||
        v_d.shape(0) != rows || a_d.shape(0) != rows ||
        v_d.shape(1) != static_cast<size_t>(loop->nv()) ||
        a_d.shape(1) != static_cast<size_t>(loop->nv()))
      throw std::invalid_argument("set_reference: inconsistent shapes");
    loop->set_reference(q_d.data(), v_d.data(), a_d.data(),
                        static_cast<int64_t>(rows), k0);
  }

  void bind(int feed, nb::object z) {
    const auto a = nb::cast<CArray2>(z);
    if (feed >= static_cast<int>(draws.size())) draws.resize(feed + 1);
    draws[feed] = z;
    loop->bind(feed, a.data(), static_cast<int64_t>(a.shape(1)),
               static_cast<int64_t>(a.shape(0)));
  }
};

// A table's parameters for Python: [(name, kind, optional), ...].
nb::list parameter_list(const std::vector<ftc::ParameterSpec> &specs) {
  nb::list out;
  for (const auto &p : specs)
    out.append(nb::make_tuple(p.name, ftc::kind_name(p.kind), p.optional));
  return out;
}

template <class Twin>
nb::dict stage_entries(const std::vector<ftc::StageEntry<Twin>> &table) {
  nb::dict out;
  for (const auto &entry : table) {
    nb::dict e;
    e["parameters"] = parameter_list(entry.params);
    e["draws_per_joint"] = entry.draws_per_joint;
    out[entry.name.c_str()] = e;
  }
  return out;
}

// The yardstick: the Pinocchio calls of a rollout alone, the law's (one
// RNEA; with `coriolis`, CFPD+'s computeCoriolisMatrix too) and, per
// substep, four ABA (CRBA and NLE for mimic joints) at the recorded states
// (N = 1). Returns seconds.
double time_bare_calls(PyDynamics &dynamics, CArray2 Q, CArray2 V,
                       int substeps, bool coriolis) {
  const auto &dyn = dynamics.dyn;
  ftc::Data data(*dyn.model);
  const auto steps = static_cast<Eigen::Index>(Q.shape(0));
  const int nq = dyn.nq(), nv = dyn.nv();
  ftc::Vec q(nq), v(nv), a(nv), t(nv), out(nv);
  a.setZero();
  volatile double sink = 0.0;  // keeps the calls from being optimised out
  nb::gil_scoped_release release;
  const auto start = std::chrono::steady_clock::now();
  for (Eigen::Index k = 0; k < steps; ++k) {
    q = Eigen::Map<const ftc::Vec>(Q.data() + k * nq, nq);
    v = Eigen::Map<const ftc::Vec>(V.data() + k * nv, nv);
    t = pinocchio::rnea(*dyn.model, data, ftc::CRef(q), ftc::CRef(v),
                        ftc::CRef(a));
    if (coriolis) {
      pinocchio::computeCoriolisMatrix(*dyn.model, data, q, v);
      sink += data.C(0, 0);
    }
    for (int s = 0; s < 4 * substeps; ++s) {
      if (dyn.mimic) {
        // aba refuses mimic joints: the plant's CRBA and NLE instead.
        pinocchio::crba(*dyn.model, data, ftc::CRef(q),
                        pinocchio::Convention::LOCAL);
        out = pinocchio::nonLinearEffects(*dyn.model, data, q, v);
      } else {
        out = pinocchio::aba(*dyn.model, data, ftc::CRef(q), ftc::CRef(v),
                             ftc::CRef(t), pinocchio::Convention::WORLD);
      }
      sink += out[0];
    }
  }
  const auto stop = std::chrono::steady_clock::now();
  return std::chrono::duration<double>(stop - start).count();
}

}  // namespace

NB_MODULE(_core, m) {
  m.doc() = "The compiled rollout engine of finite_time_ctrl";
  m.attr("PINOCCHIO_VERSION") = FTC_PINOCCHIO_VERSION;
  nb::class_<PyDynamics>(m, "Dynamics")
      .def(nb::init<nb::handle, const Array1 &, const Array1 &, double, bool>(),
           "model"_a, "damping"_a, "coulomb"_a, "coulomb_velocity"_a,
           "mimic"_a)
      .def("use_kernels", &PyDynamics::use_kernels, "kernels"_a);
  nb::class_<PyLaw>(m, "Law")
      .def(nb::init<nb::handle, const std::string &, const nb::dict &>(),
           "dynamics"_a, "name"_a, "parameters"_a)
      .def("into", &PyLaw::into, "q"_a, "v"_a, "q_d"_a, "v_d"_a, "a_d"_a,
           "state"_a.none(), "out"_a);
  nb::class_<PyBatch>(m, "Batch")
      .def(nb::init<nb::handle, const nb::dict &, double, const nb::list &>(),
           "law_dynamics"_a, "plant"_a, "dt"_a, "members"_a)
      .def("run_chunk", &PyBatch::run_chunk);
  nb::class_<PyLoop>(m, "Loop")
      .def(nb::init<nb::handle, nb::handle, double>(), "law_dynamics"_a,
           "member"_a, "dt"_a)
      .def("step", &PyLoop::step, "t"_a, "q"_a, "v"_a.none(), "out"_a,
           "sat"_a.none())
      .def("instant", [](PyLoop &l, double t) { return l.loop->instant(t); })
      .def("set_reference", &PyLoop::set_reference, "q_d"_a, "v_d"_a,
           "a_d"_a, "k0"_a)
      .def("bind", &PyLoop::bind, "feed"_a, "draws"_a)
      .def("reset", [](PyLoop &l) { l.loop->reset(); })
      .def_prop_ro("started", [](PyLoop &l) { return l.loop->started(); })
      .def_prop_ro("last", [](PyLoop &l) { return l.loop->last(); })
      .def_prop_ro("missed", [](PyLoop &l) { return l.loop->missed(); })
      .def_prop_ro("draws", [](PyLoop &l) { return l.loop->draws(); });
  m.def(
      "law_table",
      [] {
        nb::dict out;
        for (const auto &entry : ftc::laws()) {
          nb::dict e;
          e["parameters"] = parameter_list(entry.params);
          e["one_state"] = entry.one_state;
          e["computed_torque"] = entry.acceleration != nullptr;
          out[entry.name.c_str()] = e;
        }
        return out;
      },
      "Every law the engine has: name -> its parameters (name, kind, "
      "optional), whether it has a one-state call and whether it is a "
      "computed-torque law");
  m.def(
      "stage_table",
      [] {
        nb::dict out;
        out["sensor"] = stage_entries(ftc::sensors());
        out["estimator"] = stage_entries(ftc::estimators());
        out["actuator"] = stage_entries(ftc::actuators());
        out["disturbance"] = stage_entries(ftc::disturbances());
        return out;
      },
      "Every stage the engine has, by kind: name -> its parameters (name, "
      "kind, optional) and its random draws per velocity and instant");
  m.def(
      "integrator_names",
      [] {
        std::vector<std::string> out;
        for (const auto &entry : ftc::integrators()) out.push_back(entry.first);
        return out;
      },
      "Every integrator the engine has, by name");
  m.def("time_bare_calls", &time_bare_calls, "dynamics"_a, "Q"_a, "V"_a,
        "substeps"_a, "coriolis"_a = false);
  ftc::bind_compiled(m, [](nb::handle model) -> const void * {
    return &model_of(model);
  });
}
