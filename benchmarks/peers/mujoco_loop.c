/* MuJoCo's C loop for the computed-torque (FIDC) rollout of
 * bench_peers.MujocoPanda: the same model, reference, law and integrator,
 * with no Python inside the loop.
 *
 * Each of the n_steps + 1 control steps computes FIDC's commanded
 * acceleration
 *     a_cmd = a_d - sign(e) Kp |e|^a1 - sign(de) Kd |de|^a2,
 * the torque by mj_inverse (M a_cmd + bias + passive: the computed-torque
 * law), records qpos, and holds the torque over one mj_step (RK4 at the
 * model's timestep, the options set by mjl_load).
 *
 * Built by benchmarks/_mujoco_c.py twice from this file: as a program
 * (the default), which reads the reference from a binary file, times
 * `reps` rollouts and prints the median per control step, and with
 * -DMJL_NO_MAIN as a shared library that Python calls through ctypes, so
 * that benchmarks/run.py can time it round-robin with the other rollouts.
 */

#define _POSIX_C_SOURCE 199309L

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <mujoco/mujoco.h>

typedef struct {
  mjModel* m;
  mjData* d;
} mjl_sim;

/* Load an MJCF or URDF file and set the rollout's options: RK4 at dt,
 * contacts and joint limits off (Pinocchio enforces neither). */
mjl_sim* mjl_load(const char* path, double dt, char* err, int err_sz) {
  mjModel* m = mj_loadXML(path, NULL, err, err_sz);
  if (!m) return NULL;
  m->opt.timestep = dt;
  m->opt.integrator = mjINT_RK4;
  m->opt.disableflags |= mjDSBL_CONTACT | mjDSBL_LIMIT;
  mjData* d = mj_makeData(m);
  if (!d) {
    mj_deleteModel(m);
    snprintf(err, err_sz, "mj_makeData failed");
    return NULL;
  }
  mjl_sim* s = (mjl_sim*)malloc(sizeof(mjl_sim));
  s->m = m;
  s->d = d;
  return s;
}

void mjl_free(mjl_sim* s) {
  if (!s) return;
  mj_deleteData(s->d);
  mj_deleteModel(s->m);
  free(s);
}

int mjl_nq(const mjl_sim* s) { return (int)s->m->nq; }
int mjl_nv(const mjl_sim* s) { return (int)s->m->nv; }
int mjl_version(void) { return mj_version(); }

/* One rollout from (q0, 0). rq, rv, ra: (n_steps + 1) x nv, row-major.
 * Q: (n_steps + 1) x nq, the positions at every control step.
 * state: nq + nv, the final qpos and qvel. Requires nq == nv.
 *
 * The rollout runs with mjcb_time unset, as in a C program linking
 * libmujoco: the `mujoco` Python bindings install a clock there (for
 * mjData.timer), which MuJoCo then calls around every pipeline stage,
 * and which inside a Python process (the ctypes build) would cost about
 * 3 us per control step. It is restored on return. */
void mjl_rollout(mjl_sim* s, int n_steps, const double* q0, const double* rq,
                 const double* rv, const double* ra, const double* kp,
                 const double* kd, double a1, double a2, double* Q,
                 double* state) {
  const mjModel* m = s->m;
  mjData* d = s->d;
  const int nv = (int)m->nv;
  const mjfTime timer = mjcb_time;
  mjcb_time = NULL;
  mj_resetData(m, d);
  memcpy(d->qpos, q0, sizeof(double) * nv);
  for (int k = 0;; k++) {
    const double* q = d->qpos;
    const double* v = d->qvel;
    const double* rqk = rq + (size_t)k * nv;
    const double* rvk = rv + (size_t)k * nv;
    const double* rak = ra + (size_t)k * nv;
    for (int i = 0; i < nv; i++) {
      const double e = q[i] - rqk[i];
      const double de = v[i] - rvk[i];
      d->qacc[i] = rak[i] - copysign(kp[i] * pow(fabs(e), a1), e) -
                   copysign(kd[i] * pow(fabs(de), a2), de);
    }
    mj_inverse(m, d);
    memcpy(Q + (size_t)k * nv, d->qpos, sizeof(double) * nv);
    if (k == n_steps) break;
    memcpy(d->qfrc_applied, d->qfrc_inverse, sizeof(double) * nv);
    mj_step(m, d);
  }
  memcpy(state, d->qpos, sizeof(double) * m->nq);
  memcpy(state + m->nq, d->qvel, sizeof(double) * nv);
  mjcb_time = timer;
}

