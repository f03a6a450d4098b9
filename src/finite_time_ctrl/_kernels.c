/*
 * finite_time_ctrl._kernels: the elementwise arithmetic of the hot path.
 *
 * Plain C on the CPython API and the buffer protocol (C-contiguous float64
 * buffers); no NumPy or Pinocchio C API. Every function works on flat
 * buffers of m entries, so one robot (n,) and a batch (N, n) run the same
 * code; a gain has g entries with m % g == 0 (g = n: shared by all
 * members, g = m: one row per member).
 *
 * Each function repeats, operation for operation and in the same order,
 * the NumPy expression it replaces (controllers/fidc.py, idc.py, ctsm.py,
 * simulate._rk4_euclidean, robot._solve_spd), so that the results are the
 * same bits: +, -, *, /, fabs, copysign and sqrt are correctly rounded in
 * IEEE 754 whoever evaluates them. The build disables floating-point
 * contraction (no fused multiply-add) for the same reason.
 *
 * The fractional powers are not computed here: NumPy's float64 power
 * (AVX-512 SVML on CPUs that have it) and the C library's pow differ in
 * the last bit for a few per cent of the arguments, and the finite-time
 * laws amplify such differences. The laws call NumPy's power (passed in
 * by the caller) on a workspace they fill themselves; the one exception is the exponent 0.5, for which NumPy's `x ** 0.5` with a 0-d
 * exponent is sqrt, and so is it here.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <string.h>

#define MAXBUF 12

/* Acquire args[0..k) as C-contiguous float64 buffers; bit i of `writable`
 * asks for a writable buffer for args[i]. On failure every buffer taken
 * so far is released and -1 returned with an exception set. */
static int
acquire(PyObject *const *args, int k, unsigned writable, Py_buffer *views,
        const char *const *names)
{
    for (int i = 0; i < k; i++) {
        int flags = PyBUF_C_CONTIGUOUS | PyBUF_FORMAT;
        if (writable & (1u << i))
            flags |= PyBUF_WRITABLE;
        if (PyObject_GetBuffer(args[i], &views[i], flags) < 0) {
            for (int j = 0; j < i; j++)
                PyBuffer_Release(&views[j]);
            return -1;
        }
        const char *f = views[i].format;
        if (views[i].itemsize != 8 || f == NULL
            || !(strcmp(f, "d") == 0 || strcmp(f, "<d") == 0
                 || strcmp(f, "=d") == 0)) {
            PyErr_Format(PyExc_TypeError,
                         "%s must be a float64 array; got format %s",
                         names[i], f == NULL ? "(none)" : f);
            for (int j = 0; j <= i; j++)
                PyBuffer_Release(&views[j]);
            return -1;
        }
    }
    return 0;
}

static void
release(Py_buffer *views, int k)
{
    for (int i = 0; i < k; i++)
        PyBuffer_Release(&views[i]);
}

static Py_ssize_t
count(const Py_buffer *b)
{
    return b->len / 8;
}

/* Check that buffer i has `want` entries; set ValueError otherwise. */
static int
check_len(const Py_buffer *views, const char *const *names, int i,
          Py_ssize_t want)
{
    if (count(&views[i]) != want) {
        PyErr_Format(PyExc_ValueError,
                     "%s has %zd entries; expected %zd", names[i],
                     count(&views[i]), want);
        return -1;
    }
    return 0;
}

/* A gain of g entries broadcast over m: g == m or g divides m. */
static int
check_gain(const Py_buffer *views, const char *const *names, int i,
           Py_ssize_t m)
{
    Py_ssize_t g = count(&views[i]);
    if (g < 1 || m % g != 0) {
        PyErr_Format(PyExc_ValueError,
                     "%s has %zd entries, which do not tile %zd", names[i],
                     g, m);
        return -1;
    }
    return 0;
}

static int
check_nargs(const char *fname, Py_ssize_t nargs, Py_ssize_t want)
{
    if (nargs != want) {
        PyErr_Format(PyExc_TypeError, "%s() takes %zd arguments (%zd given)",
                     fname, want, nargs);
        return -1;
    }
    return 0;
}

#define D(i) ((double *)views[i].buf)

/* ------------------------------------------------------------------ */
/* Call power(x, exponents, out) (NumPy's ufunc, passed in by the caller). */
static int
call_power(PyObject *power, PyObject *x, PyObject *exponents, PyObject *out)
{
    PyObject *args[3] = {x, exponents, out};
    PyObject *r = PyObject_Vectorcall(power, args, 3, NULL);
    if (r == NULL)
        return -1;
    Py_DECREF(r);
    return 0;
}

/* FIDC, Eq. (7):
 *   fidc(power, q, q_d, v, v_d, a_d, Kp, Kd, scratch, w, p, a_cmd,
 *        exponents, flags, rnea, model, data, D) -> tau, or None
 * scratch is one buffer of 5 m entries, w, p, a_cmd its views [0, 2m),
 * [2m, 4m), [4m, 5m) (made once by the caller). w = [|e|, |de|];
 * p = power(w, exponents) by NumPy (into p); a_cmd = a_d
 * - copysign(Kp * |e|^a1, e) - copysign(Kd * |de|^a2, de), with sqrt in
 * place of the power where a flag bit says the exponent is 0.5 (bit 0 for
 * a1, bit 1 for a2). Then, unless rnea is None (the batch calls
 * rneaInParallel itself, and gets None), tau = rnea(model, data, q, v,
 * a_cmd), called back, and tau += D * v when D is not None. */
