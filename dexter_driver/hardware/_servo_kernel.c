/*
 * The servo step's per-joint loops in C: encoders, cable coupling, PID, motor friction
 * compensation, transmissions and Dahl friction.
 *
 * Each function is the exact counterpart of a Python method of dexter_driver.hardware
 * (named in its comment): the same IEEE double operations in the same order, so that
 * both paths give bit-identical results (built with -ffp-contract=off: no fused
 * multiply-add). The state stays in the Python objects' lists, which these functions
 * read and update in place; the constants come as flat arrays of doubles ('d' buffers).
 * test/test_servo_kernel.py holds both paths to the same bits.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>

#define MAX_JOINTS 64

typedef struct {
    Py_buffer view;
    const double *data;
    Py_ssize_t len;
} Doubles;

static int doubles_get(PyObject *obj, Doubles *d, const char *what)
{
    if (PyObject_GetBuffer(obj, &d->view, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT) < 0)
        return -1;
    if (d->view.itemsize != sizeof(double) || d->view.format == NULL || strcmp(d->view.format, "d") != 0) {
        PyBuffer_Release(&d->view);
        PyErr_Format(PyExc_TypeError, "%s must be a buffer of doubles", what);
        return -1;
    }
    d->data = (const double *)d->view.buf;
    d->len = d->view.len / (Py_ssize_t)sizeof(double);
    return 0;
}

/* Read n floats of a sequence (a list or a tuple: the servo path's values). */
static int read_floats(PyObject *seq, double *out, Py_ssize_t n, const char *what)
{
    PyObject *fast = PySequence_Fast(seq, what);
    if (fast == NULL)
        return -1;
    if (PySequence_Fast_GET_SIZE(fast) < n) {
        Py_DECREF(fast);
        PyErr_Format(PyExc_ValueError, "%s needs %zd values", what, n);
        return -1;
    }
    PyObject **items = PySequence_Fast_ITEMS(fast);
    for (Py_ssize_t i = 0; i < n; i++) {
        out[i] = PyFloat_AsDouble(items[i]);
        if (out[i] == -1.0 && PyErr_Occurred()) {
            Py_DECREF(fast);
            return -1;
        }
    }
    Py_DECREF(fast);
    return 0;
}

static PyObject *new_list(const double *values, Py_ssize_t n)
{
    PyObject *list = PyList_New(n);
    if (list == NULL)
        return NULL;
    for (Py_ssize_t i = 0; i < n; i++) {
        PyObject *f = PyFloat_FromDouble(values[i]);
        if (f == NULL) {
            Py_DECREF(list);
            return NULL;
        }
        PyList_SET_ITEM(list, i, f);
    }
    return list;
}

/* Store n floats into an existing list of at least n items (in place). */
static int store_floats(PyObject *list, const double *values, Py_ssize_t n, const char *what)
{
    if (!PyList_Check(list) || PyList_GET_SIZE(list) < n) {
        PyErr_Format(PyExc_TypeError, "%s must be a list of %zd floats", what, n);
        return -1;
    }
    for (Py_ssize_t i = 0; i < n; i++) {
        PyObject *f = PyFloat_FromDouble(values[i]);
        if (f == NULL)
            return -1;
        PyObject *old = PyList_GET_ITEM(list, i);
        PyList_SET_ITEM(list, i, f);
        Py_XDECREF(old);
    }
    return 0;
}

static int check_n(Py_ssize_t n)
{
    if (n < 1 || n > MAX_JOINTS) {
        PyErr_Format(PyExc_ValueError, "between 1 and %d joints, got %zd", MAX_JOINTS, n);
        return -1;
    }
    return 0;
}

/*
 * Coupling products: ops is a flat array of (target, source, c) triples in the order the
 * Python method (dexter_model.coupling.Coupling) performs them. ``add``: out[t] += c * in[s]
 * (C q, C^T tau: sources are the input); else out[t] -= c * out[s] (the substitutions).
 */
static void coupling_ops(const Doubles *ops, const double *in, double *out, Py_ssize_t n, int add)
{
    for (Py_ssize_t i = 0; i < n; i++)
        out[i] = in[i];
    for (Py_ssize_t k = 0; k + 2 < ops->len; k += 3) {
        Py_ssize_t t = (Py_ssize_t)ops->data[k], s = (Py_ssize_t)ops->data[k + 1];
        double c = ops->data[k + 2];
        if (add)
            out[t] += c * in[s];
        else
            out[t] -= c * out[s];
    }
}

