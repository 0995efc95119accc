/*
 * geobound._geobound: the CPython extension behind the geobound package. numpy in,
 * numpy out, over the public C API (geobound.h) only.
 *
 * Written against Python's stable ABI (Py_LIMITED_API 3.9: heap types from specs,
 * struct sequences for results) and numpy's C API. The library is linked in statically,
 * its symbols hidden, so the module is one file beside its Python sources.
 *
 * Invariants
 * - Every call into the library that can take long (marching many sources, exact
 *   geodesics, the fill, building, loading and saving forms, queries) runs with the
 *   GIL released. Inputs are converted and outputs allocated before, with the GIL, and
 *   results boxed after.
 * - Those calls pass a progress callback, always: on the calling thread it takes the
 *   GIL back, runs PyErr_CheckSignals() (Ctrl-C) and the user's callback, gives the GIL
 *   up again and returns non-zero to stop when either raised or the callback returned
 *   true. The library then frees what it made and returns GEOB_ECANCELED, and the
 *   pending exception (KeyboardInterrupt, the callback's) is what Python sees; a true
 *   return raises geobound.CanceledError.
 * - geob_errmsg() is per thread; it is read on the thread that made the call, which is
 *   the one that released the GIL, so the message is always the call's own.
 * - A Mesh owns its geob_mesh, or borrows it from the Fill or Form it came from and
 *   holds a reference to that object. Arrays that view library memory (vertices,
 *   faces) are read-only and keep their Mesh alive through numpy's base object.
 * - Module state (the exception and result types) is created once by PyInit (one
 *   interpreter: single-phase initialisation); nothing changes it afterwards.
 *
 * Cost: conversions are one pass over each input (a copy only where the dtype or the
 * layout is not the library's); outputs are written by the library straight into the
 * numpy arrays returned, except answers, which are scattered from geob_answer rows
 * into one array per field in one pass (bench/bench_python.py: query_pairs of 100,000
 * pairs within the noise of geob_query_pairs() through ctypes).
 */
#define Py_LIMITED_API 0x03090000
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <numpy/arrayobject.h>

#include <geobound.h>

#include <math.h>
#include <stdlib.h>
#include <stdint.h>
#include <string.h>

PyMODINIT_FUNC PyInit__geobound(void);

/* ------------------------------------------------------------------ module state */

static PyObject *error_base;                      /* geobound.Error */
static PyObject *error_types[GEOB_EMISMATCH + 1]; /* one subclass per status; [0] unused */
static PyTypeObject *mesh_type, *form_type, *fill_handle_type;
static PyTypeObject *rim_loop_type, *problem_type, *fill_type, *fill_loop_type;
static PyTypeObject *answers_type, *answer_type, *field_type, *pairwise_type;

/* ------------------------------------------------------------------ errors */

/* Raise the geobound.Error subclass of `st` with the calling thread's message; where a
 * Python exception is already pending (Ctrl-C, a callback that raised), keep it. */
static PyObject *raise_message(geob_status st, const char *msg);

static PyObject *raise_status(geob_status st)
{
    return raise_message(st, geob_errmsg());
}

/* The error of status st with its message (the library's, or a message of one's own). */
static PyObject *raise_message(geob_status st, const char *msg)
{
    if (PyErr_Occurred())
        return NULL;
    if (!msg || !*msg)
        msg = geob_strerror(st);
    if (st == GEOB_ECANCELED && !*geob_errmsg())
        msg = "canceled by the progress callback";
    PyObject *type = st > 0 && st <= GEOB_EMISMATCH ? error_types[st] : error_base;
    PyObject *exc = PyObject_CallFunction(type, "s", msg);
    if (!exc)
        return NULL;
    PyObject *code = PyLong_FromLong((long)st);
    PyObject *name = PyUnicode_FromString(geob_strerror(st));
    PyObject *text = PyUnicode_FromString(msg);
    if (code && name && text && PyObject_SetAttrString(exc, "status", code) == 0 &&
        PyObject_SetAttrString(exc, "status_name", name) == 0 &&
        PyObject_SetAttrString(exc, "message", text) == 0)
        PyErr_SetObject(type, exc);
    Py_XDECREF(code);
    Py_XDECREF(name);
    Py_XDECREF(text);
    Py_DECREF(exc);
    return NULL;
}

/* ------------------------------------------------------------------ progress, cancel */

typedef struct progress_ctx {
    PyObject *callback;   /* the user's callable (borrowed), or NULL */
    PyThreadState *saved; /* the calling thread's state while the GIL is released */
} progress_ctx;

static const char *stage_name(geob_stage stage)
{
    switch (stage) {
    case GEOB_STAGE_FMM: return "fmm";
    case GEOB_STAGE_SAMPLE: return "sample";
    case GEOB_STAGE_DISSIM: return "dissim";
    case GEOB_STAGE_CMDS: return "cmds";
    case GEOB_STAGE_LSMDS: return "lsmds";
    case GEOB_STAGE_QUERY: return "query";
    case GEOB_STAGE_VERTICES: return "vertices";
    case GEOB_STAGE_FILL: return "fill";
    }
    return "unknown";
}

/* The library calls this on the thread that entered it, about every 50 ms: take the
 * GIL, let Python handle signals, tell the user's callback, and give the GIL back. */
static int forward_progress(void *user, const geob_progress *p)
{
    progress_ctx *ctx = user;
    if (ctx->saved)
        PyEval_RestoreThread(ctx->saved);
    int stop = 0;
    if (PyErr_CheckSignals() < 0) {
        stop = 1;
    } else if (ctx->callback) {
        PyObject *r = PyObject_CallFunction(ctx->callback, "sdd", stage_name(p->stage), p->fraction,
                                            p->stress);
        if (!r) {
            stop = 1;
        } else {
            int truth = PyObject_IsTrue(r);
            Py_DECREF(r);
            stop = truth != 0; /* true, or an error (-1) raised by __bool__ */
        }
    }
    if (ctx->saved)
        ctx->saved = PyEval_SaveThread();
    return stop;
}

static int progress_init(progress_ctx *ctx, PyObject *callback)
{
    ctx->callback = callback == Py_None ? NULL : callback;
    ctx->saved = NULL;
    if (ctx->callback && !PyCallable_Check(ctx->callback)) {
        PyErr_SetString(PyExc_TypeError, "progress: must be callable(stage, fraction, stress) "
                                         "or None");
        return -1;
    }
    return 0;
}

/* Run `call` (an expression of type geob_status) with the GIL released; the progress
 * callback re-acquires it through ctx. */
#define WITHOUT_GIL(ctx, st, call)         \
    do {                                   \
        (ctx).saved = PyEval_SaveThread(); \
        (st) = (call);                     \
        PyEval_RestoreThread((ctx).saved); \
        (ctx).saved = NULL;                \
    } while (0)

/* ------------------------------------------------------------------ array helpers */

/* A new C-contiguous array of `type`. */
static PyArrayObject *new_array(int nd, npy_intp *dims, int type)
{
    return (PyArrayObject *)PyArray_SimpleNew(nd, dims, type);
}

/* A read-only array over library memory that keeps `owner` alive. */
static PyObject *view_array(PyObject *owner, int nd, npy_intp *dims, int type, const void *data)
{
    PyObject *a = PyArray_New(&PyArray_Type, nd, dims, type, NULL, (void *)data, 0,
                              NPY_ARRAY_C_CONTIGUOUS | NPY_ARRAY_ALIGNED, NULL);
    if (!a)
        return NULL;
    Py_INCREF(owner);
    if (PyArray_SetBaseObject((PyArrayObject *)a, owner) < 0) {
        Py_DECREF(a);
        return NULL;
    }
    return a;
}

/* Any array-like as an ndarray of its own dtype, checked: `ndim` dimensions, the last
 * of `cols` entries (cols 0: any), integers (ints_only) or real numbers. An empty input
 * of any numeric dtype is accepted (np.asarray([]) is float64). */
static PyArrayObject *checked_array(PyObject *obj, const char *name, int ndim, npy_intp cols,
                                    int ints_only, const char *what)
{
    PyArrayObject *a = (PyArrayObject *)PyArray_FromAny(obj, NULL, 0, 0, 0, NULL);
    if (!a) {
        PyErr_Clear();
        PyErr_Format(PyExc_ValueError, "%s: not an array; need %s", name, what);
        return NULL;
    }
    int type = PyArray_TYPE(a);
    int is_int = PyTypeNum_ISINTEGER(type);
    int ok_type = is_int || (!ints_only && PyTypeNum_ISFLOAT(type)) ||
                  (PyArray_SIZE(a) == 0 && PyTypeNum_ISNUMBER(type) && !PyTypeNum_ISCOMPLEX(type));
    if (!ok_type) {
        PyObject *dt = PyObject_Str((PyObject *)PyArray_DESCR(a));
        PyErr_Format(PyExc_ValueError, "%s: dtype %S; need %s", name, dt ? dt : Py_None, what);
        Py_XDECREF(dt);
        Py_DECREF(a);
        return NULL;
    }
    if (PyArray_NDIM(a) != ndim || (cols && PyArray_DIM(a, ndim - 1) != cols)) {
        PyObject *shape = PyObject_GetAttrString((PyObject *)a, "shape");
        PyErr_Format(PyExc_ValueError, "%s: shape %S; need %s", name, shape ? shape : Py_None,
                     what);
        Py_XDECREF(shape);
        Py_DECREF(a);
        return NULL;
    }
    return a;
}

/* Vertex ids from any integer array of `ndim` dimensions (cols in the last, 0 = any),
 * each < limit, into a new buffer of geob_id (PyMem_Free it). */
static geob_id *ids_from(PyObject *obj, const char *name, int ndim, npy_intp cols, size_t limit,
                         const char *limit_what, const char *what, size_t *n_out)
{
    PyArrayObject *a = checked_array(obj, name, ndim, cols, 1, what);
    if (!a)
        return NULL;
    PyArrayObject *c = (PyArrayObject *)PyArray_FROM_OTF((PyObject *)a, NPY_INT64,
                                                         NPY_ARRAY_IN_ARRAY | NPY_ARRAY_FORCECAST);
    Py_DECREF(a);
    if (!c)
        return NULL;
    size_t n = (size_t)PyArray_SIZE(c);
    const int64_t *v = PyArray_DATA(c);
    geob_id *ids = PyMem_Malloc((n ? n : 1) * sizeof *ids);
    if (!ids) {
        Py_DECREF(c);
        PyErr_NoMemory();
        return NULL;
    }
    for (size_t k = 0; k < n; k++) {
        if (v[k] < 0 || (uint64_t)v[k] >= limit) {
            size_t per = cols ? (size_t)cols : 1;
            if (limit == 0)
                PyErr_Format(PyExc_ValueError, "%s: %lld is not a vertex id: %s no vertices", name,
                             (long long)v[k], limit_what);
            else if (ndim == 2)
                PyErr_Format(PyExc_ValueError,
                             "%s: [%zu, %zu] = %lld is not a vertex id: %s "
                             "%zu vertices (0..%zu)",
                             name, k / per, k % per, (long long)v[k], limit_what, limit, limit - 1);
            else
                PyErr_Format(PyExc_ValueError,
                             "%s: [%zu] = %lld is not a vertex id: %s %zu "
                             "vertices (0..%zu)",
                             name, k, (long long)v[k], limit_what, limit, limit - 1);
            PyMem_Free(ids);
            Py_DECREF(c);
            return NULL;
        }
        ids[k] = (geob_id)v[k];
    }
    Py_DECREF(c);
    *n_out = n / (cols ? (size_t)cols : 1);
    return ids;
}

/* One vertex id, < limit. */
static int id_from(PyObject *obj, const char *name, size_t limit, geob_id *out)
{
    /* a bool is an int to Python, but True for vertex 1 is a slip, not an id */
    if (!PyIndex_Check(obj) || PyBool_Check(obj)) {
        PyErr_Format(PyExc_TypeError, "%s: a vertex id (int), not %R", name, obj);
        return -1;
    }
    PyObject *as_int = PyNumber_Index(obj);
    if (!as_int)
        return -1;
    long long v = PyLong_AsLongLong(as_int);
    Py_DECREF(as_int);
    if (v == -1 && PyErr_Occurred())
        return -1;
    if (v < 0 || (unsigned long long)v >= limit) {
        if (limit == 0)
            PyErr_Format(PyExc_ValueError,
                         "%s: %lld is not a vertex id: the mesh has no "
                         "vertices",
                         name, v);
        else
            PyErr_Format(PyExc_ValueError,
                         "%s: %lld is not a vertex id: the mesh has %zu "
                         "vertices (0..%zu)",
                         name, v, limit, limit - 1);
        return -1;
    }
    *out = (geob_id)v;
    return 0;
}