static PyObject *
fidc(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    static const char *const names[] = {"q",  "q_d", "v", "v_d",
                                        "a_d", "Kp", "Kd", "scratch"};
    Py_buffer views[8];
    if (check_nargs("fidc", nargs, 18) < 0)
        return NULL;
    long flags = PyLong_AsLong(args[13]);
    if (flags == -1 && PyErr_Occurred())
        return NULL;
    PyObject *const *arr = args + 1;
    if (acquire(arr, 8, 1u << 7, views, names) < 0)
        return NULL;
    Py_ssize_t m = count(&views[0]);
    if (check_len(views, names, 1, m) || check_len(views, names, 2, m)
        || check_len(views, names, 3, m) || check_len(views, names, 4, m)
        || check_gain(views, names, 5, m) || check_gain(views, names, 6, m)
        || check_len(views, names, 7, 5 * m)) {
        release(views, 8);
        return NULL;
    }
    const double *q = D(0), *qd = D(1), *v = D(2), *vd = D(3), *ad = D(4);
    const double *kp = D(5), *kd = D(6);
    double *w = D(7), *p = w + 2 * m, *out = w + 4 * m;
    Py_ssize_t gp = count(&views[5]), gd = count(&views[6]);
    int sqrt1 = (flags & 1) != 0, sqrt2 = (flags & 2) != 0;
    for (Py_ssize_t i = 0; i < m; i++) {
        w[i] = fabs(q[i] - qd[i]);
        w[m + i] = fabs(v[i] - vd[i]);
    }
    if (!(sqrt1 && sqrt2)
        && call_power(args[0], args[9], args[12], args[10]) < 0) {
        release(views, 8);
        return NULL;
    }
    for (Py_ssize_t i = 0; i < m; i++) {
        double e = q[i] - qd[i];
        double de = v[i] - vd[i];
        double p1 = sqrt1 ? sqrt(w[i]) : p[i];
        double p2 = sqrt2 ? sqrt(w[m + i]) : p[m + i];
        double t1 = copysign(kp[i % gp] * p1, e);
        double t2 = copysign(kd[i % gd] * p2, de);
        out[i] = ad[i] - t1 - t2;
    }
    PyObject *rnea = args[14], *Dv = args[17];
    if (rnea == Py_None) {
        release(views, 8);
        Py_RETURN_NONE;
    }
    PyObject *rargs[5] = {args[15], args[16], arr[0], arr[2], args[11]};
    PyObject *tau = PyObject_Vectorcall(rnea, rargs, 5, NULL);
    if (tau != NULL && Dv != Py_None) {
        static const char *const tn[] = {"tau", "D"};
        PyObject *const td[2] = {tau, Dv};
        Py_buffer tv[2];
        if (acquire(td, 2, 1u, tv, tn) < 0) {
            Py_CLEAR(tau);
        } else {
            if (count(&tv[0]) != m || count(&tv[1]) != m) {
                PyErr_SetString(PyExc_ValueError,
                                "rnea's result and D must match v");
                Py_CLEAR(tau);
            } else {
                double *t = (double *)tv[0].buf;
                const double *dd = (const double *)tv[1].buf;
                for (Py_ssize_t i = 0; i < m; i++)
                    t[i] += dd[i] * v[i];
            }
            release(tv, 2);
        }
    }
    release(views, 8);
    return tau;
}

/* IDC, Eq. (17): out = a_d - Kp * (q - q_d) - Kd * (v - v_d). */
static PyObject *
idc(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    static const char *const names[] = {"q",  "q_d", "v",  "v_d",
                                        "a_d", "Kp", "Kd", "out"};
    Py_buffer views[8];
    if (check_nargs("idc", nargs, 8) < 0)
        return NULL;
    if (acquire(args, 8, 1u << 7, views, names) < 0)
        return NULL;
    Py_ssize_t m = count(&views[0]);
    if (check_len(views, names, 1, m) || check_len(views, names, 2, m)
        || check_len(views, names, 3, m) || check_len(views, names, 4, m)
        || check_gain(views, names, 5, m) || check_gain(views, names, 6, m)
        || check_len(views, names, 7, m)) {
        release(views, 8);
        return NULL;
    }
    const double *q = D(0), *qd = D(1), *v = D(2), *vd = D(3), *ad = D(4);
    const double *kp = D(5), *kd = D(6);
    double *out = D(7);
    Py_ssize_t gp = count(&views[5]), gd = count(&views[6]);
    for (Py_ssize_t i = 0; i < m; i++) {
        double t1 = kp[i % gp] * (q[i] - qd[i]);
        double t2 = kd[i % gd] * (v[i] - vd[i]);
        out[i] = ad[i] - t1 - t2;
    }
    release(views, 8);
    Py_RETURN_NONE;
}