static int ops_in_range(const Doubles *ops, Py_ssize_t n, const char *what)
{
    for (Py_ssize_t k = 0; k + 2 < ops->len; k += 3) {
        double t = ops->data[k], s = ops->data[k + 1];
        if (!(t >= 0 && t < n && s >= 0 && s < n)) {
            PyErr_Format(PyExc_ValueError, "%s: a joint index outside 0..%zd", what, n - 1);
            return -1;
        }
    }
    return 0;
}

/* coupling(ops, values, add) -> list: one of Coupling.apply/solve/apply_transpose/solve_transpose. */
static PyObject *coupling(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    if (nargs != 3) {
        PyErr_SetString(PyExc_TypeError, "coupling(ops, values, add)");
        return NULL;
    }
    Py_ssize_t n = PySequence_Size(args[1]);
    if (n < 0 || check_n(n) < 0)
        return NULL;
    Doubles ops;
    if (doubles_get(args[0], &ops, "ops") < 0)
        return NULL;
    double in[MAX_JOINTS], out[MAX_JOINTS];
    PyObject *result = NULL;
    if (ops_in_range(&ops, n, "coupling") == 0 && read_floats(args[1], in, n, "values") == 0) {
        coupling_ops(&ops, in, out, n, PyObject_IsTrue(args[2]));
        result = new_list(out, n);
    }
    PyBuffer_Release(&ops.view);
    return result;
}

/*
 * encoders_read(q, position, velocity, scales, alpha, period) -> (counts, position, velocity)
 * Encoders.read: scales holds (counts per rad, rad per count) per joint.
 */
static PyObject *encoders_read(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    if (nargs != 6) {
        PyErr_SetString(PyExc_TypeError, "encoders_read(q, position, velocity, scales, alpha, period)");
        return NULL;
    }
    Py_ssize_t n = PySequence_Size(args[1]);
    if (n < 0 || check_n(n) < 0)
        return NULL;
    double q[MAX_JOINTS], last[MAX_JOINTS], v[MAX_JOINTS], p[MAX_JOINTS], vel[MAX_JOINTS];
    double alpha = PyFloat_AsDouble(args[4]), period = PyFloat_AsDouble(args[5]);
    if (PyErr_Occurred() || read_floats(args[0], q, n, "q") < 0 || read_floats(args[1], last, n, "position") < 0
        || read_floats(args[2], v, n, "velocity") < 0)
        return NULL;
    Doubles scales;
    if (doubles_get(args[3], &scales, "scales") < 0)
        return NULL;
    if (scales.len < 2 * n) {
        PyBuffer_Release(&scales.view);
        PyErr_SetString(PyExc_ValueError, "scales needs two values per joint");
        return NULL;
    }
    PyObject *count_list = PyList_New(n);
    if (count_list == NULL) {
        PyBuffer_Release(&scales.view);
        return NULL;
    }
    for (Py_ssize_t j = 0; j < n; j++) {
        /* Python's round() of a float: round half to even, as rint in the default rounding mode; an
         * integer count has no sign of zero (+ 0.0 turns rint's -0.0 into 0.0, as the int 0 gives). */
        double c = rint(q[j] * scales.data[2 * j]) + 0.0;
        p[j] = c * scales.data[2 * j + 1];
        vel[j] = v[j] + alpha * ((p[j] - last[j]) / period - v[j]);
        PyObject *count = PyLong_FromDouble(c);
        if (count == NULL) {
            Py_DECREF(count_list);
            PyBuffer_Release(&scales.view);
            return NULL;
        }
        PyList_SET_ITEM(count_list, j, count);
    }
    PyBuffer_Release(&scales.view);
    PyObject *position = new_list(p, n), *velocity = new_list(vel, n);
    if (position == NULL || velocity == NULL) {
        Py_XDECREF(position);
        Py_XDECREF(velocity);
        Py_DECREF(count_list);
        return NULL;
    }
    return Py_BuildValue("(NNN)", count_list, position, velocity);
}

/*
 * pid_update(reference, reference_velocity, position, velocity, feedforward, last, integral, jump,
 *            still, last_position, constants, period, still_after) -> torque list
 * JointPid.update; integral, jump, still and last_position are updated in place; constants holds
 * (kp, ki, kd, decay, unweighted, limit, bound, boosted, band) per joint.
 */