/* Which of `names` (NULL-terminated) `text` is, or ValueError naming the argument. */
static int choice(const char *text, const char *name, const char *const *names, int *out)
{
    for (int k = 0; names[k]; k++) {
        if (strcmp(text, names[k]) == 0) {
            *out = k;
            return 0;
        }
    }
    PyErr_Format(PyExc_ValueError, "%s: '%s'; use '%s' or '%s'", name, text, names[0], names[1]);
    return -1;
}

static const char *const geodesics_names[] = {"fmm", "exact", NULL};  /* = geob_geodesics */
static const char *const bounds_names[] = {"tight", "paper", NULL};   /* = geob_bounds */
static const char *const estimate_names[] = {"filled", "form", NULL}; /* = geob_estimate */
static const char *const solver_names[] = {"lbfgs", "smacof", NULL};  /* = geob_solver */

/* A struct sequence of `type` from `n` new references (stolen; NULL: fails, all freed). */
static PyObject *record(PyTypeObject *type, int n, PyObject **items)
{
    PyObject *r = NULL;
    for (int k = 0; k < n; k++)
        if (!items[k])
            goto fail;
    if (!(r = PyStructSequence_New(type)))
        goto fail;
    for (int k = 0; k < n; k++)
        PyStructSequence_SetItem(r, k, items[k]);
    return r;
fail:
    for (int k = 0; k < n; k++)
        Py_XDECREF(items[k]);
    return NULL;
}

static PyObject *id_or_none(geob_id v)
{
    if (v == GEOB_NONE)
        Py_RETURN_NONE;
    return PyLong_FromUnsignedLong(v);
}

/* ------------------------------------------------------------------ Mesh */

typedef struct mesh_object {
    PyObject_HEAD const geob_mesh *mesh;
    geob_mesh *owned;           /* == mesh when this object owns it, else NULL */
    PyObject *owner;            /* the Fill handle or Form that owns mesh, or NULL */
    PyObject *model;            /* Form made from it for queries (n_samples 0), or NULL */
    geob_fmm_workspace *fmm_ws; /* kept for the next distance() call */
    geob_exact_workspace *exact_ws;
    int ws_busy; /* a distance() call without the GIL is using them */
} mesh_object;

typedef struct form_object {
    PyObject_HEAD geob_form *form;
} form_object;

typedef struct fill_handle_object {
    PyObject_HEAD geob_fill *fill;
} fill_handle_object;

static void free_object(PyObject *self)
{
    PyTypeObject *type = Py_TYPE(self);
    freefunc tp_free = (freefunc)PyType_GetSlot(type, Py_tp_free);
    tp_free(self);
    Py_DECREF(type);
}

static PyObject *alloc_object(PyTypeObject *type)
{
    allocfunc tp_alloc = (allocfunc)PyType_GetSlot(type, Py_tp_alloc);
    return tp_alloc(type, 0);
}

/* A Mesh object over `mesh`: owned (owner NULL) or borrowed from owner. */
static PyObject *wrap_mesh(const geob_mesh *mesh, geob_mesh *owned, PyObject *owner)
{
    mesh_object *m = (mesh_object *)alloc_object(mesh_type);
    if (!m) {
        geob_mesh_free(owned);
        return NULL;
    }
    m->mesh = mesh;
    m->owned = owned;
    m->owner = owner;
    Py_XINCREF(owner);
    m->model = NULL;
    m->fmm_ws = NULL;
    m->exact_ws = NULL;
    m->ws_busy = 0;
    return (PyObject *)m;
}

static void mesh_dealloc(PyObject *self)
{
    mesh_object *m = (mesh_object *)self;
    geob_fmm_workspace_free(m->fmm_ws);
    geob_exact_workspace_free(m->exact_ws);
    geob_mesh_free(m->owned);
    Py_XDECREF(m->model);
    Py_XDECREF(m->owner);
    free_object(self);
}

static int mesh_options_from(geob_mesh_options *mo, int keep_invalid, int allow_nonmanifold,
                             const char *format)
{
    geob_mesh_options_init(mo);
    mo->keep_invalid = keep_invalid;
    mo->allow_nonmanifold = allow_nonmanifold;
    static const char *const formats[] = {"auto", "ply", "off", "obj", "stl", NULL};
    int f = 0;
    if (format) {
        for (f = 0; formats[f] && strcmp(formats[f], format) != 0; f++)
            ;
        if (!formats[f]) {
            PyErr_Format(PyExc_ValueError, "format: '%s'; use 'auto', 'ply', 'off', 'obj' or 'stl'",
                         format);
            return -1;
        }
    }
    mo->format = (geob_mesh_format)f;
    return 0;
}

/* A mesh refused (GEOB_EMESH) whose errors, kept, are all non-manifold edges and
 * vertices: its message and how to accept it. `again` makes it again with keep_invalid
 * (the arrays or the file, as the caller read it). */
static PyObject *raise_mesh_refused(geob_status st, int allow_nonmanifold,
                                    geob_status (*again)(void *user, geob_mesh **out), void *user)
{
    char msg[1024];
    snprintf(msg, sizeof msg, "%s", geob_errmsg());
    geob_mesh *kept = NULL;
    if (st == GEOB_EMESH && !allow_nonmanifold && again(user, &kept) == GEOB_OK) {
        size_t topology = geob_mesh_problem_count(kept, GEOB_PROBLEM_NONMANIFOLD_EDGE) +
                          geob_mesh_problem_count(kept, GEOB_PROBLEM_NONMANIFOLD_VERTEX);
        if (topology && topology == geob_mesh_n_errors(kept)) {
            size_t len = strlen(msg);
            snprintf(msg + len, sizeof msg - len,
                     " (a non-manifold mesh: allow_nonmanifold=True "
                     "accepts it)");
        }
    }
    geob_mesh_free(kept);
    return raise_message(st, msg);
}

/* What a Mesh is made from, to make it again with keep_invalid. */
typedef struct mesh_source {
    size_t n_verts, n_faces;
    const double *xyz;
    const geob_id *faces;
    const char *path;
    geob_mesh_options options;
} mesh_source;

static geob_status mesh_again(void *user, geob_mesh **out)
{
    mesh_source *m = user;
    m->options.keep_invalid = 1;
    return m->path ? geob_mesh_read(m->path, &m->options, out)
                   : geob_mesh_create(m->n_verts, m->xyz, m->n_faces, m->faces, &m->options, out);
}

static PyObject *mesh_new(PyTypeObject *type, PyObject *args, PyObject *kwargs)
{
    (void)type;
    static char *kw[] = {"V", "F", "keep_invalid", "allow_nonmanifold", NULL};
    PyObject *v_obj, *f_obj;
    int keep_invalid = 0, allow_nonmanifold = 0;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OO|$pp:Mesh", kw, &v_obj, &f_obj, &keep_invalid,
                                     &allow_nonmanifold))
        return NULL;
    PyArrayObject *v = NULL, *vd = NULL, *f = NULL;
    geob_id *faces = NULL;
    geob_mesh *mesh = NULL;
    PyObject *result = NULL;
    if (!(v = checked_array(v_obj, "V", 2, 3, 0,
                            "an (n, 3) array of float64 or float32 "
                            "vertex coordinates")))
        goto done;
    if (!(vd = (PyArrayObject *)PyArray_FROM_OTF((PyObject *)v, NPY_DOUBLE,
                                                 NPY_ARRAY_IN_ARRAY | NPY_ARRAY_FORCECAST)))
        goto done;
    if (!(f = checked_array(f_obj, "F", 2, 3, 1, "an (m, 3) integer array of vertex ids")))
        goto done;
    size_t n_faces = 0;
    /* the library checks ids against n_verts (and names the face); here only what
     * geob_id cannot hold */
    if (!(faces = ids_from((PyObject *)f, "F", 2, 3, (size_t)GEOB_NONE, "ids hold at most",
                           "an (m, 3) integer array of vertex ids", &n_faces)))
        goto done;
    geob_mesh_options mo;
    mesh_options_from(&mo, keep_invalid, allow_nonmanifold, NULL);
    size_t n_verts = (size_t)PyArray_DIM(vd, 0);
    const double *xyz = PyArray_DATA(vd);
    geob_status st;
    Py_BEGIN_ALLOW_THREADS st = geob_mesh_create(n_verts, xyz, n_faces, faces, &mo, &mesh);
    Py_END_ALLOW_THREADS if (st)
    {
        mesh_source again = {n_verts, n_faces, xyz, faces, NULL, mo};
        raise_mesh_refused(st, allow_nonmanifold, mesh_again, &again);
        goto done;
    }
    result = wrap_mesh(mesh, mesh, NULL);
done:
    PyMem_Free(faces);
    Py_XDECREF(f);
    Py_XDECREF(vd);
    Py_XDECREF(v);
    return result;
}

static PyObject *read_mesh(PyObject *self, PyObject *args, PyObject *kwargs)
{
    (void)self;
    static char *kw[] = {"path", "keep_invalid", "allow_nonmanifold", "format", NULL};
    PyObject *path_obj;
    int keep_invalid = 0, allow_nonmanifold = 0;
    const char *format = "auto";
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "O&|$pps:read_mesh", kw, PyUnicode_FSConverter,
                                     &path_obj, &keep_invalid, &allow_nonmanifold, &format))
        return NULL;
    geob_mesh_options mo;
    if (mesh_options_from(&mo, keep_invalid, allow_nonmanifold, format) < 0) {
        Py_DECREF(path_obj);
        return NULL;
    }
    const char *path = PyBytes_AsString(path_obj);
    geob_mesh *mesh = NULL;
    geob_status st;
    Py_BEGIN_ALLOW_THREADS st = geob_mesh_read(path, &mo, &mesh);
    Py_END_ALLOW_THREADS if (st)
    {
        mesh_source again = {0, 0, NULL, NULL, path, mo};
        raise_mesh_refused(st, allow_nonmanifold, mesh_again, &again);
        Py_DECREF(path_obj);
        return NULL;
    }
    Py_DECREF(path_obj);
    return wrap_mesh(mesh, mesh, NULL);
}

#define MESH(self) (((mesh_object *)(self))->mesh)

static PyObject *mesh_count(PyObject *self, void *which)
{
    const geob_mesh *m = MESH(self);
    size_t n = 0;
    switch ((intptr_t)which) {
    case 0: n = geob_mesh_n_verts(m); break;
    case 1: n = geob_mesh_n_faces(m); break;
    case 2: n = geob_mesh_n_edges(m); break;
    case 3: n = geob_mesh_n_rim_edges(m); break;
    case 4: n = geob_mesh_n_rim_loops(m); break;
    case 5: n = geob_mesh_n_components(m); break;
    case 6: n = geob_mesh_n_errors(m); break;
    case 7: n = geob_mesh_n_nonmanifold_edges(m); break;
    case 8: n = geob_mesh_n_nonmanifold_vertices(m); break;
    }
    return PyLong_FromSize_t(n);
}

static PyObject *mesh_mean_edge_length(PyObject *self, void *unused)
{
    (void)unused;
    return PyFloat_FromDouble(geob_mesh_mean_edge_length(MESH(self)));
}

static PyObject *mesh_vertices(PyObject *self, void *unused)
{
    (void)unused;
    npy_intp dims[2] = {(npy_intp)geob_mesh_n_verts(MESH(self)), 3};
    return view_array(self, 2, dims, NPY_DOUBLE, geob_mesh_coords(MESH(self)));
}

static PyObject *mesh_faces(PyObject *self, void *unused)
{
    (void)unused;
    npy_intp dims[2] = {(npy_intp)geob_mesh_n_faces(MESH(self)), 3};
    return view_array(self, 2, dims, NPY_UINT32, geob_mesh_faces(MESH(self)));
}

static PyObject *mesh_components(PyObject *self, void *unused)
{
    (void)unused;
    const geob_mesh *m = MESH(self);
    npy_intp n = (npy_intp)geob_mesh_n_verts(m);
    PyArrayObject *a = new_array(1, &n, NPY_UINT32);
    if (!a)
        return NULL;
    uint32_t *c = PyArray_DATA(a);
    for (npy_intp v = 0; v < n; v++)
        c[v] = geob_mesh_component(m, (geob_id)v);
    return (PyObject *)a;
}

