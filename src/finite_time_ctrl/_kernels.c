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
 *   fidc(power, q, q_d, v, v_d, a_d, Kp, Kd, w, p, out, exponents, flags)
 * w = [|e|, |de|]; p = power(w, exponents) by NumPy (into p);
 * out = a_d - copysign(Kp * |e|^a1, e) - copysign(Kd * |de|^a2, de),
 * with sqrt in place of the power where a flag bit says the exponent is
 * 0.5 (bit 0 for a1, bit 1 for a2). */
static PyObject *
fidc(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    static const char *const names[] = {"q",  "q_d", "v", "v_d", "a_d",
                                        "Kp", "Kd",  "w", "p",   "out"};
    Py_buffer views[10];
    if (check_nargs("fidc", nargs, 13) < 0)
        return NULL;
    long flags = PyLong_AsLong(args[12]);
    if (flags == -1 && PyErr_Occurred())
        return NULL;
    PyObject *const *arr = args + 1;
    if (acquire(arr, 10, 0x380u, views, names) < 0)
        return NULL;
    Py_ssize_t m = count(&views[0]);
    if (check_len(views, names, 1, m) || check_len(views, names, 2, m)
        || check_len(views, names, 3, m) || check_len(views, names, 4, m)
        || check_gain(views, names, 5, m) || check_gain(views, names, 6, m)
        || check_len(views, names, 7, 2 * m)
        || check_len(views, names, 8, 2 * m)
        || check_len(views, names, 9, m)) {
        release(views, 10);
        return NULL;
    }
    const double *q = D(0), *qd = D(1), *v = D(2), *vd = D(3), *ad = D(4);
    const double *kp = D(5), *kd = D(6);
    double *w = D(7), *p = D(8), *out = D(9);
    Py_ssize_t gp = count(&views[5]), gd = count(&views[6]);
    int sqrt1 = (flags & 1) != 0, sqrt2 = (flags & 2) != 0;
    for (Py_ssize_t i = 0; i < m; i++) {
        w[i] = fabs(q[i] - qd[i]);
        w[m + i] = fabs(v[i] - vd[i]);
    }
    if (!(sqrt1 && sqrt2)
        && call_power(args[0], arr[7], args[11], arr[8]) < 0) {
        release(views, 10);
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
    release(views, 10);
    Py_RETURN_NONE;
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
        const char *base = (const char *)mv.buf;
        Py_ssize_t s0 = mv.strides[0], s1 = mv.strides[1];
        double m00 = *(const double *)(base);
        double m01 = *(const double *)(base + s1);
        double m10 = *(const double *)(base + s0);
        double m11 = *(const double *)(base + s0 + s1);
        const double *tau = D(0), *h = D(1), *v = D(2);
        double *out = D(3);
        double b0, b1;
        if (damped) {
            const double *d = (const double *)dv.buf;
            b0 = tau[0] - d[0] * v[0] - h[0];
            b1 = tau[1] - d[1] * v[1] - h[1];
        } else {
            b0 = tau[0] - h[0];
            b1 = tau[1] - h[1];
        }
        double det = m00 * m11 - m01 * m10;
        if (!(m00 > 0.0 && det > 0.0)) {
            result = Py_False;
        } else {
            out[0] = (m11 * b0 - m01 * b1) / det;
            out[1] = (m00 * b1 - m10 * b0) / det;
            result = Py_True;
        }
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
/* One whole RK4 step of simulate._rk4_euclidean, the plant's forward
 * dynamics called back through the CPython API:
 *
 *   rk4_step(fd, q, v, tau, qs, v2, v3, v4, q_out, v_out, h) -> v_out.v_out
 *
 * fd(q, v, tau) -> a (a float64 array of m entries) is the plant's Python
 * callable (a bound pin.aba, say); qs, v2, v3, v4 are stage buffers of m
 * entries that fd sees (it must not keep them). The arithmetic is that
 * of rk4_stage and rk4_final. An exception raised by fd propagates. */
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

static PyObject *
rk4_step(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    static const char *const names[] = {"q",  "v",  "tau",   "qs",
                                        "v2", "v3", "v4", "q_out",
                                        "v_out"};
    Py_buffer views[9], ab[4];
    PyObject *a[4] = {NULL, NULL, NULL, NULL};
    PyObject *result = NULL;
    if (check_nargs("rk4_step", nargs, 11) < 0)
        return NULL;
    double h = PyFloat_AsDouble(args[10]);
    if (h == -1.0 && PyErr_Occurred())
        return NULL;
    PyObject *fd = args[0];
    PyObject *const *arr = args + 1;
    if (acquire(arr, 9, 0x1f8u, views, names) < 0)
        return NULL;
    Py_ssize_t m = count(&views[0]);
    for (int i = 1; i < 9; i++) {
        if (check_len(views, names, i, m)) {
            release(views, 9);
            return NULL;
        }
    }
    const double *q = D(0), *v = D(1);
    double *qs = D(3), *v2 = D(4), *v3 = D(5), *v4 = D(6);
    double *qo = D(7), *vo = D(8);
    double hh = 0.5 * h, h6 = h / 6.0;
    int k = 0;
    if ((a[0] = call_fd(fd, arr[0], arr[1], arr[2], &ab[0], m)) == NULL)
        goto done;
    k = 1;
    {
        const double *a1 = (const double *)ab[0].buf;
        for (Py_ssize_t i = 0; i < m; i++) {
            qs[i] = q[i] + hh * v[i];
            v2[i] = v[i] + hh * a1[i];
        }
    }
    if ((a[1] = call_fd(fd, arr[3], arr[4], arr[2], &ab[1], m)) == NULL)
        goto done;
    k = 2;
    {
        const double *a2 = (const double *)ab[1].buf;
        for (Py_ssize_t i = 0; i < m; i++) {
            qs[i] = q[i] + hh * v2[i];
            v3[i] = v[i] + hh * a2[i];
        }
    }
    if ((a[2] = call_fd(fd, arr[3], arr[5], arr[2], &ab[2], m)) == NULL)
        goto done;
    k = 3;
    {
        const double *a3 = (const double *)ab[2].buf;
        for (Py_ssize_t i = 0; i < m; i++) {
            qs[i] = q[i] + h * v3[i];
            v4[i] = v[i] + h * a3[i];
        }
    }
    if ((a[3] = call_fd(fd, arr[3], arr[6], arr[2], &ab[3], m)) == NULL)
        goto done;
    k = 4;
    {
        const double *a1 = (const double *)ab[0].buf;
        const double *a2 = (const double *)ab[1].buf;
        const double *a3 = (const double *)ab[2].buf;
        const double *a4 = (const double *)ab[3].buf;
        double vv = 0.0;
        for (Py_ssize_t i = 0; i < m; i++) {
            double sq = v[i] + 2.0 * (v2[i] + v3[i]) + v4[i];
            double sv = a1[i] + 2.0 * (a2[i] + a3[i]) + a4[i];
            double vn = v[i] + h6 * sv;
            qo[i] = q[i] + h6 * sq;
            vo[i] = vn;
            vv += vn * vn;
        }
        result = PyFloat_FromDouble(vv);
    }
done:
    for (int i = 0; i < k; i++) {
        PyBuffer_Release(&ab[i]);
        Py_DECREF(a[i]);
    }
    release(views, 9);
    return result;
}

/* The same step for a 2-DOF mimic plant, the forward dynamics of
 * solve_spd2 inside: per stage M = crba(model, data, q_stage) and
 * h = nle(model, data, q_stage, v_stage) are called back, the solve is
 * done here. rk4_step_mimic2(crba, nle, model, data, D_or_None, q, v,
 * tau, qs, v2, v3, v4, q_out, v_out, h) returns v_out.v_out, or None when
 * a stage's M is not positive definite. */
static int
mimic2_stage(PyObject *const *cb, PyObject *qo, PyObject *vo,
             const double *tau, const double *d, const double *v,
             double *acc)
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
        || mv.shape[1] != 2 || count(&hv) != 2) {
        PyErr_SetString(PyExc_ValueError,
                        "crba must give a 2x2 and nle a 2-vector of float64");
        goto out0;
    }
    {
        const char *base = (const char *)mv.buf;
        Py_ssize_t s0 = mv.strides[0], s1 = mv.strides[1];
        double m00 = *(const double *)(base);
        double m01 = *(const double *)(base + s1);
        double m10 = *(const double *)(base + s0);
        double m11 = *(const double *)(base + s0 + s1);
        const double *hh = (const double *)hv.buf;
        double b0, b1;
        if (d != NULL) {
            b0 = tau[0] - d[0] * v[0] - hh[0];
            b1 = tau[1] - d[1] * v[1] - hh[1];
        } else {
            b0 = tau[0] - hh[0];
            b1 = tau[1] - hh[1];
        }
        double det = m00 * m11 - m01 * m10;
        if (!(m00 > 0.0 && det > 0.0)) {
            status = 1;
        } else {
            acc[0] = (m11 * b0 - m01 * b1) / det;
            acc[1] = (m00 * b1 - m10 * b0) / det;
            status = 0;
        }
    }
out0:
    PyBuffer_Release(&hv);
out1:
    PyBuffer_Release(&mv);
out2:
    Py_DECREF(hobj);
    Py_DECREF(M);
    return status;
}