#ifndef MJL_NO_MAIN

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int cmp_double(const void* a, const void* b) {
  const double x = *(const double*)a, y = *(const double*)b;
  return (x > y) - (x < y);
}

static int read_all(FILE* f, void* buf, size_t size, size_t n) {
  return fread(buf, size, n, f) == n;
}

/* Usage: mujoco_loop MODEL INPUT REPS
 * INPUT: int32 n_steps, int32 nv, then float64 dt, a1, a2, q0[nv],
 * kp[nv], kd[nv], rq, rv, ra [(n_steps + 1) * nv each].
 * Prints one JSON line: the median, min and max microseconds per control
 * step over REPS timed rollouts (after one untimed), and the final state. */
int main(int argc, char** argv) {
  if (argc != 4) {
    fprintf(stderr, "usage: %s MODEL INPUT REPS\n", argv[0]);
    return 2;
  }
  const int reps = atoi(argv[3]);
  if (reps < 1) {
    fprintf(stderr, "REPS must be at least 1\n");
    return 2;
  }
  FILE* f = fopen(argv[2], "rb");
  if (!f) {
    fprintf(stderr, "cannot open %s\n", argv[2]);
    return 1;
  }
  int hdr[2];
  double par[3];
  if (!read_all(f, hdr, sizeof(int), 2) || !read_all(f, par, sizeof(double), 3)) {
    fprintf(stderr, "short input\n");
    return 1;
  }
  const int n_steps = hdr[0], nv = hdr[1];
  const size_t rows = (size_t)(n_steps + 1) * nv;
  double* q0 = malloc(sizeof(double) * nv);
  double* kp = malloc(sizeof(double) * nv);
  double* kd = malloc(sizeof(double) * nv);
  double* rq = malloc(sizeof(double) * rows);
  double* rv = malloc(sizeof(double) * rows);
  double* ra = malloc(sizeof(double) * rows);
  double* Q = malloc(sizeof(double) * rows);
  double* state = malloc(sizeof(double) * 2 * nv);
  double* times = malloc(sizeof(double) * reps);
  if (!read_all(f, q0, sizeof(double), nv) || !read_all(f, kp, sizeof(double), nv) ||
      !read_all(f, kd, sizeof(double), nv) || !read_all(f, rq, sizeof(double), rows) ||
      !read_all(f, rv, sizeof(double), rows) || !read_all(f, ra, sizeof(double), rows)) {
    fprintf(stderr, "short input\n");
    return 1;
  }
  fclose(f);

  char err[1000] = "";
  mjl_sim* s = mjl_load(argv[1], par[0], err, sizeof(err));
  if (!s) {
    fprintf(stderr, "cannot load %s: %s\n", argv[1], err);
    return 1;
  }
  if (s->m->nv != nv || s->m->nq != nv) {
    fprintf(stderr, "model has nq=%ld nv=%ld, input nv=%d\n", (long)s->m->nq,
            (long)s->m->nv, nv);
    return 1;
  }
  /* One untimed rollout: first-touch page faults, caches. */
  mjl_rollout(s, n_steps, q0, rq, rv, ra, kp, kd, par[1], par[2], Q, state);
  for (int r = 0; r < reps; r++) {
    const double t0 = now_s();
    mjl_rollout(s, n_steps, q0, rq, rv, ra, kp, kd, par[1], par[2], Q, state);
    times[r] = (now_s() - t0) / n_steps * 1e6;
  }
  qsort(times, reps, sizeof(double), cmp_double);
  const double med = reps % 2 ? times[reps / 2]
                              : 0.5 * (times[reps / 2 - 1] + times[reps / 2]);
  printf("{\"mujoco_version\": \"%s\", \"reps\": %d, \"n_steps\": %d, "
         "\"us_per_step_median\": %.6g, \"us_per_step_min\": %.6g, "
         "\"us_per_step_max\": %.6g, \"state\": [",
         mj_versionString(), reps, n_steps, med, times[0], times[reps - 1]);
  for (int i = 0; i < 2 * nv; i++) printf(i ? ", %.17g" : "%.17g", state[i]);
  printf("]}\n");
  mjl_free(s);
  free(q0); free(kp); free(kd); free(rq); free(rv); free(ra); free(Q);
  free(state); free(times);
  return 0;
}

#endif /* MJL_NO_MAIN */