static PyObject *mesh_rim_loops(PyObject *self, void *unused)
{
    (void)unused;
    const geob_mesh *m = MESH(self);
    size_t n = geob_mesh_n_rim_loops(m);
    PyObject *list = PyList_New((Py_ssize_t)n);
    if (!list)
        return NULL;
    for (size_t k = 0; k < n; k++) {
        geob_rim_loop loop;
        geob_mesh_rim_loop(m, k, &loop);
        npy_intp len = (npy_intp)loop.n_verts;
        PyArrayObject *verts = new_array(1, &len, NPY_UINT32);
        if (verts)
            memcpy(PyArray_DATA(verts), loop.verts, loop.n_verts * sizeof *loop.verts);
        PyObject *items[] = {(PyObject *)verts, PyLong_FromSize_t(loop.n_edges),
                             PyFloat_FromDouble(loop.length), PyBool_FromLong(loop.closed)};
        PyObject *r = record(rim_loop_type, 4, items);
        if (!r) {
            Py_DECREF(list);
            return NULL;
        }
        PyList_SetItem(list, (Py_ssize_t)k, r);
    }
    return list;
}

static PyObject *mesh_problems(PyObject *self, void *unused)
{
    (void)unused;
    const geob_mesh *m = MESH(self);
    size_t n = geob_mesh_n_problems(m);
    PyObject *list = PyList_New((Py_ssize_t)n);
    if (!list)
        return NULL;
    for (size_t k = 0; k < n; k++) {
        geob_problem p;
        geob_mesh_problem(m, k, &p);
        PyObject *items[] = {PyUnicode_FromString(geob_problem_kind_name(p.kind)),
                             PyBool_FromLong(p.is_error), PyLong_FromUnsignedLong(p.element),
                             id_or_none(p.other), PyUnicode_FromString(p.message)};
        PyObject *r = record(problem_type, 5, items);
        if (!r) {
            Py_DECREF(list);
            return NULL;
        }
        PyList_SetItem(list, (Py_ssize_t)k, r);
    }
    return list;
}

static PyObject *mesh_problem_counts(PyObject *self, void *unused)
{
    (void)unused;
    PyObject *d = PyDict_New();
    if (!d)
        return NULL;
    for (int k = 0; k < GEOB_PROBLEM_KIND_COUNT; k++) {
        PyObject *count =
            PyLong_FromSize_t(geob_mesh_problem_count(MESH(self), (geob_problem_kind)k));
        if (!count ||
            PyDict_SetItemString(d, geob_problem_kind_name((geob_problem_kind)k), count) < 0) {
            Py_XDECREF(count);
            Py_DECREF(d);
            return NULL;
        }
        Py_DECREF(count);
    }
    return d;
}

/* The workspace of `exact` kind for one call: the cached one when free, else a new one
 * (*made = 1: the caller frees it). Called with the GIL. */
static geob_status take_workspace(mesh_object *m, int exact, void **ws, int *made)
{
    *made = 0;
    if (!m->ws_busy) {
        geob_status st = GEOB_OK;
        if (exact && !m->exact_ws)
            st = geob_exact_workspace_create(m->mesh, &m->exact_ws);
        if (!exact && !m->fmm_ws)
            st = geob_fmm_workspace_create(m->mesh, &m->fmm_ws);
        if (st)
            return st;
        m->ws_busy = 1;
        *ws = exact ? (void *)m->exact_ws : (void *)m->fmm_ws;
        return GEOB_OK;
    }
    *made = 1;
    return exact ? geob_exact_workspace_create(m->mesh, (geob_exact_workspace **)ws)
                 : geob_fmm_workspace_create(m->mesh, (geob_fmm_workspace **)ws);
}

/* The values of `full` at the targets (a new array of its type), or full itself (a new
 * reference) without targets. */
static PyObject *at_targets(PyArrayObject *full, const geob_id *targets, size_t n_targets)
{
    if (!targets) {
        Py_INCREF(full);
        return (PyObject *)full;
    }
    npy_intp len = (npy_intp)n_targets;
    int type = PyArray_TYPE(full);
    PyArrayObject *picked = new_array(1, &len, type);
    if (!picked)
        return NULL;
    size_t size = (size_t)PyArray_ITEMSIZE(full);
    const char *from = PyArray_DATA(full);
    char *to = PyArray_DATA(picked);
    for (size_t t = 0; t < n_targets; t++)
        memcpy(to + t * size, from + (size_t)targets[t] * size, size);
    return (PyObject *)picked;
}

static PyObject *mesh_distance(PyObject *self, PyObject *args, PyObject *kwargs)
{
    static char *kw[] = {"source", "geodesics", "counts", "stop_radius", "targets", NULL};
    mesh_object *m = (mesh_object *)self;
    PyObject *source_obj, *stop_obj = Py_None, *targets_obj = Py_None;
    const char *geodesics = "exact";
    int counts = 0, kind;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "O|$spOO:distance", kw, &source_obj, &geodesics,
                                     &counts, &stop_obj, &targets_obj))
        return NULL;
    double stop_radius = INFINITY;
    if (stop_obj != Py_None) {
        if (PyBool_Check(stop_obj) || !PyNumber_Check(stop_obj))
            return PyErr_Format(PyExc_TypeError, "stop_radius: a number, or None for no "
                                                 "limit");
        stop_radius = PyFloat_AsDouble(stop_obj);
        if (stop_radius == -1.0 && PyErr_Occurred())
            return NULL;
        if (!(stop_radius > 0))
            return PyErr_Format(PyExc_ValueError,
                                "stop_radius: %R; a distance > 0, or None "
                                "for no limit",
                                stop_obj);
    }
    geob_id source, *sources = NULL, *targets = NULL;
    size_t n = geob_mesh_n_verts(m->mesh), n_sources = 1, n_targets = 0;
    if (choice(geodesics, "geodesics", geodesics_names, &kind) < 0)
        return NULL;
    int exact = kind == GEOB_GEODESICS_EXACT;
    /* one id, or several (a list, a tuple, an array of ids): the distance to the nearest */
    int listed = PyList_Check(source_obj) || PyTuple_Check(source_obj) ||
                 (PyArray_Check(source_obj) && PyArray_NDIM((PyArrayObject *)source_obj) > 0);
    if (!listed) {
        if (id_from(source_obj, "source", n, &source) < 0)
            return NULL;
        sources = &source;
    } else if (!(sources = ids_from(source_obj, "source", 1, 0, n, "the mesh has",
                                    "a vertex id, or a 1-d integer array of them", &n_sources))) {
        return NULL;
    } else if (n_sources == 0) {
        PyMem_Free(sources);
        return PyErr_Format(PyExc_ValueError, "source: no vertex ids");
    }
    int several = sources != &source;
    if (several && counts && exact) {
        PyMem_Free(sources);
        return PyErr_Format(PyExc_ValueError, "counts=True: exact paths are traced from one "
                                              "source; with several, geodesics='fmm' counts");
    }
    if (targets_obj != Py_None &&
        !(targets = ids_from(targets_obj, "targets", 1, 0, n, "the mesh has",
                             "a 1-d integer array of vertex ids", &n_targets))) {
        if (several)
            PyMem_Free(sources);
        return NULL;
    }
    npy_intp dim = (npy_intp)n;
    PyArrayObject *dist = new_array(1, &dim, NPY_DOUBLE);
    PyArrayObject *m_arr = counts ? new_array(1, &dim, NPY_UINT32) : NULL;
    PyArrayObject *mh_arr = counts ? new_array(1, &dim, NPY_UINT32) : NULL;
    PyObject *result = NULL, *d_out = NULL, *m_out = NULL, *mh_out = NULL;
    void *ws = NULL;
    int made = 0;
    if (!dist || (counts && (!m_arr || !mh_arr)))
        goto done;
    geob_status st = take_workspace(m, exact, &ws, &made);
    if (st) {
        raise_status(st);
        goto done;
    }
    double *d = PyArray_DATA(dist);
    uint32_t *pm = counts ? PyArray_DATA(m_arr) : NULL, *pmh = counts ? PyArray_DATA(mh_arr) : NULL;
    geob_exact_options eo;
    geob_fmm_options fo;
    geob_exact_options_init(&eo);
    geob_fmm_options_init(&fo);
    eo.stop_radius = fo.stop_radius = stop_radius;
    Py_BEGIN_ALLOW_THREADS if (!several) st =
        exact ? geob_exact_distance(m->mesh, source, &eo, ws, d, pm, pmh)
              : geob_fmm_distance(m->mesh, source, &fo, ws, d, pm, pmh);
    else st = exact ? geob_exact_distance_from(m->mesh, sources, n_sources, &eo, ws, d)
                    : geob_fmm_distance_from(m->mesh, sources, n_sources, &fo, ws, d, pm, pmh);
    Py_END_ALLOW_THREADS if (made)
    {
        if (exact)
            geob_exact_workspace_free(ws);
        else
            geob_fmm_workspace_free(ws);
    }
    else
    {
        m->ws_busy = 0;
    }
    if (st) {
        raise_status(st);
        goto done;
    }
    if (!(d_out = at_targets(dist, targets, n_targets)) ||
        (counts && (!(m_out = at_targets(m_arr, targets, n_targets)) ||
                    !(mh_out = at_targets(mh_arr, targets, n_targets)))))
        goto done;
    if (counts) {
        result = Py_BuildValue("(OOO)", d_out, m_out, mh_out);
    } else {
        Py_INCREF(d_out);
        result = d_out;
    }
done:
    if (several)
        PyMem_Free(sources);
    PyMem_Free(targets);
    Py_XDECREF(d_out);
    Py_XDECREF(m_out);
    Py_XDECREF(mh_out);
    Py_XDECREF(dist);
    Py_XDECREF(m_arr);
    Py_XDECREF(mh_arr);
    return result;
}

static PyObject *mesh_geodesic_path(PyObject *self, PyObject *args, PyObject *kwargs)
{
    static char *kw[] = {"source", "target", "edges", NULL};
    mesh_object *m = (mesh_object *)self;
    PyObject *source_obj, *target_obj;
    int want_edges = 0;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OO|$p:geodesic_path", kw, &source_obj,
                                     &target_obj, &want_edges))
        return NULL;
    geob_id source, target;
    size_t n = geob_mesh_n_verts(m->mesh);
    if (id_from(source_obj, "source", n, &source) < 0 ||
        id_from(target_obj, "target", n, &target) < 0)
        return NULL;
    double *dist = PyMem_Malloc((n + 1) * sizeof *dist), *xyz = NULL;
    geob_id *ends = NULL;
    PyObject *result = NULL;
    void *ws = NULL;
    int made = 0;
    if (!dist)
        return PyErr_NoMemory();
    geob_status st = take_workspace(m, 1, &ws, &made);
    if (st) {
        raise_status(st);
        goto done;
    }
    geob_exact_path_info info = {.length = INFINITY};
    Py_BEGIN_ALLOW_THREADS st = geob_exact_distance(m->mesh, source, NULL, ws, dist, NULL, NULL);
    if (!st)
        st = geob_exact_path(m->mesh, ws, target, NULL, 0, &info);
    if (!st && info.n_points &&
        (!(xyz = malloc(3 * info.n_points * sizeof *xyz)) ||
         (want_edges && !(ends = malloc(2 * info.n_points * sizeof *ends)))))
        st = GEOB_ENOMEM;
    if (!st && info.n_points)
        st = geob_exact_path_places(m->mesh, ws, target, xyz, ends, info.n_points, &info);
    Py_END_ALLOW_THREADS if (made) geob_exact_workspace_free(ws);
    else m->ws_busy = 0;
    if (st) {
        if (st == GEOB_ENOMEM)
            PyErr_NoMemory();
        else
            raise_status(st);
        goto done;
    }
    npy_intp dims[2] = {(npy_intp)info.n_points, 3};
    PyArrayObject *points = new_array(2, dims, NPY_DOUBLE);
    if (!points)
        goto done;
    if (info.n_points)
        memcpy(PyArray_DATA(points), xyz, 3 * info.n_points * sizeof *xyz);
    if (want_edges) {
        npy_intp edims[2] = {(npy_intp)info.n_points, 2};
        PyArrayObject *where = new_array(2, edims, NPY_UINT32);
        if (!where) {
            Py_DECREF(points);
            goto done;
        }
        if (info.n_points)
            memcpy(PyArray_DATA(where), ends, 2 * info.n_points * sizeof *ends);
        result = Py_BuildValue("(dNN)", info.length, (PyObject *)points, (PyObject *)where);
    } else {
        result = Py_BuildValue("(dN)", info.length, (PyObject *)points);
    }