static PyObject *pid_update(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    if (nargs != 13) {
        PyErr_SetString(PyExc_TypeError, "pid_update(reference, reference_velocity, position, velocity, "
                                         "feedforward, last, integral, jump, still, last_position, constants, "
                                         "period, still_after)");
        return NULL;
    }
    Py_ssize_t n = PySequence_Size(args[0]);
    if (n < 0 || check_n(n) < 0)
        return NULL;
    double r[MAX_JOINTS], rv[MAX_JOINTS], y[MAX_JOINTS], v[MAX_JOINTS], ff[MAX_JOINTS], lr[MAX_JOINTS];
    double integral[MAX_JOINTS], jump[MAX_JOINTS], still[MAX_JOINTS], ly[MAX_JOINTS], torque[MAX_JOINTS];
    double period = PyFloat_AsDouble(args[11]);
    double still_after = PyErr_Occurred() ? 0.0 : PyFloat_AsDouble(args[12]);
    if (PyErr_Occurred() || read_floats(args[0], r, n, "reference") < 0
        || read_floats(args[1], rv, n, "reference_velocity") < 0 || read_floats(args[2], y, n, "position") < 0
        || read_floats(args[3], v, n, "velocity") < 0 || read_floats(args[4], ff, n, "feedforward") < 0
        || read_floats(args[5], lr, n, "last reference") < 0 || read_floats(args[6], integral, n, "integral") < 0
        || read_floats(args[7], jump, n, "jump") < 0 || read_floats(args[8], still, n, "still") < 0
        || read_floats(args[9], ly, n, "last position") < 0)
        return NULL;
    Doubles k;
    if (doubles_get(args[10], &k, "constants") < 0)
        return NULL;
    if (k.len < 9 * n) {
        PyBuffer_Release(&k.view);
        PyErr_SetString(PyExc_ValueError, "constants needs nine values per joint");
        return NULL;
    }
    for (Py_ssize_t j = 0; j < n; j++) {
        const double *c = k.data + 9 * j;
        double kp = c[0], ki = c[1], kd = c[2], decay = c[3], unweighted = c[4], limit = c[5], bound = c[6];
        double boosted = c[7], band = c[8];
        double jp = jump[j] * decay + (r[j] - lr[j] - rv[j] * period);
        jump[j] = jp;
        double error = r[j] - unweighted * jp - y[j];
        double raw = kp * error + ki * integral[j] + kd * (rv[j] - v[j]) + ff[j];
        double tau = raw > limit ? limit : (raw < -limit ? -limit : raw);
        double st = y[j] == ly[j] ? still[j] + 1.0 : 0.0;
        still[j] = st;
        ly[j] = y[j];
        if (tau == raw || raw * error <= 0.0) {
            double rate = (st >= still_after && (error > band || error < -band)) ? boosted : 1.0;
            double i = integral[j] + rate * error * period;
            integral[j] = i > bound ? bound : (i < -bound ? -bound : i);
        }
        torque[j] = tau;
    }
    PyBuffer_Release(&k.view);
    if (store_floats(args[6], integral, n, "integral") < 0 || store_floats(args[7], jump, n, "jump") < 0
        || store_floats(args[8], still, n, "still") < 0 || store_floats(args[9], ly, n, "last position") < 0)
        return NULL;
    return new_list(torque, n);
}

/*
 * friction_compensated(torque, reference, phi, constants, apply_ops, apply_transpose_ops, limits) -> list
 * The cable servo's output: the PID torque plus MotorFrictionCompensation.torque(reference, phi),
 * clamped to the effort limits as DriverCore._step_cable does. constants holds (f, 1 / e) per motor.
 */