/* CTSM, Eq. (18):
 *   ctsm(power, q, q_d, v, v_d, a_d, beta, ibg, k1, k2, w, p, s, ws, ps,
 *        out, exponents, r, sqrt_r)
 * w = [|de|, |de|], p = power(w, exponents) by NumPy with exponents
 * [gamma, 2 - gamma]; s = e + copysign(beta * |de|^gamma, de), ws = |s|,
 * ps = power(ws, r) by NumPy (sqrt here when sqrt_r: r = 0.5);
 * out = a_d - (copysign(ibg * |de|^(2-gamma), de) + k1 * s
 *              + copysign(k2 * |s|^r, s)). */
static PyObject *
ctsm(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    static const char *const names[] = {
        "q",  "q_d", "v", "v_d", "a_d", "beta", "ibg", "k1",
        "k2", "w",   "p", "s",   "ws",  "ps",   "out"};
    Py_buffer views[15];
    if (check_nargs("ctsm", nargs, 19) < 0)
        return NULL;
    long sqrt_r = PyLong_AsLong(args[18]);
    if (sqrt_r == -1 && PyErr_Occurred())
        return NULL;
    PyObject *const *arr = args + 1;
    if (acquire(arr, 15, 0x7e00u, views, names) < 0)
        return NULL;
    Py_ssize_t m = count(&views[0]);
    if (check_len(views, names, 1, m) || check_len(views, names, 2, m)
        || check_len(views, names, 3, m) || check_len(views, names, 4, m)
        || check_gain(views, names, 5, m) || check_gain(views, names, 6, m)
        || check_gain(views, names, 7, m) || check_gain(views, names, 8, m)
        || check_len(views, names, 9, 2 * m)
        || check_len(views, names, 10, 2 * m)
        || check_len(views, names, 11, m) || check_len(views, names, 12, m)
        || check_len(views, names, 13, m) || check_len(views, names, 14, m)) {
        release(views, 15);
        return NULL;
    }
    const double *q = D(0), *qd = D(1), *v = D(2), *vd = D(3), *ad = D(4);
    const double *beta = D(5), *ibg = D(6), *k1 = D(7), *k2 = D(8);
    double *w = D(9), *p = D(10), *s = D(11), *ws = D(12), *ps = D(13);
    double *out = D(14);
    Py_ssize_t gb = count(&views[5]), gi = count(&views[6]),
               g1 = count(&views[7]), g2 = count(&views[8]);
    for (Py_ssize_t i = 0; i < m; i++) {
        double ade = fabs(v[i] - vd[i]);
        w[i] = ade;
        w[m + i] = ade;
    }
    if (call_power(args[0], arr[9], args[16], arr[10]) < 0) {
        release(views, 15);
        return NULL;
    }
    for (Py_ssize_t i = 0; i < m; i++) {
        double e = q[i] - qd[i];
        double de = v[i] - vd[i];
        double si = e + copysign(beta[i % gb] * p[i], de);
        s[i] = si;
        ws[i] = fabs(si);
    }
    if (!sqrt_r && call_power(args[0], arr[12], args[17], arr[13]) < 0) {
        release(views, 15);
        return NULL;
    }
    for (Py_ssize_t i = 0; i < m; i++) {
        double de = v[i] - vd[i];
        double pr = sqrt_r ? sqrt(ws[i]) : ps[i];
        double t = copysign(ibg[i % gi] * p[m + i], de) + k1[i % g1] * s[i];
        t = t + copysign(k2[i % g2] * pr, s[i]);
        out[i] = ad[i] - t;
    }
    release(views, 15);
    Py_RETURN_NONE;
}

/* ------------------------------------------------------------------ */
/* RK4 stage: q_out = q + c * dq, v_out = v + c * dv. */
static PyObject *
rk4_stage(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    static const char *const names[] = {"q", "v", "dq", "dv", "q_out",
                                        "v_out"};
    Py_buffer views[6];
    if (check_nargs("rk4_stage", nargs, 7) < 0)
        return NULL;
    double c = PyFloat_AsDouble(args[6]);
    if (c == -1.0 && PyErr_Occurred())
        return NULL;
    if (acquire(args, 6, (1u << 4) | (1u << 5), views, names) < 0)
        return NULL;
    Py_ssize_t m = count(&views[0]);
    if (check_len(views, names, 1, m) || check_len(views, names, 2, m)
        || check_len(views, names, 3, m) || check_len(views, names, 4, m)
        || check_len(views, names, 5, m)) {
        release(views, 6);
        return NULL;
    }
    const double *q = D(0), *v = D(1), *dq = D(2), *dv = D(3);
    double *qo = D(4), *vo = D(5);
    for (Py_ssize_t i = 0; i < m; i++) {
        qo[i] = q[i] + c * dq[i];
        vo[i] = v[i] + c * dv[i];
    }
    release(views, 6);
    Py_RETURN_NONE;
}

/* RK4 combination, the textbook order:
 * q_out = q + h6 * (v + 2 * (v2 + v3) + v4)
 * v_out = v + h6 * (a1 + 2 * (a2 + a3) + a4)
 * Returns sum(v_out**2) (in index order) for the divergence check. */