done:
    free(xyz);
    free(ends);
    PyMem_Free(dist);
    return result;
}

static PyObject *mesh_distances(PyObject *self, PyObject *args, PyObject *kwargs)
{
    static char *kw[] = {"sources",  "geodesics",         "threads", "weights",
                         "progress", "progress_interval", NULL};
    const geob_mesh *mesh = MESH(self);
    PyObject *sources_obj, *progress = Py_None;
    const char *geodesics = "exact";
    int threads = 0, weights = 0, kind;
    double interval = 0.05;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "O|$sipOd:distances", kw, &sources_obj,
                                     &geodesics, &threads, &weights, &progress, &interval))
        return NULL;
    if (!(interval >= 0) || !isfinite(interval))
        return PyErr_Format(PyExc_ValueError, "progress_interval: must be finite and >= 0 "
                                              "seconds (0: a report after every source)");
    progress_ctx ctx;
    if (choice(geodesics, "geodesics", geodesics_names, &kind) < 0 ||
        progress_init(&ctx, progress) < 0)
        return NULL;
    if (threads < 0)
        return PyErr_Format(PyExc_ValueError, "threads: %d; 0 = all, or a count", threads);
    int exact = kind == GEOB_GEODESICS_EXACT;
    if (weights && exact)
        return PyErr_Format(PyExc_ValueError, "weights: only with geodesics='fmm'");
    size_t n = geob_mesh_n_verts(mesh), n_sources = 0;
    geob_id *sources = ids_from(sources_obj, "sources", 1, 0, n, "the mesh has",
                                "a 1-d integer array of vertex ids", &n_sources);
    if (!sources)
        return NULL;
    npy_intp dims[2] = {(npy_intp)n_sources, (npy_intp)n};
    PyArrayObject *dist = new_array(2, dims, NPY_DOUBLE);
    PyArrayObject *weight = weights ? new_array(2, dims, NPY_DOUBLE) : NULL;
    PyObject *result = NULL;
    if (!dist || (weights && !weight))
        goto done;
    geob_status st = GEOB_OK;
    double *d = PyArray_DATA(dist), *w = weights ? PyArray_DATA(weight) : NULL;
    if (n_sources && n) {
        if (exact) {
            geob_exact_options eo;
            geob_exact_options_init(&eo);
            eo.n_threads = threads;
            eo.progress = forward_progress;
            eo.progress_user = &ctx;
            eo.progress_interval = interval;
            WITHOUT_GIL(ctx, st, geob_exact_distance_many(mesh, sources, n_sources, &eo, d, n));
        } else {
            geob_fmm_options fo;
            geob_fmm_options_init(&fo);
            fo.n_threads = threads;
            fo.progress = forward_progress;
            fo.progress_user = &ctx;
            fo.progress_interval = interval;
            WITHOUT_GIL(ctx, st,
                        geob_fmm_distance_many(mesh, sources, n_sources, NULL, n, &fo, d, n, w, n));
        }
    }
    if (st || PyErr_Occurred()) {
        raise_status(st);
        goto done;
    }
    if (weights) {
        result = Py_BuildValue("(OO)", dist, weight);
    } else {
        Py_INCREF(dist);
        result = (PyObject *)dist;
    }
done:
    PyMem_Free(sources);
    Py_XDECREF(dist);
    Py_XDECREF(weight);
    return result;
}

static void fill_handle_dealloc(PyObject *self)
{
    geob_fill_free(((fill_handle_object *)self)->fill);
    free_object(self);
}

/* The Fill record of a fill: its mesh (borrowed, keeping `owner` alive), the patch
 * flags and what happened to each loop. */
static PyObject *fill_record(const geob_fill *fill, PyObject *owner)
{
    const geob_mesh *fm = geob_fill_mesh(fill);
    npy_intp nv = (npy_intp)geob_mesh_n_verts(fm), nf = (npy_intp)geob_mesh_n_faces(fm);
    npy_intp sv = (npy_intp)geob_fill_n_scan_verts(fill),
             sf = (npy_intp)geob_fill_n_scan_faces(fill);
    PyArrayObject *pv = new_array(1, &nv, NPY_BOOL), *pf = new_array(1, &nf, NPY_BOOL);
    if (pv) {
        npy_bool *b = PyArray_DATA(pv);
        for (npy_intp v = 0; v < nv; v++)
            b[v] = v >= sv;
    }
    if (pf) {
        npy_bool *b = PyArray_DATA(pf);
        for (npy_intp f = 0; f < nf; f++)
            b[f] = f >= sf;
    }
    size_t n_loops = geob_fill_n_loops(fill);
    PyObject *loops = PyList_New((Py_ssize_t)n_loops);
    for (size_t k = 0; loops && k < n_loops; k++) {
        geob_fill_loop l;
        geob_fill_loop_report(fill, k, &l);
        size_t n_crossings;
        const char *crossing;
        geob_fill_loop_crossings(fill, k, &n_crossings, &crossing);
        size_t joined = geob_fill_loop_joined(fill, k);
        PyObject *items[] = {PyLong_FromSize_t(l.loop),
                             PyLong_FromSize_t(l.n_rim_edges),
                             PyLong_FromSize_t(l.n_verts_added),
                             PyLong_FromSize_t(l.n_faces_added),
                             PyBool_FromLong(l.filled),
                             PyUnicode_FromString(l.reason),
                             PyLong_FromSize_t(n_crossings),
                             PyUnicode_FromString(crossing),
                             joined == GEOB_FILL_NO_LOOP ? (Py_INCREF(Py_None), Py_None)
                                                         : PyLong_FromSize_t(joined)};
        PyObject *r = record(fill_loop_type, 9, items);
        if (!r) {
            Py_CLEAR(loops);
            break;
        }
        PyList_SetItem(loops, (Py_ssize_t)k, r);
    }
    PyObject *items[] = {wrap_mesh(fm, NULL, owner), (PyObject *)pv, (PyObject *)pf, loops,
                         PyLong_FromSize_t(geob_fill_n_filled(fill))};
    return record(fill_type, 5, items);
}

static PyObject *mesh_fill(PyObject *self, PyObject *args, PyObject *kwargs)
{
    static char *kw[] = {"fair",           "cotangent", "fixed_rings",   "density",
                         "max_loop_edges", "progress",  "keep_crossing", NULL};
    geob_fill_options o;
    geob_fill_options_init(&o);
    PyObject *progress = Py_None;
    Py_ssize_t max_loop_edges = (Py_ssize_t)o.max_loop_edges;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "|$ppidnOp:fill", kw, &o.fair, &o.cotangent,
                                     &o.fixed_rings, &o.density, &max_loop_edges, &progress,
                                     &o.keep_crossing))
        return NULL;
    if (max_loop_edges < 0)
        return PyErr_Format(PyExc_ValueError, "max_loop_edges: %zd; 0 = no limit, or a count",
                            max_loop_edges);
    o.max_loop_edges = (size_t)max_loop_edges;
    progress_ctx ctx;
    if (progress_init(&ctx, progress) < 0)
        return NULL;
    o.progress = forward_progress;
    o.progress_user = &ctx;
    geob_fill *fill = NULL;
    geob_status st;
    WITHOUT_GIL(ctx, st, geob_fill_create(MESH(self), &o, &fill));
    if (st || PyErr_Occurred()) {
        geob_fill_free(fill);
        return raise_status(st);
    }
    fill_handle_object *h = (fill_handle_object *)alloc_object(fill_handle_type);
    if (!h) {
        geob_fill_free(fill);
        return NULL;
    }
    h->fill = fill;
    PyObject *r = fill_record(fill, (PyObject *)h);
    Py_DECREF(h);
    return r;
}

/* Per-vertex arrays of n values, as C-contiguous float64 or uint8 (rgb). */
static PyArrayObject *per_vertex(PyObject *obj, const char *name, size_t n, int rgb)
{
    PyArrayObject *a = checked_array(obj, name, rgb ? 2 : 1, rgb ? 3 : 0, rgb,
                                     rgb ? "an (n_verts, 3) integer array of colours"
                                         : "a 1-d array of n_verts numbers");
    if (!a)
        return NULL;
    if ((size_t)PyArray_DIM(a, 0) != n) {
        PyErr_Format(PyExc_ValueError, "%s: %zd rows; the mesh has %zu vertices", name,
                     (Py_ssize_t)PyArray_DIM(a, 0), n);
        Py_DECREF(a);
        return NULL;
    }
    PyArrayObject *c =
        (PyArrayObject *)PyArray_FROM_OTF((PyObject *)a, rgb ? NPY_UINT8 : NPY_DOUBLE,
                                          NPY_ARRAY_IN_ARRAY | NPY_ARRAY_FORCECAST);
    Py_DECREF(a);
    return c;
}

static PyObject *mesh_write_ply(PyObject *self, PyObject *args, PyObject *kwargs)
{
    static char *kw[] = {"path", "scalars", "rgb", "ascii", "comment", NULL};
    PyObject *path_obj, *scalars_obj = Py_None, *rgb_obj = Py_None;
    int ascii = 0;
    const char *comment = NULL;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "O&|$OOpz:write_ply", kw, PyUnicode_FSConverter,
                                     &path_obj, &scalars_obj, &rgb_obj, &ascii, &comment))
        return NULL;
    size_t n = geob_mesh_n_verts(MESH(self)), n_scalars = 0;
    PyObject *items = NULL, *result = NULL;
    PyArrayObject **arrays = NULL, *rgb = NULL;
    PyObject **name_bytes = NULL;
    const char **names = NULL;
    const double **values = NULL;
    if (scalars_obj != Py_None) {
        if (!PyDict_Check(scalars_obj)) {
            PyErr_SetString(PyExc_TypeError, "scalars: a dict of name -> (n_verts,) array");
            goto done;
        }
        if (!(items = PyDict_Items(scalars_obj)))
            goto done;
        n_scalars = (size_t)PyList_Size(items);
    }
    arrays = PyMem_Calloc(n_scalars + 1, sizeof *arrays);
    name_bytes = PyMem_Calloc(n_scalars + 1, sizeof *name_bytes);
    names = PyMem_Calloc(n_scalars + 1, sizeof *names);
    values = PyMem_Calloc(n_scalars + 1, sizeof *values);
    if (!arrays || !name_bytes || !names || !values) {
        PyErr_NoMemory();
        goto done;
    }
    for (size_t k = 0; k < n_scalars; k++) {
        PyObject *pair = PyList_GetItem(items, (Py_ssize_t)k);
        PyObject *key = PyTuple_GetItem(pair, 0);
        if (!PyUnicode_Check(key)) {
            PyErr_SetString(PyExc_TypeError, "scalars: names must be str");
            goto done;
        }
        if (!(name_bytes[k] = PyUnicode_AsUTF8String(key)))
            goto done;
        names[k] = PyBytes_AsString(name_bytes[k]);
        if (!(arrays[k] = per_vertex(PyTuple_GetItem(pair, 1), "scalars", n, 0)))
            goto done;
        values[k] = PyArray_DATA(arrays[k]);
    }
    if (rgb_obj != Py_None && !(rgb = per_vertex(rgb_obj, "rgb", n, 1)))
        goto done;
    geob_ply_options po;
    geob_ply_options_init(&po);
    po.ascii = ascii;
    po.n_scalars = n_scalars;
    po.scalar_names = names;
    po.scalars = values;
    po.rgb = rgb ? PyArray_DATA(rgb) : NULL;
    po.comment = comment;
    const char *path = PyBytes_AsString(path_obj);
    geob_status st;
    Py_BEGIN_ALLOW_THREADS st = geob_mesh_write_ply(MESH(self), path, &po);
    Py_END_ALLOW_THREADS if (st)
    {
        raise_status(st);
        goto done;
    }
    result = Py_None;
    Py_INCREF(result);
done:
    for (size_t k = 0; arrays && name_bytes && k < n_scalars; k++) {
        Py_XDECREF(arrays[k]);
        Py_XDECREF(name_bytes[k]);
    }
    PyMem_Free(arrays);
    PyMem_Free(name_bytes);
    PyMem_Free(names);
    PyMem_Free(values);
    Py_XDECREF(rgb);
    Py_XDECREF(items);
    Py_DECREF(path_obj);
    return result;
}