static PyObject *friction_compensated(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    if (nargs != 7) {
        PyErr_SetString(PyExc_TypeError, "friction_compensated(torque, reference, phi, constants, apply_ops, "
                                         "apply_transpose_ops, limits)");
        return NULL;
    }
    Py_ssize_t n = PySequence_Size(args[0]);
    if (n < 0 || check_n(n) < 0)
        return NULL;
    double torque[MAX_JOINTS], ref[MAX_JOINTS], phi[MAX_JOINTS], limits[MAX_JOINTS];
    double target[MAX_JOINTS], motor[MAX_JOINTS], comp[MAX_JOINTS], out[MAX_JOINTS];
    if (read_floats(args[0], torque, n, "torque") < 0 || read_floats(args[1], ref, n, "reference") < 0
        || read_floats(args[2], phi, n, "phi") < 0 || read_floats(args[6], limits, n, "limits") < 0)
        return NULL;
    Doubles k, apply, transpose;
    if (doubles_get(args[3], &k, "constants") < 0)
        return NULL;
    if (doubles_get(args[4], &apply, "apply_ops") < 0) {
        PyBuffer_Release(&k.view);
        return NULL;
    }
    if (doubles_get(args[5], &transpose, "apply_transpose_ops") < 0) {
        PyBuffer_Release(&k.view);
        PyBuffer_Release(&apply.view);
        return NULL;
    }
    PyObject *result = NULL;
    if (k.len < 2 * n)
        PyErr_SetString(PyExc_ValueError, "constants needs two values per motor");
    else if (ops_in_range(&apply, n, "apply_ops") == 0 && ops_in_range(&transpose, n, "apply_transpose_ops") == 0) {
        coupling_ops(&apply, ref, target, n, 1);
        for (Py_ssize_t i = 0; i < n; i++) {
            double f = k.data[2 * i], x = (target[i] - phi[i]) * k.data[2 * i + 1];
            motor[i] = x >= 1.0 ? f : (x <= -1.0 ? -f : f * x);
        }
        coupling_ops(&transpose, motor, comp, n, 1);
        for (Py_ssize_t i = 0; i < n; i++) {
            /* max(-m, min(m, a + b)) of Python floats */
            double m = limits[i], s = torque[i] + comp[i];
            double low = s < m ? s : m;
            out[i] = low > -m ? low : -m;
        }
        result = new_list(out, n);
    }
    PyBuffer_Release(&k.view);
    PyBuffer_Release(&apply.view);
    PyBuffer_Release(&transpose.view);
    return result;
}

/*
 * dahl_update(q, last, torque, active) -> None
 * DahlFriction.update: torque is updated in place (the caller keeps q as the last position);
 * active holds (index, Fc, sigma / Fc) per joint with friction.
 */
static PyObject *dahl_update(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    if (nargs != 4) {
        PyErr_SetString(PyExc_TypeError, "dahl_update(q, last, torque, active)");
        return NULL;
    }
    Py_ssize_t n = PySequence_Size(args[2]);
    if (n < 0 || check_n(n) < 0)
        return NULL;
    double q[MAX_JOINTS], last[MAX_JOINTS], torque[MAX_JOINTS];
    if (read_floats(args[0], q, n, "q") < 0 || read_floats(args[1], last, n, "last") < 0
        || read_floats(args[2], torque, n, "torque") < 0)
        return NULL;
    Doubles active;
    if (doubles_get(args[3], &active, "active") < 0)
        return NULL;
    for (Py_ssize_t a = 0; a + 2 < active.len; a += 3) {
        double index = active.data[a];
        if (!(index >= 0 && index < n)) {
            PyBuffer_Release(&active.view);
            PyErr_SetString(PyExc_ValueError, "active: a joint index out of range");
            return NULL;
        }
        Py_ssize_t j = (Py_ssize_t)index;
        double fc = active.data[a + 1], rate = active.data[a + 2], dx = q[j] - last[j];
        if (dx > 0.0)
            torque[j] = fc + (torque[j] - fc) * exp(-rate * dx);
        else if (dx < 0.0)
            torque[j] = -fc + (torque[j] + fc) * exp(rate * dx);
    }
    PyBuffer_Release(&active.view);
    if (store_floats(args[2], torque, n, "torque") < 0)
        return NULL;
    Py_RETURN_NONE;
}

/*
 * transmission_step(torque, q, qd, phi, omega, constants, period, ops, friction)
 *   -> (link torques, cable torques, motor torques)
 * TransmissionModel.step after its DahlFriction.update (friction: the updated Dahl torques):
 * phi and omega are updated in place. ops is None for an uncoupled arm, else the coupling's
 * (solve_transpose, apply, apply_transpose) op arrays; constants holds (K, D, B, limit, inverse,
 * impulse) per transmission.
 */