static PyObject *
rk4_final(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    static const char *const names[] = {"q",  "v",  "v2", "v3", "v4", "a1",
                                        "a2", "a3", "a4", "q_out", "v_out"};
    Py_buffer views[11];
    if (check_nargs("rk4_final", nargs, 12) < 0)
        return NULL;
    double h6 = PyFloat_AsDouble(args[11]);
    if (h6 == -1.0 && PyErr_Occurred())
        return NULL;
    if (acquire(args, 11, (1u << 9) | (1u << 10), views, names) < 0)
        return NULL;
    Py_ssize_t m = count(&views[0]);
    for (int i = 1; i < 11; i++) {
        if (check_len(views, names, i, m)) {
            release(views, 11);
            return NULL;
        }
    }
    const double *q = D(0), *v = D(1), *v2 = D(2), *v3 = D(3), *v4 = D(4);
    const double *a1 = D(5), *a2 = D(6), *a3 = D(7), *a4 = D(8);
    double *qo = D(9), *vo = D(10);
    double vv = 0.0;
    for (Py_ssize_t i = 0; i < m; i++) {
        double sq = v[i] + 2.0 * (v2[i] + v3[i]) + v4[i];
        double sv = a1[i] + 2.0 * (a2[i] + a3[i]) + a4[i];
        double vn = v[i] + h6 * sv;
        qo[i] = q[i] + h6 * sq;
        vo[i] = vn;
        vv += vn * vn;
    }
    release(views, 11);
    return PyFloat_FromDouble(vv);
}

/* ------------------------------------------------------------------ */
/* The closed form of robot._solve_spd for a 2x2 M read through its strides
 * (CRBA returns Fortran order): b = tau - D v - h (tau - h when d is NULL),
 * acc = M^-1 b. Returns 0, or 1 (acc untouched) when M is not positive
 * definite (m00 > 0 and det > 0 fail). */
static int
solve2(const Py_buffer *mv, const double *tau, const double *d,
       const double *v, const double *h, double *acc)
{
    const char *base = (const char *)mv->buf;
    Py_ssize_t s0 = mv->strides[0], s1 = mv->strides[1];
    double m00 = *(const double *)(base);
    double m01 = *(const double *)(base + s1);
    double m10 = *(const double *)(base + s0);
    double m11 = *(const double *)(base + s0 + s1);
    double b0, b1;
    if (d != NULL) {
        b0 = tau[0] - d[0] * v[0] - h[0];
        b1 = tau[1] - d[1] * v[1] - h[1];
    } else {
        b0 = tau[0] - h[0];
        b1 = tau[1] - h[1];
    }
    double det = m00 * m11 - m01 * m10;
    if (!(m00 > 0.0 && det > 0.0))
        return 1;
    acc[0] = (m11 * b0 - m01 * b1) / det;
    acc[1] = (m00 * b1 - m10 * b0) / det;
    return 0;
}

/* Forward dynamics of a 2-DOF mimic plant: b = tau - h, or
 * b = tau - D * v - h with damping (D may be None), then the closed form
 * of robot._solve_spd. Returns False (out untouched) when M is not
 * positive definite (m00 > 0 and det > 0 fail), True otherwise. M is read
 * through its strides (CRBA returns Fortran order). */
static PyObject *
solve_spd2(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    static const char *const names[] = {"tau", "h", "v", "out"};
    Py_buffer views[4], mv;
    if (check_nargs("solve_spd2", nargs, 6) < 0)
        return NULL;
    PyObject *const vec_args[4] = {args[1], args[2], args[4], args[5]};
    if (PyObject_GetBuffer(args[0], &mv, PyBUF_RECORDS_RO) < 0)
        return NULL;
    if (mv.itemsize != 8 || mv.ndim != 2 || mv.shape[0] != 2
        || mv.shape[1] != 2 || mv.format == NULL
        || !(strcmp(mv.format, "d") == 0 || strcmp(mv.format, "<d") == 0
             || strcmp(mv.format, "=d") == 0)) {
        PyBuffer_Release(&mv);
        PyErr_SetString(PyExc_TypeError, "M must be a 2x2 float64 array");
        return NULL;
    }
    if (acquire(vec_args, 4, 1u << 3, views, names) < 0) {
        PyBuffer_Release(&mv);
        return NULL;
    }
    Py_buffer dv;
    int damped = args[3] != Py_None;
    if (damped) {
        static const char *const dn[] = {"D"};
        if (acquire(&args[3], 1, 0, &dv, dn) < 0) {
            release(views, 4);
            PyBuffer_Release(&mv);
            return NULL;
        }
    }
    int bad = 0;
    for (int i = 0; i < 4; i++)
        bad |= count(&views[i]) != 2;
    if (damped)
        bad |= count(&dv) != 2;
    PyObject *result = NULL;
    if (bad) {
        PyErr_SetString(PyExc_ValueError,
                        "tau, h, D, v and out must have 2 entries");
        goto done;
    }
    {
        const double *d = damped ? (const double *)dv.buf : NULL;
        int singular = solve2(&mv, D(0), d, D(2), D(1), D(3));
        result = singular ? Py_False : Py_True;
        Py_INCREF(result);
    }
done:
    if (damped)
        PyBuffer_Release(&dv);
    release(views, 4);
    PyBuffer_Release(&mv);
    return result;
}