static PyObject *mesh_render_png(PyObject *self, PyObject *args, PyObject *kwargs)
{
    static char *kw[] = {"path",  "rgb",    "width",  "height",    "views",
                         "title", "bar_lo", "bar_hi", "bar_label", NULL};
    geob_render_options ro;
    geob_render_options_init(&ro);
    PyObject *path_obj, *rgb_obj;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "O&O|$iiizddz:render_png", kw,
                                     PyUnicode_FSConverter, &path_obj, &rgb_obj, &ro.width,
                                     &ro.height, &ro.n_views, &ro.title, &ro.bar_lo, &ro.bar_hi,
                                     &ro.bar_label))
        return NULL;
    PyArrayObject *rgb = per_vertex(rgb_obj, "rgb", geob_mesh_n_verts(MESH(self)), 1);
    if (!rgb) {
        Py_DECREF(path_obj);
        return NULL;
    }
    const char *path = PyBytes_AsString(path_obj);
    const uint8_t *colours = PyArray_DATA(rgb);
    geob_status st;
    Py_BEGIN_ALLOW_THREADS st = geob_render_png(MESH(self), colours, path, &ro);
    Py_END_ALLOW_THREADS Py_DECREF(rgb);
    Py_DECREF(path_obj);
    if (st)
        return raise_status(st);
    Py_RETURN_NONE;
}

static PyObject *mesh_repr(PyObject *self)
{
    const geob_mesh *m = MESH(self);
    return PyUnicode_FromFormat("<geobound.Mesh: %zu vertices, %zu faces, %zu rim loops, "
                                "%zu components, %zu errors>",
                                geob_mesh_n_verts(m), geob_mesh_n_faces(m),
                                geob_mesh_n_rim_loops(m), geob_mesh_n_components(m),
                                geob_mesh_n_errors(m));
}

/* ------------------------------------------------------------------ Form */

static void form_dealloc(PyObject *self)
{
    geob_form_free(((form_object *)self)->form);
    free_object(self);
}

static PyObject *form_no_new(PyTypeObject *type, PyObject *args, PyObject *kwargs)
{
    (void)type, (void)args, (void)kwargs;
    PyErr_SetString(PyExc_TypeError, "make a geobound.Form with Form.build(mesh) or "
                                     "Form.load(path)");
    return NULL;
}

static PyObject *wrap_form(geob_form *form)
{
    form_object *f = (form_object *)alloc_object(form_type);
    if (!f) {
        geob_form_free(form);
        return NULL;
    }
    f->form = form;
    return (PyObject *)f;
}

/* Build a form of `mesh` (GIL released, Ctrl-C cancels). */
static PyObject *build_form(const geob_mesh *mesh, geob_form_options *o, PyObject *progress)
{
    progress_ctx ctx;
    if (progress_init(&ctx, progress) < 0)
        return NULL;
    o->progress = forward_progress;
    o->progress_user = &ctx;
    geob_form *form = NULL;
    geob_status st;
    WITHOUT_GIL(ctx, st, geob_form_build(mesh, o, &form));
    if (st || PyErr_Occurred()) {
        geob_form_free(form);
        return raise_status(st);
    }
    return wrap_form(form);
}

static PyObject *form_build(PyObject *cls, PyObject *args, PyObject *kwargs)
{
    (void)cls;
    static char *kw[] = {"mesh",         "samples",  "dim",      "solver",  "seed",
                         "fill",         "threads",  "max_iter", "rel_tol", "grad_tol",
                         "memory_limit", "progress", NULL};
    geob_form_options o;
    geob_form_options_init(&o);
    PyObject *mesh_obj, *progress = Py_None;
    Py_ssize_t samples = (Py_ssize_t)o.n_samples, memory_limit = 0;
    const char *solver = "lbfgs";
    unsigned long long seed = o.seed;
    int solver_id;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "O!|$nisKpiiddnO:build", kw, mesh_type,
                                     &mesh_obj, &samples, &o.dim, &solver, &seed, &o.fill,
                                     &o.n_threads, &o.max_iter, &o.rel_tol, &o.grad_tol,
                                     &memory_limit, &progress))
        return NULL;
    if (choice(solver, "solver", solver_names, &solver_id) < 0)
        return NULL;
    if (samples < 0)
        return PyErr_Format(PyExc_ValueError, "samples: %zd; 0 (the fill only) or a count",
                            samples);
    if (memory_limit < 0)
        return PyErr_Format(PyExc_ValueError,
                            "memory_limit: %zd; 0 = half of physical "
                            "memory, or bytes",
                            memory_limit);
    o.n_samples = (size_t)samples;
    o.solver = (geob_solver)solver_id;
    o.seed = (uint64_t)seed;
    o.memory_limit = (size_t)memory_limit;
    return build_form(MESH(mesh_obj), &o, progress);
}

static PyObject *form_load(PyObject *cls, PyObject *args, PyObject *kwargs)
{
    (void)cls;
    static char *kw[] = {"path", NULL};
    PyObject *path_obj;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "O&:load", kw, PyUnicode_FSConverter, &path_obj))
        return NULL;
    const char *path = PyBytes_AsString(path_obj);
    geob_form *form = NULL;
    geob_status st;
    Py_BEGIN_ALLOW_THREADS st = geob_form_load(path, &form);
    Py_END_ALLOW_THREADS Py_DECREF(path_obj);
    if (st)
        return raise_status(st);
    return wrap_form(form);
}

#define FORM(self) (((form_object *)(self))->form)

static PyObject *form_save(PyObject *self, PyObject *args, PyObject *kwargs)
{
    static char *kw[] = {"path", NULL};
    PyObject *path_obj;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "O&:save", kw, PyUnicode_FSConverter, &path_obj))
        return NULL;
    const char *path = PyBytes_AsString(path_obj);
    geob_status st;
    Py_BEGIN_ALLOW_THREADS st = geob_form_save(FORM(self), path);
    Py_END_ALLOW_THREADS Py_DECREF(path_obj);
    if (st)
        return raise_status(st);
    Py_RETURN_NONE;
}

static PyObject *form_check_mesh(PyObject *self, PyObject *mesh_obj)
{
    if (!PyObject_TypeCheck(mesh_obj, mesh_type))
        return PyErr_Format(PyExc_TypeError, "mesh: a geobound.Mesh");
    geob_status st = geob_form_check_mesh(FORM(self), MESH(mesh_obj));
    if (st)
        return raise_status(st);
    Py_RETURN_NONE;
}

static PyObject *form_mesh(PyObject *self, void *unused)
{
    (void)unused;
    return wrap_mesh(geob_form_mesh(FORM(self)), NULL, self);
}

static PyObject *form_filled(PyObject *self, void *unused)
{
    (void)unused;
    const geob_fill *fill = geob_form_fill(FORM(self));
    if (!fill)
        Py_RETURN_NONE;
    return fill_record(fill, self);
}

static PyObject *form_n_samples(PyObject *self, void *unused)
{
    (void)unused;
    return PyLong_FromSize_t(geob_form_n_samples(FORM(self)));
}

static PyObject *form_dim(PyObject *self, void *unused)
{
    (void)unused;
    return PyLong_FromLong(geob_form_dim(FORM(self)));
}

static PyObject *form_samples(PyObject *self, void *unused)
{
    (void)unused;
    npy_intp n = (npy_intp)geob_form_n_samples(FORM(self));
    PyArrayObject *a = new_array(1, &n, NPY_UINT32);
    if (a && n)
        memcpy(PyArray_DATA(a), geob_form_samples(FORM(self)), (size_t)n * sizeof(geob_id));
    return (PyObject *)a;
}

static PyObject *form_embedding(PyObject *self, void *unused)
{
    (void)unused;
    size_t n = geob_form_n_samples(FORM(self));
    npy_intp dims[2] = {(npy_intp)n, n ? geob_form_dim(FORM(self)) : 0};
    PyArrayObject *a = new_array(2, dims, NPY_DOUBLE);
    if (a && n)
        memcpy(PyArray_DATA(a), geob_form_coords(FORM(self)), n * (size_t)dims[1] * sizeof(double));
    return (PyObject *)a;
}

static PyObject *form_coordinates(PyObject *self, void *unused)
{
    (void)unused;
    const double *x = geob_form_vertex_coords(FORM(self));
    npy_intp dims[2] = {x ? (npy_intp)geob_mesh_n_verts(geob_form_mesh(FORM(self))) : 0,
                        x ? geob_form_dim(FORM(self)) : 0};
    PyArrayObject *a = new_array(2, dims, NPY_DOUBLE);
    if (a && x)
        memcpy(PyArray_DATA(a), x, (size_t)dims[0] * (size_t)dims[1] * sizeof(double));
    return (PyObject *)a;
}

static PyObject *form_report(PyObject *self, void *unused)
{
    (void)unused;
    geob_stress_report r;
    geob_stress_report_init(&r);
    geob_form_report(FORM(self), &r);
    static const char *const reasons[] = {"rel_decrease", "gradient", "max_iter", "stalled"};
    return Py_BuildValue("{s:i,s:i,s:d,s:d,s:d,s:s,s:d}", "iterations", r.iterations, "evaluations",
                         r.evaluations, "initial_stress", r.initial_stress, "stress", r.stress,
                         "normalized_stress", r.normalized_stress, "reason",
                         (unsigned)r.reason < 4 ? reasons[r.reason] : "unknown", "seconds",
                         r.seconds);
}

static PyObject *form_options(PyObject *self, void *unused)
{
    (void)unused;
    geob_form_options o;
    geob_form_options_init(&o);
    geob_form_options_used(FORM(self), &o);
    return Py_BuildValue("{s:n,s:i,s:s,s:K,s:O,s:i,s:i,s:d,s:d}", "samples",
                         (Py_ssize_t)o.n_samples, "dim", o.dim, "solver",
                         (unsigned)o.solver < 2 ? solver_names[o.solver] : "unknown", "seed",
                         (unsigned long long)o.seed, "fill", o.fill ? Py_True : Py_False, "threads",
                         o.n_threads, "max_iter", o.max_iter, "rel_tol", o.rel_tol, "grad_tol",
                         o.grad_tol);
}

static PyObject *form_repr(PyObject *self)
{
    const geob_form *f = FORM(self);
    const geob_mesh *m = geob_form_mesh(f);
    return PyUnicode_FromFormat("<geobound.Form: %zu vertices, %zu samples in R^%d, %s>",
                                geob_mesh_n_verts(m), geob_form_n_samples(f), geob_form_dim(f),
                                geob_form_fill(f) ? "filled" : "no fill");
}

/* ------------------------------------------------------------------ queries */

/* The form a query reads: a Form, or a Mesh's form of n_samples 0 (its scan and fill),
 * made on first use and kept with the mesh (meshes are immutable). Borrowed. */
static const geob_form *model_of(PyObject *model)
{
    if (PyObject_TypeCheck(model, form_type))
        return FORM(model);
    if (PyObject_TypeCheck(model, mesh_type)) {
        mesh_object *m = (mesh_object *)model;
        if (!m->model) {
            geob_form_options o;
            geob_form_options_init(&o);
            o.n_samples = 0;
            /* the build runs without the GIL: another thread may have made one meanwhile */
            PyObject *made = build_form(m->mesh, &o, Py_None);
            if (!made)
                return NULL;
            if (m->model)
                Py_DECREF(made);
            else
                m->model = made;
        }
        return FORM(m->model);
    }
    PyErr_SetString(PyExc_TypeError, "model: a geobound.Form or a geobound.Mesh");
    return NULL;
}

/* The form a query with options o reads (model_of), or NULL with ValueError for
 * estimate='form' on a Mesh, whose form has no embedding. */
static const geob_form *model_for(PyObject *model, const geob_query_options *o)
{
    if (o->estimate == GEOB_ESTIMATE_FORM && PyObject_TypeCheck(model, mesh_type)) {
        PyErr_SetString(PyExc_ValueError,
                        "estimate='form' needs a Form built with samples "
                        "(geobound.Form.build(mesh, samples=500)); a Mesh answers from its "
                        "filled scan (estimate='filled')");
        return NULL;
    }
    return model_of(model);
}

/* Query options from keyword values; -1 with ValueError naming the argument. */
static int query_options_from(geob_query_options *o, const char *bounds, const char *estimate,
                              const char *geodesics, int threads, PyObject *slack)
{
    geob_query_options_init(o);
    int b, e, g;
    if (choice(bounds, "bounds", bounds_names, &b) < 0 ||
        choice(estimate, "estimate", estimate_names, &e) < 0 ||
        choice(geodesics, "geodesics", geodesics_names, &g) < 0)
        return -1;
    if (threads < 0) {
        PyErr_Format(PyExc_ValueError, "threads: %d; 0 = all, or a count", threads);
        return -1;
    }
    o->bounds = (geob_bounds)b;
    o->estimate = (geob_estimate)e;
    o->geodesics = (geob_geodesics)g;
    o->n_threads = threads;
    if (slack && slack != Py_None) {
        o->fmm_slack = PyFloat_AsDouble(slack);
        if (o->fmm_slack == -1.0 && PyErr_Occurred())
            return -1;
    }
    return 0;
}