static PyObject *transmission_step(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    if (nargs != 9) {
        PyErr_SetString(PyExc_TypeError, "transmission_step(torque, q, qd, phi, omega, constants, period, ops, "
                                         "friction)");
        return NULL;
    }
    Py_ssize_t n = PySequence_Size(args[0]);
    if (n < 0 || check_n(n) < 0)
        return NULL;
    double torque[MAX_JOINTS], q[MAX_JOINTS], qd[MAX_JOINTS], phi[MAX_JOINTS], omega[MAX_JOINTS];
    double u[MAX_JOINTS], s[MAX_JOINTS], sd[MAX_JOINTS], cable[MAX_JOINTS], applied[MAX_JOINTS];
    double link[MAX_JOINTS], friction[MAX_JOINTS];
    double h = PyFloat_AsDouble(args[6]);
    if (PyErr_Occurred() || read_floats(args[0], torque, n, "torque") < 0 || read_floats(args[1], q, n, "q") < 0
        || read_floats(args[2], qd, n, "qd") < 0 || read_floats(args[3], phi, n, "phi") < 0
        || read_floats(args[4], omega, n, "omega") < 0 || read_floats(args[8], friction, n, "friction") < 0)
        return NULL;
    int have_ops = args[7] != Py_None, got = 0;
    if (have_ops && (!PyTuple_Check(args[7]) || PyTuple_GET_SIZE(args[7]) != 3)) {
        PyErr_SetString(PyExc_TypeError, "ops must be None or (solve_transpose, apply, apply_transpose)");
        return NULL;
    }
    Doubles k, ops[3];
    if (doubles_get(args[5], &k, "constants") < 0)
        return NULL;
    PyObject *result = NULL;
    for (; have_ops && got < 3; got++) {
        if (doubles_get(PyTuple_GET_ITEM(args[7], got), &ops[got], "ops") < 0)
            goto done;
        if (ops_in_range(&ops[got], n, "ops") < 0) {
            got++;
            goto done;
        }
    }
    if (k.len < 6 * n) {
        PyErr_SetString(PyExc_ValueError, "constants needs six values per transmission");
        goto done;
    }
    if (have_ops) {
        coupling_ops(&ops[0], torque, u, n, 0);
        coupling_ops(&ops[1], q, s, n, 1);
        coupling_ops(&ops[1], qd, sd, n, 1);
    } else {
        for (Py_ssize_t i = 0; i < n; i++) {
            u[i] = torque[i];
            s[i] = q[i];
            sd[i] = qd[i];
        }
    }
    for (Py_ssize_t i = 0; i < n; i++) {
        const double *c = k.data + 6 * i;
        double K = c[0], D = c[1], B = c[2], limit = c[3], inverse = c[4], impulse = c[5];
        double ui = u[i] > limit ? limit : (u[i] < -limit ? -limit : u[i]);
        double ts = K * (phi[i] - s[i]) + D * (omega[i] - sd[i]);
        double w = (B * omega[i] + h * (ui - ts)) * inverse;
        if (w > impulse)
            w -= impulse;
        else if (w < -impulse)
            w += impulse;
        else
            w = 0.0;
        omega[i] = w;
        phi[i] = phi[i] + h * w;
        cable[i] = ts;
        applied[i] = ui;
    }
    if (have_ops)
        coupling_ops(&ops[2], cable, link, n, 1);
    else
        for (Py_ssize_t i = 0; i < n; i++)
            link[i] = cable[i];
    for (Py_ssize_t i = 0; i < n; i++)
        link[i] = link[i] - friction[i];
    if (store_floats(args[3], phi, n, "phi") < 0 || store_floats(args[4], omega, n, "omega") < 0)
        goto done;
    result = Py_BuildValue("(NNN)", new_list(link, n), new_list(cable, n), new_list(applied, n));
done:
    for (int i = 0; i < got; i++)
        PyBuffer_Release(&ops[i].view);
    PyBuffer_Release(&k.view);
    return result;
}

static PyMethodDef methods[] = {
    {"coupling", (PyCFunction)(void (*)(void))coupling, METH_FASTCALL, "Coupling product or substitution."},
    {"encoders_read", (PyCFunction)(void (*)(void))encoders_read, METH_FASTCALL, "Encoders.read."},
    {"pid_update", (PyCFunction)(void (*)(void))pid_update, METH_FASTCALL, "JointPid.update."},
    {"friction_compensated", (PyCFunction)(void (*)(void))friction_compensated, METH_FASTCALL,
     "PID torque plus motor friction compensation, clamped."},
    {"dahl_update", (PyCFunction)(void (*)(void))dahl_update, METH_FASTCALL, "DahlFriction.update."},
    {"transmission_step", (PyCFunction)(void (*)(void))transmission_step, METH_FASTCALL,
     "TransmissionModel.step with the Dahl friction."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_servo_kernel",
                                    "The servo step's per-joint loops in C (bit-identical to the Python path).",
                                    -1, methods};

PyMODINIT_FUNC PyInit__servo_kernel(void)
{
    return PyModule_Create(&module);
}
