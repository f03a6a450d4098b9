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
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <chrono>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

#include "laws.hpp"
#include "rollout.hpp"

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

// Append the gains of `entry`, read by name from `gains` (name -> (nv,)
// float64 array), to `out`; std::invalid_argument names a missing or
// misshapen gain.
void pack_gains(const ftc::LawEntry &entry, const nb::dict &gains, size_t nv,
                std::vector<double> &out) {
  for (const auto &name : entry.params) {
    if (!gains.contains(name.c_str()))
      throw std::invalid_argument("the engine's law '" + entry.name +
                                  "' reads the gain '" + name +
                                  "', which was not given");
    const auto a = nb::cast<Array1>(gains[name.c_str()]);
    if (a.shape(0) != nv)
      throw std::invalid_argument("the gain '" + name + "' of law '" +
                                  entry.name + "' must have shape (nv,)");
    out.insert(out.end(), a.data(), a.data() + nv);
  }
}

// A Robot's dynamics; keeps its pin.Model alive.
struct PyDynamics {
  nb::object owner;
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
};

// One controller's law at one state: Controller.torque on the engine.
struct PyLaw {
  nb::object owner;  // the PyDynamics
  const ftc::Dynamics *dyn;
  const ftc::LawEntry &law;
  std::vector<double> gains;  // in the order of law.params
  ftc::Data data;
  ftc::Work work;
  ftc::Vec q, v, q_d, v_d, a_d, z, tau;

  PyLaw(nb::handle dynamics, const std::string &name, const nb::dict &gains_)
      : owner(nb::borrow(dynamics)),
        dyn(&nb::cast<PyDynamics &>(dynamics).dyn),
        law(ftc::law_named(name)),
        data(*dyn->model),
        work(dyn->nv()),
        q(dyn->nq()), v(dyn->nv()), q_d(dyn->nq()), v_d(dyn->nv()),
        a_d(dyn->nv()), z(ftc::Vec::Zero(dyn->nv())), tau(dyn->nv()) {
    pack_gains(law, gains_, static_cast<size_t>(dyn->nv()), gains);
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
    if (z_.is_none())
      z.setZero();
    else if (!read(z_, z))
      return false;
    const ftc::Gains g{gains.data(), dyn->nv()};
    law.torque(*dyn, data, g, z, q, v, q_d, v_d, a_d, work, tau);
    return transfer(out, tau.data(), tau.size(), true);
  }
};

// The laws of a batch, built once per rollout: each member's law by name
// and its gains by name.
ftc::Members make_members(PyDynamics &dynamics,
                          const std::vector<std::string> &names,
                          const std::vector<nb::dict> &gains) {
  if (names.size() != gains.size())
    throw std::invalid_argument("one law name and one gains table per member");
  const auto nv = static_cast<size_t>(dynamics.dyn.nv());
  ftc::Members m;
  m.entry.reserve(names.size());
  m.offset.reserve(names.size());
  for (size_t i = 0; i < names.size(); ++i) {
    const ftc::LawEntry &entry = ftc::law_named(names[i]);
    m.entry.push_back(&entry);
    m.offset.push_back(m.gains.size());
    pack_gains(entry, gains[i], nv, m.gains);
  }
  return m;
}

ftc::Block block(Array3 &a) {
  return {a.data(), a.stride(0), a.stride(1)};
}

ftc::Block ref_block(const CArray3 &a) {
  // A reference shared by every member has one member column.
  return {const_cast<double *>(a.data()), a.stride(0),
          a.shape(1) == 1 ? 0 : a.stride(1)};
}