/* ------------------------------------------------------------------ */
/* Whole RK4 steps of simulate._rk4_euclidean, the plant's forward dynamics
 * called back through the CPython API (Pinocchio is only ever called
 * through its Python bindings, as from Python).
 *
 * A step works on flat buffers of m entries: the state (q, v), whose
 * Python objects qo, vo the forward dynamics is called with at the first
 * stage; the stage buffers qs, v2, v3, v4 (Python objects st[0..3], seen
 * by the forward dynamics, which must not keep them); the outputs q_out,
 * v_out, which may alias q, v (every entry is read before it is
 * written). *vv receives v_out . v_out (summed in index order) for the
 * divergence check. */
typedef struct {
    PyObject *qo, *vo, *tau;
    PyObject *st[4];
    const double *q, *v, *t;
    double *qs, *v2, *v3, *v4, *q_out, *v_out;
    Py_ssize_t m;
    double h;
} Step;

static void
stage_update(const Step *S, double c, const double *dq, const double *dv,
             double *v_next)
{
    for (Py_ssize_t i = 0; i < S->m; i++) {
        S->qs[i] = S->q[i] + c * dq[i];
        v_next[i] = S->v[i] + c * dv[i];
    }
}

static double
final_update(const Step *S, const double *a1, const double *a2,
             const double *a3, const double *a4)
{
    double h6 = S->h / 6.0, vv = 0.0;
    for (Py_ssize_t i = 0; i < S->m; i++) {
        double sq = S->v[i] + 2.0 * (S->v2[i] + S->v3[i]) + S->v4[i];
        double sv = a1[i] + 2.0 * (a2[i] + a3[i]) + a4[i];
        double vn = S->v[i] + h6 * sv;
        S->q_out[i] = S->q[i] + h6 * sq;
        S->v_out[i] = vn;
        vv += vn * vn;
    }
    return vv;
}

/* fd(q, v, tau) -> a, a float64 array of m entries, its buffer in *b. */
static PyObject *
call_fd(PyObject *fd, PyObject *q, PyObject *v, PyObject *tau, Py_buffer *b,
        Py_ssize_t m)
{
    PyObject *args[3] = {q, v, tau};
    PyObject *a = PyObject_Vectorcall(fd, args, 3, NULL);
    if (a == NULL)
        return NULL;
    static const char *const names[] = {"the forward dynamics' result"};
    if (acquire((PyObject *const *)&a, 1, 0, b, names) < 0) {
        Py_DECREF(a);
        return NULL;
    }
    if (count(b) != m) {
        PyErr_Format(PyExc_ValueError,
                     "the forward dynamics returned %zd entries; expected "
                     "%zd", count(b), m);
        PyBuffer_Release(b);
        Py_DECREF(a);
        return NULL;
    }
    return a;
}

/* The step with a Python forward dynamics fd; 0, or -1 with an
 * exception set (whatever fd raised). */
static int
step_fd(const Step *S, PyObject *fd, double *vv)
{
    Py_buffer ab[4];
    PyObject *a[4] = {NULL, NULL, NULL, NULL};
    int k = 0, status = -1;
    if ((a[0] = call_fd(fd, S->qo, S->vo, S->tau, &ab[0], S->m)) == NULL)
        goto done;
    k = 1;
    stage_update(S, 0.5 * S->h, S->v, (const double *)ab[0].buf, S->v2);
    if ((a[1] = call_fd(fd, S->st[0], S->st[1], S->tau, &ab[1], S->m))
        == NULL)
        goto done;
    k = 2;
    stage_update(S, 0.5 * S->h, S->v2, (const double *)ab[1].buf, S->v3);
    if ((a[2] = call_fd(fd, S->st[0], S->st[2], S->tau, &ab[2], S->m))
        == NULL)
        goto done;
    k = 3;
    stage_update(S, S->h, S->v3, (const double *)ab[2].buf, S->v4);
    if ((a[3] = call_fd(fd, S->st[0], S->st[3], S->tau, &ab[3], S->m))
        == NULL)
        goto done;
    k = 4;
    *vv = final_update(S, (const double *)ab[0].buf,
                       (const double *)ab[1].buf, (const double *)ab[2].buf,
                       (const double *)ab[3].buf);
    status = 0;
done:
    for (int i = 0; i < k; i++) {
        PyBuffer_Release(&ab[i]);
        Py_DECREF(a[i]);
    }
    return status;
}

/* Forward dynamics of a 2-DOF mimic plant at (qo, vo), the operations of
 * robot._solve_spd: M = crba(model, data, q), h = nle(model, data, q, v)
 * called back (cb = crba, nle, model, data), b = tau - D v - h (or
 * tau - h when d is NULL), the closed-form 2x2 solve. 0, 1 when M is not
 * positive definite (m00 > 0 and det > 0 fail), -1 on error. M is read
 * through its strides (CRBA returns Fortran order). */
