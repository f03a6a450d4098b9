#include "rollout.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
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
  Work work;
  Integrator integrator;

  explicit Scratch(const Rollout &r)
      : law_data(*r.law_dyn->model),
        plant_data(*r.plant_dyn->model),
        work(r.plant_dyn->nv()),
        integrator(r.method, r.plant_dyn->nq(),
                   r.plant_dyn->nv()) {}
};

struct Member {
  const Rollout &r;
  int64_t i;
  int nq, nv;
  const LawEntry &law;
  Gains gains;
  Data &law_data, &plant_data;
  Work &work;
  Integrator &integrator;
  Vec q, v, z, tau, q_next, v_next, q_d, v_d, a_d;

  Member(const Rollout &r_, int64_t i_, Scratch &s)
      : r(r_),
        i(i_),
        nq(r_.plant_dyn->nq()),
        nv(r_.plant_dyn->nv()),
        law(*r_.members->entry[i_]),
        gains{r_.members->gains.data() + r_.members->offset[i_],
              r_.plant_dyn->nv()},
        law_data(s.law_data),
        plant_data(s.plant_data),
        work(s.work),
        integrator(s.integrator),
        q(MapVec(r_.q + i_ * nq, nq)),
        v(MapVec(r_.v + i_ * nv, nv)),
        z(MapVec(r_.z + i_ * nv, nv)),
        tau(nv),
        q_next(nq),
        v_next(nv),
        q_d(nq),
        v_d(nv),
        a_d(nv) {}

  int64_t rows() const {
    const int64_t K = r.record_every;
    return r.n_steps / K + 1 + (r.n_steps % K != 0);
  }

  // The record row of instant k, or -1 if k is not recorded.
  int64_t row_of(int64_t k) const {
    if (k % r.record_every == 0) return k / r.record_every;
    if (k == r.n_steps) return rows() - 1;
    return -1;
  }

  void store(int64_t row, const std::vector<uint8_t> &sat) {
    put(r.Q, row, i, q);
    put(r.V, row, i, v);
    put(r.TAU, row, i, tau);
    put(r.RQ, row, i, q_d);
    put(r.RV, row, i, v_d);
    put(r.RA, row, i, a_d);
    if (r.SAT)
      std::copy(sat.begin(), sat.end(), r.SAT + row * r.sat_s0 + i * r.sat_s1);
  }

  void run() {
    std::vector<uint8_t> sat(r.limit ? nv : 0);
    const double h = r.dt / r.substeps;
    for (int64_t k = r.k0; k < r.k1; ++k) {
      const int64_t c = k - r.k0;
      q_d = Eigen::Map<const Vec>(r.ref_q.at(c, i), nq);
      v_d = Eigen::Map<const Vec>(r.ref_v.at(c, i), nv);
      a_d = Eigen::Map<const Vec>(r.ref_a.at(c, i), nv);
      law.torque(*r.law_dyn, law_data, gains, z, q, v, q_d, v_d, a_d, work,
                 tau);
      if (r.limit) {
        for (int j = 0; j < nv; ++j) {
          const double lim = r.limit[j], x = tau[j];
          sat[j] = std::abs(x) > lim;
          const double lo = (x < -lim) ? -lim : x;  // np.maximum(x, -lim)
          tau[j] = (lim < lo) ? lim : lo;           // np.minimum(., lim)
        }
      }
      const int64_t row = row_of(k);
      if (row >= 0) store(row, sat);
      if (k == r.n_steps) break;
      if (law.update) law.update(gains, work, r.dt, z);
      bool definite = true;
      q_next = q;
      v_next = v;
      for (int s = 0; s < r.substeps; ++s)
        definite &=
            integrator.step(*r.plant_dyn, plant_data, q_next, v_next, tau, h);
      if (!(within(v_next, r.state_bound) && within(q_next, r.state_bound))) {
        const bool inputs_finite = finite(q) && finite(v) && finite(tau);
        r.fail_code[i] = (!definite && inputs_finite) ? 2 : 1;
        std::copy(q_next.data(), q_next.data() + nq, r.fail_q + i * nq);
        std::copy(v_next.data(), v_next.data() + nv, r.fail_v + i * nv);
        r.alive[i] = 0;
        r.last_step[i] = k;
        if (row >= 0) {
          r.n_done[i] = row + 1;
        } else {
          // Its last good instant goes in the next row, which no later
          // record instant writes for a failed member.
          const int64_t next = k / r.record_every + 1;
          store(next, sat);
          r.n_done[i] = next + 1;
        }
        break;
      }
      q.swap(q_next);
      v.swap(v_next);
    }
    std::copy(q.data(), q.data() + nq, r.q + i * nq);
    std::copy(v.data(), v.data() + nv, r.v + i * nv);
    std::copy(z.data(), z.data() + nv, r.z + i * nv);
  }
};

}  // namespace

void run_members(const Rollout &r, int64_t i0, int64_t i1) {
  Scratch scratch(r);
  for (int64_t i = i0; i < i1; ++i) {
    if (!r.alive[i]) continue;
    Member(r, i, scratch).run();
  }
}

void run(const Rollout &r, int64_t n_members, int n_threads) {
  n_threads = static_cast<int>(std::max<int64_t>(
      1, std::min<int64_t>(n_threads, n_members)));
  if (n_threads == 1) {
    run_members(r, 0, n_members);
    return;
  }
  // Members are handed out one at a time: a thread whose core is busy
  // with other work takes fewer, instead of holding the others up at the
  // end of the chunk (a static split waits for its slowest half).
  std::atomic<int64_t> next{0};
  auto worker = [&r, &next, n_members] {
    Scratch scratch(r);
    for (int64_t i = next++; i < n_members; i = next++)
      if (r.alive[i]) Member(r, i, scratch).run();
  };
  std::vector<std::thread> threads;
  threads.reserve(n_threads - 1);
  for (int t = 1; t < n_threads; ++t) threads.emplace_back(worker);
  worker();
  for (auto &th : threads) th.join();
}

}  // namespace ftc