#define QUERY_KWARGS "bounds", "estimate", "geodesics", "threads", "slack"
#define QUERY_FORMAT "sssiO"
#define QUERY_DEFAULTS                                                        \
    const char *bounds = "tight", *estimate = "filled", *geodesics = "exact"; \
    int threads = 0;                                                          \
    PyObject *slack = Py_None
#define QUERY_ARGS &bounds, &estimate, &geodesics, &threads, &slack

static size_t form_n_verts(const geob_form *form)
{
    return geob_mesh_n_verts(geob_form_mesh(form));
}

/* Answer the pairs (GIL released, progress and Ctrl-C forwarded). */
static geob_status answer_pairs(const geob_form *form, const geob_id *pairs, size_t n,
                                geob_query_options *o, PyObject *progress, geob_answer *answers)
{
    progress_ctx ctx;
    if (progress_init(&ctx, progress) < 0)
        return GEOB_EINVAL;
    o->progress = forward_progress;
    o->progress_user = &ctx;
    geob_status st = GEOB_OK;
    if (n)
        WITHOUT_GIL(ctx, st, geob_query_pairs(form, pairs, n, o, answers));
    return st;
}

static PyObject *query_pairs(PyObject *self, PyObject *args, PyObject *kwargs)
{
    (void)self;
    static char *kw[] = {"model", "pairs", QUERY_KWARGS, "progress", NULL};
    PyObject *model, *pairs_obj, *progress = Py_None;
    QUERY_DEFAULTS;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OO|$" QUERY_FORMAT "O:query_pairs", kw, &model,
                                     &pairs_obj, QUERY_ARGS, &progress))
        return NULL;
    geob_query_options o;
    if (query_options_from(&o, bounds, estimate, geodesics, threads, slack) < 0)
        return NULL;
    const geob_form *form = model_for(model, &o);
    if (!form)
        return NULL;
    size_t n = 0;
    geob_id *pairs = ids_from(pairs_obj, "pairs", 2, 2, form_n_verts(form), "the mesh has",
                              "an (m, 2) integer array of vertex ids", &n);
    if (!pairs)
        return NULL;
    PyObject *result = NULL;
    geob_answer *answers = PyMem_Malloc((n ? n : 1) * sizeof *answers);
    if (!answers) {
        PyErr_NoMemory();
        goto done;
    }
    geob_status st = answer_pairs(form, pairs, n, &o, progress, answers);
    if (st || PyErr_Occurred()) {
        raise_status(st);
        goto done;
    }
    /* one array per field, filled in one pass over the answers */
    npy_intp dim = (npy_intp)n;
    enum { N_FIELDS = 13 };
    static const int types[N_FIELDS] = {NPY_UINT32, NPY_UINT32, NPY_DOUBLE, NPY_DOUBLE, NPY_DOUBLE,
                                        NPY_DOUBLE, NPY_DOUBLE, NPY_DOUBLE, NPY_UINT32, NPY_UINT32,
                                        NPY_BOOL,   NPY_UINT8,  NPY_BOOL};
    PyObject *items[N_FIELDS];
    int ok = 1;
    for (int k = 0; k < N_FIELDS; k++)
        ok &= (items[k] = (PyObject *)new_array(1, &dim, types[k])) != NULL;
    if (ok) {
        uint32_t *pi = PyArray_DATA((PyArrayObject *)items[0]);
        uint32_t *pj = PyArray_DATA((PyArrayObject *)items[1]);
        double *est = PyArray_DATA((PyArrayObject *)items[2]);
        double *lo = PyArray_DATA((PyArrayObject *)items[3]);
        double *hi = PyArray_DATA((PyArrayObject *)items[4]);
        double *eb = PyArray_DATA((PyArrayObject *)items[5]);
        double *hg = PyArray_DATA((PyArrayObject *)items[6]);
        double *fd = PyArray_DATA((PyArrayObject *)items[7]);
        uint32_t *me = PyArray_DATA((PyArrayObject *)items[8]);
        uint32_t *mr = PyArray_DATA((PyArrayObject *)items[9]);
        npy_bool *ex = PyArray_DATA((PyArrayObject *)items[10]);
        uint8_t *src = PyArray_DATA((PyArrayObject *)items[11]);
        npy_bool *cert = PyArray_DATA((PyArrayObject *)items[12]);
        for (size_t p = 0; p < n; p++) {
            const geob_answer *a = &answers[p];
            pi[p] = a->i;
            pj[p] = a->j;
            est[p] = a->estimate;
            lo[p] = a->lower;
            hi[p] = a->upper;
            eb[p] = a->error_bound;
            hg[p] = a->holed_geodesic;
            fd[p] = a->fmm_distance;
            me[p] = a->n_edges;
            mr[p] = a->n_rim;
            ex[p] = a->exact != 0;
            src[p] = (uint8_t)a->source;
            cert[p] = geob_answer_certified(form, &o, a) != 0;
        }
    }
    result = record(answers_type, N_FIELDS, items);
done:
    PyMem_Free(answers);
    PyMem_Free(pairs);
    return result;
}

static PyObject *query_pair(PyObject *self, PyObject *args, PyObject *kwargs)
{
    (void)self;
    static char *kw[] = {"model", "i", "j", QUERY_KWARGS, NULL};
    PyObject *model, *i_obj, *j_obj;
    QUERY_DEFAULTS;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OOO|$" QUERY_FORMAT ":query_pair", kw, &model,
                                     &i_obj, &j_obj, QUERY_ARGS))
        return NULL;
    geob_query_options o;
    if (query_options_from(&o, bounds, estimate, geodesics, threads, slack) < 0)
        return NULL;
    const geob_form *form = model_for(model, &o);
    geob_id i, j;
    if (!form || id_from(i_obj, "i", form_n_verts(form), &i) < 0 ||
        id_from(j_obj, "j", form_n_verts(form), &j) < 0)
        return NULL;
    geob_answer a;
    geob_status st;
    Py_BEGIN_ALLOW_THREADS st = geob_query_pair(form, i, j, &o, NULL, &a);
    Py_END_ALLOW_THREADS if (st) return raise_status(st);
    PyObject *items[] = {PyLong_FromUnsignedLong(a.i),
                         PyLong_FromUnsignedLong(a.j),
                         PyFloat_FromDouble(a.estimate),
                         PyFloat_FromDouble(a.lower),
                         PyFloat_FromDouble(a.upper),
                         PyFloat_FromDouble(a.error_bound),
                         PyFloat_FromDouble(a.holed_geodesic),
                         PyFloat_FromDouble(a.fmm_distance),
                         PyLong_FromUnsignedLong(a.n_edges),
                         PyLong_FromUnsignedLong(a.n_rim),
                         PyBool_FromLong(a.exact),
                         PyUnicode_FromString(geob_answer_source_name(a.source)),
                         PyBool_FromLong(geob_answer_certified(form, &o, &a))};
    return record(answer_type, 13, items);
}

static PyObject *query_field(PyObject *self, PyObject *args, PyObject *kwargs)
{
    (void)self;
    static char *kw[] = {"model", "source", QUERY_KWARGS, NULL};
    PyObject *model, *source_obj;
    QUERY_DEFAULTS;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OO|$" QUERY_FORMAT ":query_field", kw, &model,
                                     &source_obj, QUERY_ARGS))
        return NULL;
    geob_query_options o;
    if (query_options_from(&o, bounds, estimate, geodesics, threads, slack) < 0)
        return NULL;
    const geob_form *form = model_for(model, &o);
    geob_id source;
    if (!form || id_from(source_obj, "source", form_n_verts(form), &source) < 0)
        return NULL;
    npy_intp n = (npy_intp)form_n_verts(form);
    PyObject *items[] = {(PyObject *)new_array(1, &n, NPY_DOUBLE),
                         (PyObject *)new_array(1, &n, NPY_DOUBLE),
                         (PyObject *)new_array(1, &n, NPY_DOUBLE)};
    if (!items[0] || !items[1] || !items[2])
        return record(field_type, 3, items); /* frees them, returns NULL */
    double *est = PyArray_DATA((PyArrayObject *)items[0]);
    double *lo = PyArray_DATA((PyArrayObject *)items[1]);
    double *hi = PyArray_DATA((PyArrayObject *)items[2]);
    geob_status st;
    Py_BEGIN_ALLOW_THREADS st = geob_query_field(form, source, &o, NULL, est, lo, hi);
    Py_END_ALLOW_THREADS if (st)
    {
        for (int k = 0; k < 3; k++)
            Py_DECREF(items[k]);
        return raise_status(st);
    }
    return record(field_type, 3, items);
}

/* The full matrices for ids: one geob_query_pairs() call on every ordered pair (r, c).
 * Each distinct vertex is marched once whatever the number of pairs; both orders are
 * asked because an answer and its mirror differ in the last bits (the estimate marches
 * from i on the filled scan), and the matrices must equal query_pairs()'s. */
static PyObject *pairwise(PyObject *self, PyObject *args, PyObject *kwargs)
{
    (void)self;
    static char *kw[] = {"model", "ids", QUERY_KWARGS, "progress", NULL};
    PyObject *model, *ids_obj, *progress = Py_None;
    QUERY_DEFAULTS;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OO|$" QUERY_FORMAT "O:pairwise", kw, &model,
                                     &ids_obj, QUERY_ARGS, &progress))
        return NULL;
    geob_query_options o;
    if (query_options_from(&o, bounds, estimate, geodesics, threads, slack) < 0)
        return NULL;
    const geob_form *form = model_for(model, &o);
    if (!form)
        return NULL;
    size_t len = 0;
    geob_id *ids = ids_from(ids_obj, "ids", 1, 0, form_n_verts(form), "the mesh has",
                            "a 1-d integer array of vertex ids", &len);
    if (!ids)
        return NULL;
    PyObject *result = NULL;
    geob_id *pairs = NULL;
    geob_answer *answers = NULL;
    size_t n_pairs = len * len;
    if (len > 0 && (len > SIZE_MAX / len || n_pairs > SIZE_MAX / sizeof *answers / 2)) {
        PyErr_Format(PyExc_ValueError, "ids: %zu ids are too many for one matrix", len);
        goto done;
    }
    pairs = PyMem_Malloc((2 * n_pairs + 1) * sizeof *pairs);
    answers = PyMem_Malloc((n_pairs + 1) * sizeof *answers);
    if (!pairs || !answers) {
        PyErr_NoMemory();
        goto done;
    }
    for (size_t p = 0; p < n_pairs; p++) {
        pairs[2 * p] = ids[p / len];
        pairs[2 * p + 1] = ids[p % len];
    }
    geob_status st = answer_pairs(form, pairs, n_pairs, &o, progress, answers);
    if (st || PyErr_Occurred()) {
        raise_status(st);
        goto done;
    }
    npy_intp dims[2] = {(npy_intp)len, (npy_intp)len};
    PyObject *items[] = {(PyObject *)new_array(2, dims, NPY_DOUBLE),
                         (PyObject *)new_array(2, dims, NPY_DOUBLE),
                         (PyObject *)new_array(2, dims, NPY_DOUBLE),
                         (PyObject *)new_array(2, dims, NPY_DOUBLE),
                         (PyObject *)new_array(2, dims, NPY_BOOL)};
    if (items[0] && items[1] && items[2] && items[3] && items[4]) {
        double *est = PyArray_DATA((PyArrayObject *)items[0]);
        double *lo = PyArray_DATA((PyArrayObject *)items[1]);
        double *hi = PyArray_DATA((PyArrayObject *)items[2]);
        double *eb = PyArray_DATA((PyArrayObject *)items[3]);
        npy_bool *ex = PyArray_DATA((PyArrayObject *)items[4]);
        for (size_t p = 0; p < n_pairs; p++) {
            est[p] = answers[p].estimate;
            lo[p] = answers[p].lower;
            hi[p] = answers[p].upper;
            eb[p] = answers[p].error_bound;
            ex[p] = answers[p].exact != 0;
        }
    }
    result = record(pairwise_type, 5, items);
done:
    PyMem_Free(answers);
    PyMem_Free(pairs);
    PyMem_Free(ids);
    return result;
}