static int
mimic2_fd(PyObject *const *cb, PyObject *qo, PyObject *vo,
          const double *tau, const double *d, const double *v, double *acc)
{
    PyObject *crba_args[3] = {cb[2], cb[3], qo};
    PyObject *M = PyObject_Vectorcall(cb[0], crba_args, 3, NULL);
    if (M == NULL)
        return -1;
    PyObject *nle_args[4] = {cb[2], cb[3], qo, vo};
    PyObject *hobj = PyObject_Vectorcall(cb[1], nle_args, 4, NULL);
    if (hobj == NULL) {
        Py_DECREF(M);
        return -1;
    }
    Py_buffer mv, hv;
    int status = -1;
    if (PyObject_GetBuffer(M, &mv, PyBUF_RECORDS_RO) < 0)
        goto out2;
    static const char *const hn[] = {"the nonlinear effects"};
    if (acquire((PyObject *const *)&hobj, 1, 0, &hv, hn) < 0)
        goto out1;
    if (mv.itemsize != 8 || mv.ndim != 2 || mv.shape[0] != 2
        || mv.shape[1] != 2 || mv.format == NULL
        || strchr(mv.format, 'd') == NULL || count(&hv) != 2) {
        PyErr_SetString(PyExc_ValueError,
                        "crba must give a 2x2 and nle a 2-vector of float64");
        goto out0;
    }
    status = solve2(&mv, tau, d, v, (const double *)hv.buf, acc);
out0:
    PyBuffer_Release(&hv);
out1:
    PyBuffer_Release(&mv);
out2:
    Py_DECREF(hobj);
    Py_DECREF(M);
    return status;
}

/* The step of a 2-DOF mimic plant: 0, 1 (not positive definite), -1. */
static int
step_mimic2(const Step *S, PyObject *const *cb, const double *d, double *vv)
{
    double a1[2], a2[2], a3[2], a4[2];
    int st;
    if ((st = mimic2_fd(cb, S->qo, S->vo, S->t, d, S->v, a1)) != 0)
        return st;
    stage_update(S, 0.5 * S->h, S->v, a1, S->v2);
    if ((st = mimic2_fd(cb, S->st[0], S->st[1], S->t, d, S->v2, a2)) != 0)
        return st;
    stage_update(S, 0.5 * S->h, S->v2, a2, S->v3);
    if ((st = mimic2_fd(cb, S->st[0], S->st[2], S->t, d, S->v3, a3)) != 0)
        return st;
    stage_update(S, S->h, S->v3, a3, S->v4);
    if ((st = mimic2_fd(cb, S->st[0], S->st[3], S->t, d, S->v4, a4)) != 0)
        return st;
    *vv = final_update(S, a1, a2, a3, a4);
    return 0;
}

/* parts = (crba, nle, model, data, D or None), as robot.py makes it. */
static int
unpack_parts(PyObject *parts, PyObject **cb, Py_buffer *dv, int *damped)
{
    if (!PyTuple_Check(parts) || PyTuple_GET_SIZE(parts) != 5) {
        PyErr_SetString(PyExc_TypeError,
                        "parts must be (crba, nle, model, data, D)");
        return -1;
    }
    for (int i = 0; i < 4; i++)
        cb[i] = PyTuple_GET_ITEM(parts, i);
    PyObject *D = PyTuple_GET_ITEM(parts, 4);
    *damped = D != Py_None;
    if (*damped) {
        static const char *const dn[] = {"D"};
        if (acquire(&D, 1, 0, dv, dn) < 0)
            return -1;
        if (count(dv) != 2) {
            PyBuffer_Release(dv);
            PyErr_SetString(PyExc_ValueError, "D must have 2 entries");
            return -1;
        }
    }
    return 0;
}

/* rk4_step(fd_or_parts, q, v, tau, qs, v2, v3, v4, q_out, v_out, h)
 * -> v_out . v_out, or None when a 2-DOF mimic plant's mass matrix is not
 * positive definite. fd_or_parts: the forward dynamics fd(q, v, tau), or
 * the tuple (crba, nle, model, data, D or None) of a 2-DOF mimic plant. */
static PyObject *
rk4_step(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    static const char *const names[] = {"q",  "v",  "tau",   "qs",
                                        "v2", "v3", "v4", "q_out",
                                        "v_out"};
    Py_buffer views[9], dv;
    if (check_nargs("rk4_step", nargs, 11) < 0)
        return NULL;
    double h = PyFloat_AsDouble(args[10]);
    if (h == -1.0 && PyErr_Occurred())
        return NULL;
    PyObject *const *arr = args + 1;
    PyObject *cb[4];
    int mimic = PyTuple_Check(args[0]), damped = 0;
    if (mimic && unpack_parts(args[0], cb, &dv, &damped) < 0)
        return NULL;
    PyObject *result = NULL;
    if (acquire(arr, 9, 0x1f8u, views, names) < 0)
        goto out;
    Py_ssize_t m = count(&views[0]);
    for (int i = 1; i < 9; i++) {
        if (check_len(views, names, i, m))
            goto release;
    }
    if (mimic && m != 2) {
        PyErr_SetString(PyExc_ValueError, "a mimic2 step takes 2-vectors");
        goto release;
    }
    Step S = {arr[0], arr[1], arr[2], {arr[3], arr[4], arr[5], arr[6]},
              D(0), D(1), D(2), D(3), D(4), D(5), D(6), D(7), D(8), m, h};
    double vv = 0.0;
    int st = mimic ? step_mimic2(&S, cb, damped ? (double *)dv.buf : NULL,
                                 &vv)
                   : step_fd(&S, args[0], &vv);
    if (st == 0)
        result = PyFloat_FromDouble(vv);
    else if (st == 1) {
        result = Py_None;
        Py_INCREF(result);
    }
release:
    release(views, 9);
out:
    if (damped)
        PyBuffer_Release(&dv);
    return result;
}