static PyObject *
rk4_step_mimic2(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    static const char *const names[] = {"q",  "v",  "tau",   "qs",
                                        "v2", "v3", "v4", "q_out",
                                        "v_out"};
    Py_buffer views[9], dv;
    if (check_nargs("rk4_step_mimic2", nargs, 15) < 0)
        return NULL;
    double h = PyFloat_AsDouble(args[14]);
    if (h == -1.0 && PyErr_Occurred())
        return NULL;
    PyObject *const *cb = args; /* crba, nle, model, data */
    PyObject *const *arr = args + 5;
    int damped = args[4] != Py_None;
    if (acquire(arr, 9, 0x1f8u, views, names) < 0)
        return NULL;
    const double *d = NULL;
    if (damped) {
        static const char *const dn[] = {"D"};
        if (acquire(&args[4], 1, 0, &dv, dn) < 0) {
            release(views, 9);
            return NULL;
        }
        d = (const double *)dv.buf;
    }
    PyObject *result = NULL;
    for (int i = 0; i < 9; i++) {
        if (count(&views[i]) != 2) {
            PyErr_SetString(PyExc_ValueError,
                            "rk4_step_mimic2 takes 2-vectors");
            goto done;
        }
    }
    if (damped && count(&dv) != 2) {
        PyErr_SetString(PyExc_ValueError, "D must have 2 entries");
        goto done;
    }
    {
        const double *q = D(0), *v = D(1), *tau = D(2);
        double *qs = D(3), *v2 = D(4), *v3 = D(5), *v4 = D(6);
        double *qo = D(7), *vo = D(8);
        double a1[2], a2[2], a3[2], a4[2];
        double hh = 0.5 * h, h6 = h / 6.0;
        int st;
        if ((st = mimic2_stage(cb, arr[0], arr[1], tau, d, v, a1)) != 0)
            goto status;
        for (int i = 0; i < 2; i++) {
            qs[i] = q[i] + hh * v[i];
            v2[i] = v[i] + hh * a1[i];
        }
        if ((st = mimic2_stage(cb, arr[3], arr[4], tau, d, v2, a2)) != 0)
            goto status;
        for (int i = 0; i < 2; i++) {
            qs[i] = q[i] + hh * v2[i];
            v3[i] = v[i] + hh * a2[i];
        }
        if ((st = mimic2_stage(cb, arr[3], arr[5], tau, d, v3, a3)) != 0)
            goto status;
        for (int i = 0; i < 2; i++) {
            qs[i] = q[i] + h * v3[i];
            v4[i] = v[i] + h * a3[i];
        }
        if ((st = mimic2_stage(cb, arr[3], arr[6], tau, d, v4, a4)) != 0)
            goto status;
        double vv = 0.0;
        for (int i = 0; i < 2; i++) {
            double sq = v[i] + 2.0 * (v2[i] + v3[i]) + v4[i];
            double sv = a1[i] + 2.0 * (a2[i] + a3[i]) + a4[i];
            double vn = v[i] + h6 * sv;
            qo[i] = q[i] + h6 * sq;
            vo[i] = vn;
            vv += vn * vn;
        }
        result = PyFloat_FromDouble(vv);
        goto done;
    status:
        if (st == 1) {
            result = Py_None;
            Py_INCREF(result);
        }
    }
done:
    if (damped)
        PyBuffer_Release(&dv);
    release(views, 9);
    return result;
}

static PyMethodDef methods[] = {
    {"fidc", (PyCFunction)(void (*)(void))fidc, METH_FASTCALL,
     "fidc(power, q, q_d, v, v_d, a_d, Kp, Kd, w, p, out, exponents, "
     "sqrt_flags): the commanded acceleration of Eq. (7) into out."},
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
     "rk4_step(fd, q, v, tau, qs, v2, v3, v4, q_out, v_out, h): one RK4 "
     "step calling fd(q, v, tau) four times; returns v_out . v_out."},
    {"rk4_step_mimic2", (PyCFunction)(void (*)(void))rk4_step_mimic2,
     METH_FASTCALL,
     "rk4_step_mimic2(crba, nle, model, data, D, q, v, tau, qs, v2, v3, "
     "v4, q_out, v_out, h): rk4_step for a 2-DOF mimic plant; None if a "
     "mass matrix is not positive definite."},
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