static PyObject *colormap(PyObject *self, PyObject *args, PyObject *kwargs)
{
    (void)self;
    static char *kw[] = {"values", "lo", "hi", NULL};
    PyObject *values_obj;
    double lo, hi;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "Odd:colormap", kw, &values_obj, &lo, &hi))
        return NULL;
    PyArrayObject *a = checked_array(values_obj, "values", 1, 0, 0, "a 1-d array of numbers");
    if (!a)
        return NULL;
    PyArrayObject *v = (PyArrayObject *)PyArray_FROM_OTF((PyObject *)a, NPY_DOUBLE,
                                                         NPY_ARRAY_IN_ARRAY | NPY_ARRAY_FORCECAST);
    Py_DECREF(a);
    if (!v)
        return NULL;
    npy_intp dims[2] = {PyArray_DIM(v, 0), 3};
    PyArrayObject *rgb = new_array(2, dims, NPY_UINT8);
    if (rgb)
        geob_colormap(PyArray_DATA(v), (size_t)dims[0], lo, hi, PyArray_DATA(rgb));
    Py_DECREF(v);
    return (PyObject *)rgb;
}

/* ------------------------------------------------------------------ types, module */

#define COUNT(name, k, doc)                                \
    {                                                      \
        name, mesh_count, NULL, doc, (void *)(intptr_t)(k) \
    }
static PyGetSetDef mesh_getset[] = {
    COUNT("n_verts", 0, "Number of vertices."),
    COUNT("n_faces", 1, "Triangles (after fan triangulation, less faces left out as errors)."),
    COUNT("n_edges", 2, "Number of edges."),
    COUNT("n_rim_edges", 3, "Edges with exactly one face (the rims of holes and borders)."),
    COUNT("n_rim_loops", 4, "Closed walks along rim edges."),
    COUNT("n_components", 5, "Connected components (an unreferenced vertex is one)."),
    COUNT("n_errors", 6, "Problems that make the stages refuse the mesh."),
    COUNT("n_nonmanifold_edges", 7, "Edges with more than two faces."),
    COUNT("n_nonmanifold_vertices", 8, "Vertices whose faces form more than one fan."),
    {"mean_edge_length", mesh_mean_edge_length, NULL, "Mean edge length (0 without edges).", NULL},
    {"vertices", mesh_vertices, NULL, "(n_verts, 3) float64 coordinates, read-only view.", NULL},
    {"faces", mesh_faces, NULL, "(n_faces, 3) uint32 vertex ids, read-only view.", NULL},
    {"components", mesh_components, NULL, "(n_verts,) uint32 component of each vertex.", NULL},
    {"rim_loops", mesh_rim_loops, NULL, "List of RimLoop(verts, n_edges, length, closed).", NULL},
    {"problems", mesh_problems, NULL,
     "List of Problem(kind, is_error, element, other, message), errors first.", NULL},
    {"problem_counts", mesh_problem_counts, NULL, "Dict kind -> count (all, not only recorded).",
     NULL},
    {NULL, NULL, NULL, NULL, NULL}};

static PyMethodDef mesh_methods[] = {
    {"distance", (PyCFunction)(void (*)(void))mesh_distance, METH_VARARGS | METH_KEYWORDS,
     "distance(source, *, geodesics='exact', counts=False, stop_radius=None, targets=None)"
     "\n--\n\n"
     "Geodesic distance from vertex `source` to every vertex: (n_verts,) float64, inf where\n"
     "unreachable. source may be several ids: the distance to the nearest of them, in one\n"
     "run (gdist's source_indices). geodesics='exact' (window propagation) or 'fmm' (fast\n"
     "marching). With counts=True: (dist, m, m_h), the path edge counts and rim edge counts\n"
     "(uint32; from several sources on fmm only). stop_radius: stop there (gdist's\n"
     "max_distance): vertices farther get inf. targets: ids; the values at those only."},
    {"geodesic_path", (PyCFunction)(void (*)(void))mesh_geodesic_path, METH_VARARGS | METH_KEYWORDS,
     "geodesic_path(source, target, *, edges=False)\n--\n\n"
     "The exact shortest path from vertex `source` to vertex `target` on the surface:\n"
     "(length, points), points (N, 3) float64 from source to target, each where the path\n"
     "crosses an edge or passes a vertex, so that every segment lies in one face; length\n"
     "is the polyline's (a path on the surface: an upper bound of the geodesic, equal to\n"
     "it to rounding). (inf, an empty (0, 3) array) where target cannot be reached.\n"
     "edges=True: (length, points, edges), edges (N, 2) uint32, the ends of the mesh edge\n"
     "each point lies on (its vertex twice where the path passes a vertex)."},
    {"distances", (PyCFunction)(void (*)(void))mesh_distances, METH_VARARGS | METH_KEYWORDS,
     "distances(sources, *, geodesics='exact', threads=0, weights=False, progress=None)\n--\n\n"
     "(len(sources), n_verts) float64 distances, row r from sources[r], on all threads with\n"
     "the GIL released. weights=True (fmm only): (dist, weight), w = 1 - m_h / m."},
    {"fill", (PyCFunction)(void (*)(void))mesh_fill, METH_VARARGS | METH_KEYWORDS,
     "fill(*, fair=True, cotangent=True, fixed_rings=2, density=1.4142135623730951,\n"
     "     max_loop_edges=10000, progress=None, keep_crossing=True)\n--\n\n"
     "The mesh with its holes filled: Fill(mesh, patch_verts, patch_faces, loops, n_filled).\n"
     "density: the patch's refinement, sqrt(2) by default (geob_fill_options).\n"
     "keep_crossing: keep a patch that crosses the scan or itself (its FillLoop's\n"
     "n_crossings says where); False leaves its loop open."},
    {"write_ply", (PyCFunction)(void (*)(void))mesh_write_ply, METH_VARARGS | METH_KEYWORDS,
     "write_ply(path, *, scalars=None, rgb=None, ascii=False, comment=None)\n--\n\n"
     "Write as PLY with per-vertex scalars (dict name -> (n_verts,) array) and colours."},
    {"render_png", (PyCFunction)(void (*)(void))mesh_render_png, METH_VARARGS | METH_KEYWORDS,
     "render_png(path, rgb, *, width=480, height=480, views=3, title=None, bar_lo=0, bar_hi=1,\n"
     "           bar_label=None)\n--\n\n"
     "Render with per-vertex colours (colormap()'s) as a PNG of `views` views side by side,\n"
     "each `width` by `height` pixels (so the picture is views * width wide), a title band\n"
     "above them and a colour bar below where bar_label is given (geob_render_png)."},
    {NULL, NULL, 0, NULL}};

static PyType_Slot mesh_slots[] = {
    {Py_tp_doc, "Mesh(V, F, *, keep_invalid=False, allow_nonmanifold=False)\n--\n\n"
                "A triangle mesh with its topology report, from an (n, 3) float array of\n"
                "coordinates and an (m, 3) integer array of vertex ids (copied)."},
    {Py_tp_new, mesh_new},
    {Py_tp_dealloc, mesh_dealloc},
    {Py_tp_repr, mesh_repr},
    {Py_tp_getset, mesh_getset},
    {Py_tp_methods, mesh_methods},
    {0, NULL}};

static PyGetSetDef form_getset[] = {
    {"mesh", form_mesh, NULL, "The form's mesh (the scan), a Mesh.", NULL},
    {"filled", form_filled, NULL,
     "Fill(mesh, patch_verts, patch_faces, loops, n_filled), or "
     "None when built with fill=False.",
     NULL},
    {"n_samples", form_n_samples, NULL, "Samples of the embedding (0: none).", NULL},
    {"dim", form_dim, NULL, "Embedding dimension k.", NULL},
    {"samples", form_samples, NULL, "(n_samples,) uint32 sample vertex ids.", NULL},
    {"embedding", form_embedding, NULL, "(n_samples, dim) float64 canonical coordinates.", NULL},
    {"coordinates", form_coordinates, NULL,
     "(n_verts, dim) float64: every vertex's place in the canonical form (a copy; (0, 0) "
     "without an embedding).",
     NULL},
    {"report", form_report, NULL, "Dict: the least-squares MDS report of the build.", NULL},
    {"options", form_options, NULL, "Dict: the options the form was built with.", NULL},
    {NULL, NULL, NULL, NULL, NULL}};

static PyMethodDef form_methods[] = {
    {"build", (PyCFunction)(void (*)(void))form_build, METH_VARARGS | METH_KEYWORDS | METH_CLASS,
     "build(mesh, *, samples=500, dim=3, solver='lbfgs', seed=1, fill=True, threads=0,\n"
     "      max_iter=1000, rel_tol=1e-6, grad_tol=1e-7, memory_limit=0, progress=None)\n--\n\n"
     "The canonical form of a mesh (Wuhrer et al., section 4): the scan's holes filled\n"
     "(fill=True), `samples` farthest point samples embedded in R^dim by weighted\n"
     "least-squares MDS (solver 'lbfgs' or 'smacof', from classical MDS), and every vertex\n"
     "placed in it. samples=0: the scan and its fill only, which queries with\n"
     "estimate='filled' need, in about the fill's time. memory_limit: bytes for the\n"
     "dissimilarity store (0: half the memory). The same mesh and options give the same\n"
     "form; the GIL is released; progress(stage, fraction, stress) may return True to\n"
     "cancel."},
    {"load", (PyCFunction)(void (*)(void))form_load, METH_VARARGS | METH_KEYWORDS | METH_CLASS,
     "load(path)\n--\n\n"
     "Load a form file (checksummed: a damaged one raises CorruptError); the fill is made\n"
     "again, as the build made it."},
    {"save", (PyCFunction)(void (*)(void))form_save, METH_VARARGS | METH_KEYWORDS,
     "save(path)\n--\n\nSave in geobound's form format (written beside, then renamed)."},
    {"check_mesh", form_check_mesh, METH_O,
     "check_mesh(mesh)\n--\n\nRaise MismatchError unless mesh is the form's mesh."},
    {NULL, NULL, 0, NULL}};

static PyType_Slot form_slots[] = {
    {Py_tp_doc, "The canonical form, and the fill, of a mesh: what queries read.\n"
                "Make one with Form.build(mesh) or Form.load(path)."},
    {Py_tp_new, form_no_new},
    {Py_tp_dealloc, form_dealloc},
    {Py_tp_repr, form_repr},
    {Py_tp_getset, form_getset},
    {Py_tp_methods, form_methods},
    {0, NULL}};

static PyType_Slot fill_handle_slots[] = {{Py_tp_doc, "Owner of a fill's memory (internal)."},
                                          {Py_tp_new, form_no_new},
                                          {Py_tp_dealloc, fill_handle_dealloc},
                                          {0, NULL}};

static PyType_Spec mesh_spec = {"geobound.Mesh", sizeof(mesh_object), 0, Py_TPFLAGS_DEFAULT,
                                mesh_slots};
static PyType_Spec form_spec = {"geobound.Form", sizeof(form_object), 0, Py_TPFLAGS_DEFAULT,
                                form_slots};
static PyType_Spec fill_handle_spec = {"geobound._FillHandle", sizeof(fill_handle_object), 0,
                                       Py_TPFLAGS_DEFAULT, fill_handle_slots};

static PyStructSequence_Field rim_loop_fields[] = {{"verts", "uint32 vertex ids in walking order"},
                                                   {"n_edges", "rim edges"},
                                                   {"length", "sum of the edge lengths"},
                                                   {"closed", "the walk returned to its start"},
                                                   {NULL, NULL}};
static PyStructSequence_Field problem_fields[] = {{"kind", "stable name, e.g. 'nonmanifold_edge'"},
                                                  {"is_error", "stages refuse the mesh"},
                                                  {"element",
                                                   "vertex, face or an edge's first vertex"},
                                                  {"other", "second element or None"},
                                                  {"message", "what and where"},
                                                  {NULL, NULL}};
static PyStructSequence_Field fill_fields[] = {
    {"mesh", "the filled Mesh: scan vertices and faces first, then the patches'"},
    {"patch_verts", "(n_verts,) bool: vertex of a patch"},
    {"patch_faces", "(n_faces,) bool: face of a patch"},
    {"loops", "list of FillLoop, one per rim loop of the scan"},
    {"n_filled", "loops closed by a patch"},
    {NULL, NULL}};