/* ------------------------------------------------------------------ */
/* The sampled-data loop of simulate._loop without saturation:
 *
 *   run_loop(torque, fd_or_parts, linalg_error, ref_q, ref_v, ref_a,
 *            Q, V, TAU, qs, v2, v3, v4, n_steps, substeps, h, as_float)
 *   -> (samples done, status)
 *
 * Q[0], V[0] hold the initial state. At sample k the controller is called
 * as torque(Q[k], V[k], ref_q[k], ref_v[k], ref_a[k]) (row views: each
 * sample's state is its own array, never rewritten), its result stored
 * in TAU[k] (through as_float(tau) when it is not a contiguous float64
 * array) and held over `substeps` RK4 steps of h that write the state
 * of sample k + 1 into Q[k + 1], V[k + 1]. status 0: all n_steps + 1
 * samples done; 1: a mass matrix stopped being positive definite (the
 * forward dynamics raised linalg_error, or the 2-DOF mimic solve failed)
 * between samples done - 1 and done; 2: the velocity of sample `done`,
 * left in V[done], is not finite (v . v overflows or is NaN). Whatever
 * else the controller or the plant raise propagates. */
static PyObject *
run_loop(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    static const char *const names[] = {"Q",  "V",  "TAU", "qs",
                                        "v2", "v3", "v4"};
    Py_buffer views[7], dv;
    if (check_nargs("run_loop", nargs, 17) < 0)
        return NULL;
    PyObject *as_float = args[16];
    PyObject *torque = args[0], *fdp = args[1], *linalg = args[2];
    PyObject *ref_q = args[3], *ref_v = args[4], *ref_a = args[5];
    PyObject *Qo = args[6], *Vo = args[7];
    Py_ssize_t n_steps = PyLong_AsSsize_t(args[13]);
    if (n_steps == -1 && PyErr_Occurred())
        return NULL;
    Py_ssize_t substeps = PyLong_AsSsize_t(args[14]);
    if (substeps == -1 && PyErr_Occurred())
        return NULL;
    double h = PyFloat_AsDouble(args[15]);
    if (h == -1.0 && PyErr_Occurred())
        return NULL;
    if (n_steps < 0 || substeps < 1) {
        PyErr_SetString(PyExc_ValueError, "n_steps >= 0, substeps >= 1");
        return NULL;
    }
    PyObject *cb[4];
    int mimic = PyTuple_Check(fdp), damped = 0;
    if (mimic && unpack_parts(fdp, cb, &dv, &damped) < 0)
        return NULL;
    const double *d = damped ? (const double *)dv.buf : NULL;
    PyObject *result = NULL;
    if (acquire(args + 6, 7, 0x7fu, views, names) < 0)
        goto out;
    Py_ssize_t total = count(&views[1]);
    Py_ssize_t m = total / (n_steps + 1);
    if (m * (n_steps + 1) != total || count(&views[0]) != total
        || count(&views[2]) != total || count(&views[3]) != m
        || count(&views[4]) != m || count(&views[5]) != m
        || count(&views[6]) != m || (mimic && m != 2)) {
        PyErr_SetString(PyExc_ValueError,
                        "Q, V, TAU must be (n_steps + 1, n) and the stage "
                        "buffers (n,)");
        goto release;
    }
    double *Q = D(0), *V = D(1), *TAU = D(2);
    Py_ssize_t k, done = n_steps + 1;
    long status = 0;
    for (k = 0; k <= n_steps; k++) {
        PyObject *row[5] = {PySequence_GetItem(Qo, k),
                            PySequence_GetItem(Vo, k),
                            PySequence_GetItem(ref_q, k),
                            PySequence_GetItem(ref_v, k),
                            PySequence_GetItem(ref_a, k)};
        PyObject *tau = NULL, *next_q = NULL, *next_v = NULL;
        Py_buffer tb;
        int have_tb = 0, failed = 0;
        for (int i = 0; i < 5; i++)
            failed |= row[i] == NULL;
        if (!failed)
            tau = PyObject_Vectorcall(torque, row, 5, NULL);
        if (tau == NULL)
            failed = 1;
        if (!failed) {
            static const char *const tn[] = {"the controller's torque"};
            if (acquire((PyObject *const *)&tau, 1, 0, &tb, tn) < 0) {
                /* Not a contiguous float64 array (a list, float32, ...):
                 * converted as TAU[k] = tau would convert it. */
                PyErr_Clear();
                PyObject *c = PyObject_CallOneArg(as_float, tau);
                Py_DECREF(tau);
                tau = c;
                if (tau == NULL
                    || acquire((PyObject *const *)&tau, 1, 0, &tb, tn) < 0)
                    failed = 1;
                else
                    have_tb = 1;
            } else
                have_tb = 1;
            if (have_tb) {
                if (count(&tb) != m) {
                    PyErr_Format(PyExc_ValueError,
                                 "the controller returned %zd torques; "
                                 "expected %zd", count(&tb), m);
                    failed = 1;
                }
            }
        }
        if (!failed) {
            memcpy(TAU + k * m, tb.buf, (size_t)m * sizeof(double));
        }
        if (!failed && k < n_steps) {
            Step S = {row[0], row[1], tau, {args[9], args[10], args[11],
                      args[12]}, Q + k * m, V + k * m,
                      (const double *)tb.buf, D(3), D(4), D(5), D(6),
                      Q + (k + 1) * m, V + (k + 1) * m, m, h};
            double vv = 0.0;
            for (Py_ssize_t j = 0; j < substeps && !failed; j++) {
                if (j == 1) {
                    /* Later sub-steps start from the state they wrote. */
                    next_q = PySequence_GetItem(Qo, k + 1);
                    next_v = PySequence_GetItem(Vo, k + 1);
                    if (next_q == NULL || next_v == NULL) {
                        failed = 1;
                        break;
                    }
                    S.qo = next_q;
                    S.vo = next_v;
                    S.q = S.q_out;
                    S.v = S.v_out;
                }
                int st = mimic ? step_mimic2(&S, cb, d, &vv)
                               : step_fd(&S, fdp, &vv);
                if (st == 1) {
                    status = 1;
                } else if (st < 0) {
                    if (PyErr_ExceptionMatches(linalg)) {
                        PyErr_Clear();
                        status = 1;
                    } else
                        failed = 1;
                }
                if (status)
                    break;
            }
            if (!failed && !status && !isfinite(vv))
                status = 2;
        }
        if (have_tb)
            PyBuffer_Release(&tb);
        Py_XDECREF(tau);
        Py_XDECREF(next_q);
        Py_XDECREF(next_v);
        for (int i = 0; i < 5; i++)
            Py_XDECREF(row[i]);
        if (failed)
            goto release;
        if (status) {
            done = k + 1;
            break;
        }
    }
    result = Py_BuildValue("(nl)", done, status);
release:
    release(views, 7);
out:
    if (damped)
        PyBuffer_Release(&dv);
    return result;
}

