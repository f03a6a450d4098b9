#include "rollout.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <stdexcept>
#include <thread>
#include <vector>

namespace ftc {

namespace {

using MapVec = Eigen::Map<Vec>;

bool within(const Vec &x, double bound) {
  for (int i = 0; i < x.size(); ++i)
    if (!(std::abs(x[i]) <= bound)) return false;  // NaN fails too
  return true;
}

bool finite(const Vec &x) { return x.allFinite(); }

void put(const Block &b, int64_t row, int64_t i, const Vec &x) {
  std::copy(x.data(), x.data() + x.size(), b.at(row, i));
}

// What a thread reuses from member to member: the Data of both models and
// the scratch vectors (a pinocchio::Data costs about 17 us to build on a
// 7-DOF arm, a tenth of a member's 1 s rollout at 1 ms).
struct Scratch {
  Data law_data, plant_data;
  Integrator integrator;
  Measured y;
  Vec q, v, tau, applied, d, q_next, v_next, q_d, v_d, a_d;
  std::vector<uint8_t> sat;

  Scratch(const Dynamics &law_dyn, const PlantSpec &plant)
      : law_data(*law_dyn.model),
        plant_data(*plant.dyn->model),
        integrator(plant.method, plant.dyn->nq(), plant.dyn->nv()) {
    const int nq = plant.dyn->nq(), nv = plant.dyn->nv();
    for (Vec *x : {&q, &q_next, &q_d, &y.q}) x->resize(nq);
    for (Vec *x : {&v, &tau, &applied, &d, &v_next, &v_d, &a_d, &y.v})
      x->resize(nv);
    sat.assign(nv, 0);
  }
};

int64_t record_rows(const Chunk &c) {
  const int64_t K = c.record_every;
  return c.n_steps / K + 1 + (c.n_steps % K != 0);
}

// The record row of instant k, or -1 if k is not recorded.
int64_t row_of(const Chunk &c, int64_t k) {
  if (k % c.record_every == 0) return k / c.record_every;
  if (k == c.n_steps) return record_rows(c) - 1;
  return -1;
}

void store(const Chunk &c, int64_t row, int64_t i, const Scratch &s) {
  put(c.Q, row, i, s.q);
  put(c.V, row, i, s.v);
  put(c.TAU, row, i, s.tau);
  put(c.RQ, row, i, s.q_d);
  put(c.RV, row, i, s.v_d);
  put(c.RA, row, i, s.a_d);
  if (c.SAT)
    std::copy(s.sat.begin(), s.sat.end(),
              c.SAT + row * c.sat_s0 + i * c.sat_s1);
}

// Member i through the chunk (or its failure).
void run_member(const Chunk &c, int64_t i, Member &m, const Dynamics &law_dyn,
                const PlantSpec &plant, double dt, Scratch &s) {
  const int nq = plant.dyn->nq(), nv = plant.dyn->nv();
  s.q = MapVec(c.q + i * nq, nq);
  s.v = MapVec(c.v + i * nv, nv);
  std::fill(s.sat.begin(), s.sat.end(), 0);
  const double h = dt / plant.substeps;
  for (int64_t k = c.k0; k < c.k1; ++k) {
    const int64_t row_c = k - c.k0;
    const Clock clock{static_cast<double>(k) * dt, dt, row_c};
    s.q_d = Eigen::Map<const Vec>(c.ref_q.at(row_c, i), nq);
    s.v_d = Eigen::Map<const Vec>(c.ref_v.at(row_c, i), nv);
    s.a_d = Eigen::Map<const Vec>(c.ref_a.at(row_c, i), nv);
    control(m, law_dyn, s.law_data, clock,
            {s.q, s.v, true, s.q_d, s.v_d, s.a_d}, k < c.n_steps, s.y, s.tau,
            s.sat);
    const int64_t row = row_of(c, k);
    if (row >= 0) store(c, row, i, s);
    if (k == c.n_steps) break;
    const Vec *applied = &s.tau;
    if (!m.disturbances.empty()) {
      s.d.setZero();
      for (auto &disturbance : m.disturbances) disturbance->add(clock, s.d);
      s.applied = s.tau + s.d;
      applied = &s.applied;
    }
    bool definite = true;
    s.q_next = s.q;
    s.v_next = s.v;
    for (int step = 0; step < plant.substeps; ++step)
      definite &= s.integrator.step(*plant.dyn, s.plant_data, s.q_next,
                                    s.v_next, *applied, h);
    if (!(within(s.v_next, c.state_bound) &&
          within(s.q_next, c.state_bound))) {
      const bool inputs_finite = finite(s.q) && finite(s.v) && finite(*applied);
      c.fail_code[i] = (!definite && inputs_finite) ? 2 : 1;
      std::copy(s.q_next.data(), s.q_next.data() + nq, c.fail_q + i * nq);
      std::copy(s.v_next.data(), s.v_next.data() + nv, c.fail_v + i * nv);
      c.alive[i] = 0;
      c.last_step[i] = k;
      if (row >= 0) {
        c.n_done[i] = row + 1;
      } else {
        // Its last good instant goes in the next row, which no later
        // record instant writes for a failed member.
        const int64_t next = k / c.record_every + 1;
        store(c, next, i, s);
        c.n_done[i] = next + 1;
      }
      break;
    }
    s.q.swap(s.q_next);
    s.v.swap(s.v_next);
  }
  std::copy(s.q.data(), s.q.data() + nq, c.q + i * nq);
  std::copy(s.v.data(), s.v.data() + nv, c.v + i * nv);
}

}  // namespace

Batch::Batch(const Dynamics &law_dyn, const PlantSpec &plant, double dt,
             const std::vector<MemberSpec> &specs)
    : law_dyn_(&law_dyn), plant_(plant), dt_(dt) {
  const int nv = law_dyn.nv();
  if (plant.dyn->nq() != law_dyn.nq() || plant.dyn->nv() != nv ||
      plant.substeps < 1)
    throw std::invalid_argument(
        "the plant and the laws' robot differ in size, or substeps < 1");
  members_.reserve(specs.size());
  for (const auto &spec : specs)
    members_.push_back(make_member(spec, law_dyn, dt));
}

void Batch::run_members(const Chunk &c, int64_t i0, int64_t i1) {
  Scratch scratch(*law_dyn_, plant_);
  for (int64_t i = i0; i < i1; ++i) {
    if (!c.alive[i]) continue;
    run_member(c, i, members_[i], *law_dyn_, plant_, dt_, scratch);
  }
}

void Batch::run(const Chunk &c, int n_threads) {
  const int64_t n_members = size();
  // This chunk's draws, for the stages that read them.
  for (auto &m : members_)
    for (size_t s = 0; s < m.sensors.size(); ++s) {
      const int f = m.sensor_feed[s];
      if (f < 0) continue;
      if (f >= static_cast<int>(c.feeds.size()))
        throw std::invalid_argument("run_chunk: a stage's draws are missing");
      const Feed &feed = c.feeds[f];
      m.sensors[s]->bind(
          {feed.p + m.sensor_row[s] * feed.width, feed.members * feed.width});
    }
  n_threads = static_cast<int>(std::max<int64_t>(
      1, std::min<int64_t>(n_threads, n_members)));
  if (n_threads == 1) {
    run_members(c, 0, n_members);
    return;
  }
  // Members are handed out one at a time: a thread whose core is busy
  // with other work takes fewer, instead of holding the others up at the
  // end of the chunk (a static split waits for its slowest half).
  std::atomic<int64_t> next{0};
  auto worker = [this, &c, &next, n_members] {
    Scratch scratch(*law_dyn_, plant_);
    for (int64_t i = next++; i < n_members; i = next++)
      if (c.alive[i])
        run_member(c, i, members_[i], *law_dyn_, plant_, dt_, scratch);
  };
  std::vector<std::thread> threads;
  threads.reserve(n_threads - 1);
  for (int t = 1; t < n_threads; ++t) threads.emplace_back(worker);
  worker();
  for (auto &th : threads) th.join();
}

}  // namespace ftc
