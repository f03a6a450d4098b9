#include "member.hpp"

#include <cmath>
#include <stdexcept>

namespace ftc {

namespace {

template <class Twin>
std::unique_ptr<Twin> make_stage(const std::vector<StageEntry<Twin>> &table,
                                 const char *kind, const StageSpec &spec,
                                 const Dynamics &dyn, double dt) {
  const auto &entry = entry_named(table, kind, spec.name);
  check_parameters(spec.params, entry.params, dyn.nv());
  if ((entry.draws_per_joint > 0) != (spec.feed >= 0))
    throw std::invalid_argument(std::string("the engine's ") + kind + " '" +
                                spec.name + "' " +
                                (spec.feed >= 0 ? "draws nothing"
                                                : "reads draws") +
                                ", but was described otherwise");
  return entry.make(spec.params, dyn, dt);
}

}  // namespace

Member make_member(const MemberSpec &spec, const Dynamics &law_dyn,
                   double dt) {
  const int nv = law_dyn.nv();
  Member m;
  m.law = make_law(spec.law, law_dyn, dt);
  for (const auto &s : spec.sensors) {
    m.sensors.push_back(make_stage(sensors(), "sensor", s, law_dyn, dt));
    m.sensor_feed.push_back(s.feed);
    m.sensor_row.push_back(s.row);
  }
  if (spec.estimator)
    m.estimator =
        make_stage(estimators(), "estimator", *spec.estimator, law_dyn, dt);
  for (const auto &s : spec.actuators)
    m.actuators.push_back(make_stage(actuators(), "actuator", s, law_dyn, dt));
  for (const auto &s : spec.disturbances)
    m.disturbances.push_back(
        make_stage(disturbances(), "disturbance", s, law_dyn, dt));
  m.saturates = !spec.limit.empty();
  if (m.saturates) {
    if (spec.limit.size() != static_cast<size_t>(nv))
      throw std::invalid_argument(
          "a saturation's limit must have shape (nv,)");
    m.limit = Eigen::Map<const Vec>(spec.limit.data(), nv);
  }
  return m;
}

void control(Member &m, const Dynamics &law_dyn, Data &law_data,
             const Clock &clock, const Instant &in, bool update, Measured &y,
             Vec &tau, std::vector<uint8_t> &sat) {
  // Sensors, then the estimator: the law's state.
  const Vec *xq = &in.q, *xv = &in.v, *xw = nullptr;
  if (!m.sensors.empty() || m.estimator) {
    y.q = in.q;
    if (in.has_v) y.v = in.v;
    y.has_v = in.has_v;
    for (auto &sensor : m.sensors) sensor->measure(law_dyn, clock, y);
    xq = &y.q;
    xv = &y.v;
  }
  if (m.estimator) {
    const Estimated &x = m.estimator->estimate(
        law_dyn, law_data, clock, y, m.commanded ? &m.command : nullptr);
    xq = &x.q;
    xv = &x.v;
    if (x.has_w) xw = &x.w;
  }
  const LawInput law_in{*xq, *xv, in.q_d, in.v_d, in.a_d,
                        clock.t, clock.dt, xw};
  m.law->torque(law_data, law_in, tau);
  if (update) m.law->update(law_in);
  if (m.estimator) {
    m.command = tau;
    m.commanded = true;
  }
  for (auto &actuator : m.actuators) actuator->apply(clock, tau);
  if (m.saturates) {
    for (int j = 0; j < tau.size(); ++j) {
      const double lim = m.limit[j], x = tau[j];
      sat[j] = std::abs(x) > lim;
      tau[j] = saturate(x, -lim, lim);
    }
  }
}

}  // namespace ftc