static PyMethodDef methods[] = {
    {"fidc", (PyCFunction)(void (*)(void))fidc, METH_FASTCALL,
     "fidc(power, q, q_d, v, v_d, a_d, Kp, Kd, scratch, w, p, a_cmd, "
     "exponents, flags, rnea, model, data, D): the torque of Eq. (7), "
     "rnea(model, data, q, v, a_cmd) + D v (None and a_cmd only if rnea "
     "is None)."},
    {"idc", (PyCFunction)(void (*)(void))idc, METH_FASTCALL,
     "idc(q, q_d, v, v_d, a_d, Kp, Kd, out): the acceleration of Eq. (17)."},
    {"ctsm", (PyCFunction)(void (*)(void))ctsm, METH_FASTCALL,
     "ctsm(power, q, q_d, v, v_d, a_d, beta, ibg, k1, k2, w, p, s, ws, ps, "
     "out, exponents, r, sqrt_r): the commanded acceleration of Eq. (18) "
     "into out."},
    {"rk4_stage", (PyCFunction)(void (*)(void))rk4_stage, METH_FASTCALL,
     "rk4_stage(q, v, dq, dv, q_out, v_out, c): q + c dq and v + c dv."},
    {"rk4_final", (PyCFunction)(void (*)(void))rk4_final, METH_FASTCALL,
     "rk4_final(q, v, v2, v3, v4, a1, a2, a3, a4, q_out, v_out, h6): the "
     "RK4 combination; returns the sum of squares of v_out."},
    {"solve_spd2", (PyCFunction)(void (*)(void))solve_spd2, METH_FASTCALL,
     "solve_spd2(M, tau, h, D_or_None, v, out): the 2x2 forward dynamics "
     "of robot._solve_spd; False if M is not positive definite."},
    {"rk4_step", (PyCFunction)(void (*)(void))rk4_step, METH_FASTCALL,
     "rk4_step(fd_or_parts, q, v, tau, qs, v2, v3, v4, q_out, v_out, h): "
     "one RK4 step; returns v_out . v_out, or None if a 2-DOF mimic "
     "plant's mass matrix is not positive definite."},
    {"run_loop", (PyCFunction)(void (*)(void))run_loop, METH_FASTCALL,
     "run_loop(torque, fd_or_parts, linalg_error, ref_q, ref_v, ref_a, Q, "
     "V, TAU, qs, v2, v3, v4, n_steps, substeps, h, as_float) -> "
     "(done, status): "
     "the sampled-data loop of simulate."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_kernels",
    "Elementwise kernels of the hot path (see _kernels.c).", -1, methods,
};

PyMODINIT_FUNC
PyInit__kernels(void)
{
    return PyModule_Create(&module);
}