static PyStructSequence_Field fill_loop_fields[] = {
    {"loop", "the scan's rim loop id"},
    {"n_rim_edges", "edges of the loop"},
    {"n_verts_added", "patch vertices"},
    {"n_faces_added", "patch faces"},
    {"filled", "closed by a patch"},
    {"reason", "why not ('' when filled)"},
    {"n_crossings", "face pairs where its patch crosses the scan or itself (kept; attribute "
                    "only, not in the tuple)"},
    {"crossing", "the first of them in words, or '' (attribute only)"},
    {"joined", "the loop joined to it by one patch (both bound one missing region), or None "
               "(attribute only)"},
    {NULL, NULL}};
#define ANSWER_FIELDS                                                                        \
    {"i", "first vertex"}, {"j", "second vertex"},                                           \
        {"estimate", "estimated geodesic on the complete surface, clamped into the bounds"}, \
        {"lower", "lower bound"}, {"upper", "upper bound (inf across components)"},          \
        {"error_bound", "max(|d - lower|, |upper - d|) / d"},                                \
        {"holed_geodesic", "geodesic on the scan (the upper bound)"},                        \
        {"fmm_distance", "the marching value of the same geodesic"},                         \
        {"n_edges", "m: edges of the path"}, {"n_rim", "m_h: of those, along rim edges"},    \
    {                                                                                        \
        "exact", "the scan's geodesic is the answer"                                         \
    }
#define CERTIFIED_FIELD                                                                       \
    {                                                                                         \
        "certified", "the interval is guaranteed (tight bounds, exact geodesics, a manifold)" \
    }
static PyStructSequence_Field answers_fields[] = {
    ANSWER_FIELDS,
    {"source", "uint8 codes of geobound.Source (FILLED, FORM, SCAN, BRIDGE)"},
    CERTIFIED_FIELD,
    {NULL, NULL}};
static PyStructSequence_Field answer_fields[] = {ANSWER_FIELDS,
                                                 {"source", "'filled', 'form', 'scan' or 'bridge'"},
                                                 CERTIFIED_FIELD,
                                                 {NULL, NULL}};
static PyStructSequence_Field field_fields[] = {{"estimate", "(n_verts,) estimates"},
                                                {"lower", "(n_verts,) lower bounds"},
                                                {"upper", "(n_verts,) upper bounds"},
                                                {NULL, NULL}};
static PyStructSequence_Field pairwise_fields[] = {{"estimate", "(len, len) estimates"},
                                                   {"lower", "(len, len) lower bounds"},
                                                   {"upper", "(len, len) upper bounds"},
                                                   {"error_bound", "(len, len) error bounds"},
                                                   {"exact", "(len, len) bool"},
                                                   {NULL, NULL}};

/* A record type of `fields`; the first n_in_tuple of them (0: all) are its tuple, the
 * rest attributes only, so that fields added later leave unpacking as it was. */
static PyTypeObject *new_record_type(const char *name, const char *doc,
                                     PyStructSequence_Field *fields, int n_in_tuple)
{
    int n = 0;
    while (fields[n].name)
        n++;
    PyStructSequence_Desc desc = {name, doc, fields, n_in_tuple ? n_in_tuple : n};
    return PyStructSequence_NewType(&desc);
}

/* What every query's docstring says of the model and the keyword arguments. */
#define QUERY_ARGS_DOC                                                                      \
    "model: a Form (Form.build or Form.load) or a Mesh (its holes filled on first use,\n"   \
    "kept with it). bounds: 'tight' (certified on exact geodesics) or 'paper' (Wuhrer et\n" \
    "al.'s). estimate: 'filled' (the filled scan's geodesic) or 'form' (the canonical\n"    \
    "form's distance; a Form built with samples). geodesics: 'exact' or 'fmm' (faster;\n"   \
    "its bounds then rest on fmm_slack, `slack`). threads: 0 = all. docs/bounds.md says\n"  \
    "what each mode guarantees; `certified` says it per answer."

static PyMethodDef module_methods[] = {
    {"read_mesh", (PyCFunction)(void (*)(void))read_mesh, METH_VARARGS | METH_KEYWORDS,
     "read_mesh(path, *, keep_invalid=False, allow_nonmanifold=False, format='auto')\n--\n\n"
     "Read a PLY (ASCII or binary), OFF, OBJ or STL file into a Mesh; format: 'auto' (by\n"
     "the file's contents and extension), 'ply', 'off', 'obj' or 'stl'. A mesh with errors\n"
     "is refused (MeshError or ParseError naming the line, face or vertex) unless\n"
     "keep_invalid; one with non-manifold edges or vertices unless allow_nonmanifold (its\n"
     "answers are then not certified). read_arrays(path) gives (V, F) instead."},
    {"query_pairs", (PyCFunction)(void (*)(void))query_pairs, METH_VARARGS | METH_KEYWORDS,
     "query_pairs(model, pairs, *, bounds='tight', estimate='filled', geodesics='exact',\n"
     "            threads=0, slack=None, progress=None)\n--\n\n"
     "Estimates with bounds for an (m, 2) array of vertex pairs, on all threads with the\n"
     "GIL released: Answers of (m,) arrays (i, j, estimate, lower, upper, error_bound,\n"
     "holed_geodesic, fmm_distance, n_edges, n_rim, exact, source codes, certified); the\n"
     "true geodesic on the complete surface lies in [lower, upper]. A pair and its mirror\n"
     "get one answer bit for bit. progress(stage, fraction, stress) may return True to\n"
     "cancel.\n" QUERY_ARGS_DOC},
    {"query_pair", (PyCFunction)(void (*)(void))query_pair, METH_VARARGS | METH_KEYWORDS,
     "query_pair(model, i, j, *, bounds='tight', estimate='filled', geodesics='exact',\n"
     "           threads=0, slack=None)\n--\n\n"
     "One pair: an Answer of scalars (its fields as query_pairs' arrays; "
     "source a name).\n" QUERY_ARGS_DOC},
    {"query_field", (PyCFunction)(void (*)(void))query_field, METH_VARARGS | METH_KEYWORDS,
     "query_field(model, source, *, bounds='tight', estimate='filled', geodesics='exact',\n"
     "            threads=0, slack=None)\n--\n\n"
     "Estimate and bounds from one vertex to every vertex: Field(estimate, lower, upper) of\n"
     "(n_verts,) arrays (the paper's Figure 8). The rim term of tight bounds is relaxed\n"
     "for a field (still a bound), from one more march.\n" QUERY_ARGS_DOC},
    {"pairwise", (PyCFunction)(void (*)(void))pairwise, METH_VARARGS | METH_KEYWORDS,
     "pairwise(model, ids, *, bounds='tight', estimate='filled', geodesics='exact',\n"
     "         threads=0, slack=None, progress=None)\n--\n\n"
     "The (len(ids), len(ids)) symmetric matrices of estimates, lower and upper bounds,\n"
     "error bounds and exact flags of every pair of ids, in one query_pairs call (each\n"
     "pair answered once): Pairwise(estimate, lower, upper, error_bound, exact).\n" QUERY_ARGS_DOC},
    {"colormap", (PyCFunction)(void (*)(void))colormap, METH_VARARGS | METH_KEYWORDS,
     "colormap(values, lo, hi)\n--\n\n"
     "(n, 3) uint8 colours of geobound's colour map (dark blue to light yellow) for values\n"
     "from lo to hi (clamped), grey (128, 128, 128) where a value is NaN or infinite: the\n"
     "colours Mesh.render_png and write_ply take."},
    {NULL, NULL, 0, NULL}};

static struct PyModuleDef module_def = {PyModuleDef_HEAD_INIT,
                                        "geobound._geobound",
                                        "The C extension of geobound.",
                                        -1,
                                        module_methods,
                                        NULL,
                                        NULL,
                                        NULL,
                                        NULL};

/* Add `obj` (a new reference, stolen) to the module as `name`. */
static int add(PyObject *module, const char *name, PyObject *obj)
{
    if (!obj)
        return -1;
    if (PyModule_AddObject(module, name, obj) < 0) {
        Py_DECREF(obj);
        return -1;
    }
    return 0;
}

PyMODINIT_FUNC PyInit__geobound(void)
{
    import_array();
    PyObject *m = PyModule_Create(&module_def);
    if (!m)
        return NULL;
    static const char *const error_names[] = {
        NULL,        "InvalidArgumentError", "NoMemoryError", "FileError",    "ParseError",
        "MeshError", "CanceledError",        "LimitError",    "CorruptError", "MismatchError"};
    char qualified[64];
    if (!(error_base =
              PyErr_NewExceptionWithDoc("geobound.Error",
                                        "A geobound call failed: .status (the C geob_status), "
                                        ".status_name and .message (what is wrong and where).",
                                        NULL, NULL)))
        goto fail;
    Py_INCREF(error_base);
    if (add(m, "Error", error_base) < 0)
        goto fail;
    for (int st = 1; st <= GEOB_EMISMATCH; st++) {
        snprintf(qualified, sizeof qualified, "geobound.%s", error_names[st]);
        /* InvalidArgumentError and ParseError are ValueErrors too (a bad value, a bad
         * file's content: as numpy's and the csv module's parsers raise), NoMemoryError a
         * MemoryError, FileError an OSError: code that catches the built-in kinds keeps
         * working */
        PyObject *extra = st == GEOB_EINVAL || st == GEOB_EPARSE ? PyExc_ValueError
                          : st == GEOB_ENOMEM                    ? PyExc_MemoryError
                          : st == GEOB_EIO                       ? PyExc_OSError
                                                                 : NULL;
        PyObject *bases = extra ? PyTuple_Pack(2, error_base, extra) : PyTuple_Pack(1, error_base);
        if (!bases)
            goto fail;
        error_types[st] = PyErr_NewException(qualified, bases, NULL);
        Py_DECREF(bases);
        if (!error_types[st])
            goto fail;
        Py_INCREF(error_types[st]);
        if (add(m, error_names[st], error_types[st]) < 0)
            goto fail;
    }
    if (!(mesh_type = (PyTypeObject *)PyType_FromSpec(&mesh_spec)) ||
        !(form_type = (PyTypeObject *)PyType_FromSpec(&form_spec)) ||
        !(fill_handle_type = (PyTypeObject *)PyType_FromSpec(&fill_handle_spec)))
        goto fail;
    Py_INCREF(mesh_type);
    Py_INCREF(form_type);
    if (add(m, "Mesh", (PyObject *)mesh_type) < 0 || add(m, "Form", (PyObject *)form_type) < 0)
        goto fail;
    if (!(rim_loop_type =
              new_record_type("geobound.RimLoop", "One rim loop of a mesh.", rim_loop_fields, 0)) ||
        !(problem_type = new_record_type("geobound.Problem", "One problem found in a mesh.",
                                         problem_fields, 0)) ||
        !(fill_type =
              new_record_type("geobound.Fill", "A mesh with its holes filled.", fill_fields, 0)) ||
        !(fill_loop_type =
              new_record_type("geobound.FillLoop", "What the fill did with one rim loop.",
                              fill_loop_fields, 6)) ||
        !(answers_type =
              new_record_type("geobound.Answers", "Answers of query_pairs(): one array per field.",
                              answers_fields, 0)) ||
        !(answer_type =
              new_record_type("geobound.Answer", "The answer for one pair.", answer_fields, 0)) ||
        !(field_type = new_record_type("geobound.Field", "Estimate and bounds from one vertex.",
                                       field_fields, 0)) ||
        !(pairwise_type = new_record_type("geobound.Pairwise", "Matrices of estimates and bounds.",
                                          pairwise_fields, 0)))
        goto fail;
    PyTypeObject *records[] = {rim_loop_type, problem_type, fill_type,  fill_loop_type,
                               answers_type,  answer_type,  field_type, pairwise_type};
    static const char *const record_names[] = {"RimLoop", "Problem", "Fill",  "FillLoop",
                                               "Answers", "Answer",  "Field", "Pairwise"};
    for (int k = 0; k < 8; k++) {
        Py_INCREF(records[k]);
        if (add(m, record_names[k], (PyObject *)records[k]) < 0)
            goto fail;
    }
    if (add(m, "__version__", PyUnicode_FromString(geob_version_string())) < 0 ||
        add(m, "HEADER_VERSION", PyLong_FromLong(GEOB_VERSION_NUMBER)) < 0 ||
        add(m, "LIBRARY_VERSION", PyLong_FromLong(geob_version_number())) < 0 ||
        add(m, "EXACT_ROUNDING", PyFloat_FromDouble(GEOB_EXACT_ROUNDING)) < 0)
        goto fail;
    return m;
fail:
    Py_DECREF(m);
    return NULL;
}