void run_chunk(PyDynamics &law_dyn, PyDynamics &plant_dyn,
               const ftc::Members &members, Array2 q, Array2 v, Array2 z,
               CArray3 ref_q, CArray3 ref_v, CArray3 ref_a, int64_t k0,
               int64_t k1, int64_t n_steps, double dt, int substeps,
               const std::string &integrator,
               std::optional<Array1> limit, double state_bound,
               int64_t record_every, Array3 Q, Array3 V, Array3 TAU,
               Array3 RQ, Array3 RV, Array3 RA,
               std::optional<nb::ndarray<uint8_t, nb::ndim<3>>> SAT,
               nb::ndarray<uint8_t, nb::ndim<1>, nb::c_contig> alive,
               nb::ndarray<int64_t, nb::ndim<1>, nb::c_contig> n_done,
               nb::ndarray<int64_t, nb::ndim<1>, nb::c_contig> last_step,
               nb::ndarray<int8_t, nb::ndim<1>, nb::c_contig> fail_code,
               Array2 fail_q, Array2 fail_v, int n_threads) {
  const int64_t n = static_cast<int64_t>(q.shape(0));
  const size_t nq = plant_dyn.dyn.nq(), nv = plant_dyn.dyn.nv();
  if (q.shape(1) != nq || v.shape(1) != nv || z.shape(1) != nv ||
      members.entry.size() != static_cast<size_t>(n) ||
      static_cast<size_t>(law_dyn.dyn.nv()) != nv ||
      static_cast<size_t>(law_dyn.dyn.nq()) != nq ||
      ref_q.shape(0) != static_cast<size_t>(k1 - k0) ||
      ref_q.shape(2) != nq || ref_v.shape(2) != nv || ref_a.shape(2) != nv ||
      (limit && limit->shape(0) != nv) || substeps < 1 || record_every < 1)
    throw std::invalid_argument("run_chunk: inconsistent array shapes");
  ftc::Rollout r{};
  r.law_dyn = &law_dyn.dyn;
  r.plant_dyn = &plant_dyn.dyn;
  r.members = &members;
  r.q = q.data();
  r.v = v.data();
  r.z = z.data();
  r.ref_q = ref_block(ref_q);
  r.ref_v = ref_block(ref_v);
  r.ref_a = ref_block(ref_a);
  r.k0 = k0;
  r.k1 = k1;
  r.n_steps = n_steps;
  r.dt = dt;
  r.substeps = substeps;
  r.method = ftc::method_named(integrator);
  r.limit = limit ? limit->data() : nullptr;
  r.state_bound = state_bound;
  r.record_every = record_every;
  r.Q = block(Q);
  r.V = block(V);
  r.TAU = block(TAU);
  r.RQ = block(RQ);
  r.RV = block(RV);
  r.RA = block(RA);
  r.SAT = SAT ? SAT->data() : nullptr;
  r.sat_s0 = SAT ? SAT->stride(0) : 0;
  r.sat_s1 = SAT ? SAT->stride(1) : 0;
  r.alive = alive.data();
  r.n_done = n_done.data();
  r.last_step = last_step.data();
  r.fail_code = fail_code.data();
  r.fail_q = fail_q.data();
  r.fail_v = fail_v.data();
  nb::gil_scoped_release release;
  ftc::run(r, n, n_threads);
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
           "mimic"_a);
  nb::class_<ftc::Members>(m, "Members");
  m.def("members", &make_members, "dynamics"_a, "names"_a, "gains"_a,
        "The laws of a batch: each member's law and gains, by name");
  nb::class_<PyLaw>(m, "Law")
      .def(nb::init<nb::handle, const std::string &, const nb::dict &>(),
           "dynamics"_a, "name"_a, "gains"_a)
      .def("into", &PyLaw::into, "q"_a, "v"_a, "q_d"_a, "v_d"_a, "a_d"_a,
           "state"_a.none(), "out"_a);
  m.def("run_chunk", &run_chunk);
  m.def(
      "law_table",
      [] {
        nb::dict out;
        for (const auto &entry : ftc::laws()) {
          nb::list params;
          for (const auto &p : entry.params) params.append(p);
          out[entry.name.c_str()] = params;
        }
        return out;
      },
      "Every law the engine has: name -> the gains it reads, by name");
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
}
