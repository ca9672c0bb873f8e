/* GE genotype-to-phenotype mapping in C: the integer-table stack mapper of `mapper.py`
 * (`Mapper.map_iterative`, the reference) with the same results, built by setuptools.
 *
 * A `Tables` object holds one grammar compiled into flat arrays; it never changes after
 * construction (there is no __init__ to call again), so a map that runs Python code while
 * converting a codon (an int-like object's __index__) cannot see the tables change. All
 * scratch memory belongs to one call, so calls are reentrant. The GIL is held throughout a
 * call (the code reads list items and creates Python objects); the module does not declare
 * itself free-threading safe, so a free-threaded interpreter keeps the GIL on for it.
 *
 * Memory: the derivation is capped at `max_nodes` tree nodes (each symbol a production
 * pushes counts, the start symbol is one), so the stack holds at most max_nodes entries and
 * the phenotype at most max_nodes terminals; a genome whose tree would grow past the cap is
 * invalid. Every buffer grows by doubling with overflow checks; failures raise MemoryError.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include <stdint.h>
#include <string.h>

/* The rest of a production still to derive: symbols syms[cur..end), at tree level `level`. */
typedef struct {
    int32_t cur, end, level;
} Frame;

typedef struct {
    int32_t sym_first, sym_end; /* its symbols: syms[sym_first..sym_end) */
    int32_t nodes;              /* tree nodes it adds (its length in the grammar) */
} Prod;

/* Terminal texts are copied 16 bytes at a time when shorter: pool and output keep this slack. */
#define SHORT_TEXT 16

typedef struct {
    PyObject_HEAD
    int32_t n_nt;
    int32_t start;
    int32_t *nprod;      /* per non-terminal: number of productions */
    int32_t *first;      /* per non-terminal: index of its first production */
    Prod *prods;
    int32_t *syms;       /* >= 0: non-terminal id; < 0: terminal ~sym; runs of text joined */
    Py_ssize_t *term_off; /* per terminal: offset into pool */
    Py_ssize_t *term_len;
    char *pool;          /* UTF-8 (surrogatepass) text of all terminals */
    int ascii;           /* every terminal is ASCII: the phenotype is built without decoding */
    int64_t max_wraps;   /* clamped copy for arithmetic */
    PyObject *max_wraps_obj; /* reported for invalid genomes, exactly as given */
    int64_t max_nodes;
    int64_t codon_lcm;   /* lcm of all production counts > 1, 0 when it exceeds 2^62 */
    PyObject *codon_lcm_obj;
    PyTypeObject *result_type; /* MapResult: a tuple subclass */
} Tables;

/* Scratch memory of one call, reused by every genome of a map_many batch. */
typedef struct {
    Frame *stack;
    Py_ssize_t stack_cap;
    char *out;
    Py_ssize_t out_cap;
    int64_t *codons;
    Py_ssize_t codons_cap;
    Frame stack0[256];
    char out0[2048];
    int64_t codons0[256];
} Work;

static void work_init(Work *w) {
    w->stack = w->stack0;
    w->stack_cap = (Py_ssize_t)(sizeof w->stack0 / sizeof w->stack0[0]);
    w->out = w->out0;
    w->out_cap = (Py_ssize_t)sizeof w->out0;
    w->codons = w->codons0;
    w->codons_cap = (Py_ssize_t)(sizeof w->codons0 / sizeof w->codons0[0]);
}

static void work_free(Work *w) {
    if (w->stack != w->stack0) PyMem_Free(w->stack);
    if (w->out != w->out0) PyMem_Free(w->out);
    if (w->codons != w->codons0) PyMem_Free(w->codons);
}

/* Grow *buf (elements of `size` bytes, `inline_buf` when not yet on the heap) to hold at
 * least `need` elements, keeping the first `keep`. 0 on success, -1 with MemoryError. */
static int grow(void **buf, Py_ssize_t *cap, Py_ssize_t need, Py_ssize_t keep, size_t size,
                void *inline_buf) {
    Py_ssize_t cap2 = *cap;
    while (cap2 < need) {
        if (cap2 > PY_SSIZE_T_MAX / 2) {
            cap2 = need;
            break;
        }
        cap2 *= 2;
    }
    if ((size_t)cap2 > (size_t)PY_SSIZE_T_MAX / size) {
        PyErr_NoMemory();
        return -1;
    }
    void *p;
    if (*buf == inline_buf) {
        p = PyMem_Malloc((size_t)cap2 * size);
        if (p != NULL) memcpy(p, *buf, (size_t)keep * size);
    } else {
        p = PyMem_Realloc(*buf, (size_t)cap2 * size);
    }
    if (p == NULL) {
        PyErr_NoMemory();
        return -1;
    }
    *buf = p;
    *cap = cap2;
    return 0;
}

static void tables_dealloc(Tables *t) {
    PyMem_Free(t->nprod);
    PyMem_Free(t->first);
    PyMem_Free(t->prods);
    PyMem_Free(t->syms);
    PyMem_Free(t->term_off);
    PyMem_Free(t->term_len);
    PyMem_Free(t->pool);
    Py_XDECREF(t->max_wraps_obj);
    Py_XDECREF(t->codon_lcm_obj);
    Py_XDECREF(t->result_type);
    Py_TYPE(t)->tp_free((PyObject *)t);
}

#define TOO_BIG(x) ((x) >= INT32_MAX)

/* Tables(productions, start, max_wraps, max_nodes, codon_lcm, result_type)
 *
 * productions[nt][k] is the k-th production of non-terminal nt, a sequence of symbols: an int
 * (non-terminal id, 0 <= id < len(productions)) or a str (terminal text). Runs of terminals
 * are joined into one pushed terminal (empty text is not pushed); the production still adds
 * as many tree nodes as it has symbols. */
static PyObject *tables_new(PyTypeObject *type, PyObject *args, PyObject *kwds) {
    static char *kwlist[] = {"productions", "start", "max_wraps", "max_nodes", "codon_lcm",
                             "result_type", NULL};
    PyObject *prods_arg, *max_wraps_obj, *codon_lcm_obj, *result_type;
    int start;
    long long max_nodes;
    if (!PyArg_ParseTupleAndKeywords(args, kwds, "OiOLOO:Tables", kwlist, &prods_arg, &start,
                                     &max_wraps_obj, &max_nodes, &codon_lcm_obj,
                                     &result_type))
        return NULL;
    if (!PyType_Check(result_type) ||
        !PyType_IsSubtype((PyTypeObject *)result_type, &PyTuple_Type)) {
        PyErr_SetString(PyExc_TypeError, "result_type must be a tuple subclass");
        return NULL;
    }
    if (!PyLong_Check(max_wraps_obj) || !PyLong_Check(codon_lcm_obj)) {
        PyErr_SetString(PyExc_TypeError, "max_wraps and codon_lcm must be ints");
        return NULL;
    }
    int overflow;
    long long max_wraps = PyLong_AsLongLongAndOverflow(max_wraps_obj, &overflow);
    if (max_wraps == -1 && PyErr_Occurred()) return NULL;
    if (overflow < 0 || (overflow == 0 && max_wraps < 0)) {
        PyErr_SetString(PyExc_ValueError, "max_wraps must be >= 0");
        return NULL;
    }
    if (overflow > 0 || max_wraps > INT64_MAX / 2) max_wraps = INT64_MAX / 2;
    if (max_nodes < 1 || max_nodes > INT32_MAX - 1) {
        PyErr_SetString(PyExc_ValueError, "max_nodes must be in [1, 2**31 - 2]");
        return NULL;
    }
    long long codon_lcm = PyLong_AsLongLongAndOverflow(codon_lcm_obj, &overflow);
    if (codon_lcm == -1 && PyErr_Occurred()) return NULL;
    if (overflow != 0 || codon_lcm < 0) {
        PyErr_SetString(PyExc_ValueError, "codon_lcm must be in [0, 2**63)");
        return NULL;
    }

    PyObject *nts = PySequence_Fast(prods_arg, "productions must be a sequence");
    if (nts == NULL) return NULL;
    Tables *t = (Tables *)type->tp_alloc(type, 0);
    if (t == NULL) {
        Py_DECREF(nts);
        return NULL;
    }
    Py_INCREF(max_wraps_obj);
    t->max_wraps_obj = max_wraps_obj;
    Py_INCREF(codon_lcm_obj);
    t->codon_lcm_obj = codon_lcm_obj;
    Py_INCREF(result_type);
    t->result_type = (PyTypeObject *)result_type;
    t->max_wraps = max_wraps;
    t->max_nodes = max_nodes;
    t->codon_lcm = codon_lcm;
    t->ascii = 1;

    Py_ssize_t n_nt = PySequence_Fast_GET_SIZE(nts);
    PyObject **per_nt = NULL; /* PySequence_Fast of each non-terminal's productions */
    Py_ssize_t n_prod = 0, n_sym = 0, n_term = 0, pool_len = 0;
    if (n_nt < 1 || TOO_BIG(n_nt)) {
        PyErr_SetString(PyExc_ValueError, "a grammar needs 1 .. 2**31 - 2 non-terminals");
        goto fail;
    }
    if (start < 0 || start >= n_nt) {
        PyErr_SetString(PyExc_ValueError, "start is not a non-terminal id");
        goto fail;
    }
    t->n_nt = (int32_t)n_nt;
    t->start = start;
    per_nt = PyMem_Calloc((size_t)n_nt, sizeof(PyObject *));
    t->nprod = PyMem_Calloc((size_t)n_nt, sizeof(int32_t));
    t->first = PyMem_Calloc((size_t)n_nt, sizeof(int32_t));
    if (per_nt == NULL || t->nprod == NULL || t->first == NULL) {
        PyErr_NoMemory();
        goto fail;
    }
    /* pass 1: validate and count */
    for (Py_ssize_t i = 0; i < n_nt; i++) {
        per_nt[i] = PySequence_Fast(PySequence_Fast_GET_ITEM(nts, i),
                                    "each non-terminal's productions must be a sequence");
        if (per_nt[i] == NULL) goto fail;
        Py_ssize_t k = PySequence_Fast_GET_SIZE(per_nt[i]);
        if (k < 1) {
            PyErr_Format(PyExc_ValueError, "non-terminal %zd has no production", i);
            goto fail;
        }
        t->first[i] = (int32_t)n_prod;
        t->nprod[i] = (int32_t)k;
        n_prod += k;
        if (TOO_BIG(n_prod)) {
            PyErr_SetString(PyExc_ValueError, "too many productions");
            goto fail;
        }
        for (Py_ssize_t j = 0; j < k; j++) {
            PyObject *p = PySequence_Fast_GET_ITEM(per_nt[i], j);
            if (!PyTuple_Check(p)) {
                PyErr_SetString(PyExc_TypeError, "a production must be a tuple of symbols");
                goto fail;
            }
            Py_ssize_t len = PyTuple_GET_SIZE(p);
            int in_text = 0;
            for (Py_ssize_t s = 0; s < len; s++) {
                PyObject *sym = PyTuple_GET_ITEM(p, s);
                if (PyUnicode_Check(sym)) {
                    Py_ssize_t size;
                    if (!PyUnicode_IS_ASCII(sym)) t->ascii = 0;
                    PyObject *b = PyUnicode_AsEncodedString(sym, "utf-8", "surrogatepass");
                    if (b == NULL) goto fail;
                    size = PyBytes_GET_SIZE(b);
                    Py_DECREF(b);
                    if (size > 0 && !in_text) {
                        n_sym++;
                        n_term++;
                        in_text = 1;
                    }
                    if (size > PY_SSIZE_T_MAX / 2 - pool_len) {
                        PyErr_NoMemory();
                        goto fail;
                    }
                    pool_len += size;
                } else if (PyLong_Check(sym)) {
                    long v = PyLong_AsLong(sym);
                    if (v == -1 && PyErr_Occurred()) goto fail;
                    if (v < 0 || v >= n_nt) {
                        PyErr_Format(PyExc_ValueError,
                                     "symbol %ld of a production is not a non-terminal id", v);
                        goto fail;
                    }
                    n_sym++;
                    in_text = 0;
                } else {
                    PyErr_SetString(PyExc_TypeError,
                                    "a symbol must be an int (non-terminal) or a str");
                    goto fail;
                }
            }
            if (TOO_BIG(len) || TOO_BIG(n_sym) || TOO_BIG(n_term)) {
                PyErr_SetString(PyExc_ValueError, "grammar too large");
                goto fail;
            }
        }
    }
    t->prods = PyMem_Calloc((size_t)n_prod, sizeof(Prod));
    t->syms = PyMem_Calloc((size_t)n_sym + 1, sizeof(int32_t));
    t->term_off = PyMem_Calloc((size_t)n_term + 1, sizeof(Py_ssize_t));
    t->term_len = PyMem_Calloc((size_t)n_term + 1, sizeof(Py_ssize_t));
    t->pool = PyMem_Calloc((size_t)pool_len + SHORT_TEXT, 1);
    if (!t->prods || !t->syms || !t->term_off ||
        !t->term_len || !t->pool) {
        PyErr_NoMemory();
        goto fail;
    }
    /* pass 2: fill */
    Py_ssize_t ip = 0, is = 0, it = 0, ipool = 0;
    for (Py_ssize_t i = 0; i < n_nt; i++) {
        Py_ssize_t k = PySequence_Fast_GET_SIZE(per_nt[i]);
        for (Py_ssize_t j = 0; j < k; j++, ip++) {
            PyObject *p = PySequence_Fast_GET_ITEM(per_nt[i], j);
            Py_ssize_t len = PyTuple_GET_SIZE(p);
            Py_ssize_t first_sym = is;
            int in_text = 0;
            for (Py_ssize_t s = 0; s < len; s++) {
                PyObject *sym = PyTuple_GET_ITEM(p, s);
                if (PyUnicode_Check(sym)) {
                    PyObject *b = PyUnicode_AsEncodedString(sym, "utf-8", "surrogatepass");
                    if (b == NULL) goto fail;
                    Py_ssize_t size = PyBytes_GET_SIZE(b);
                    if (size > 0) {
                        if (!in_text) {
                            t->syms[is++] = ~(int32_t)it;
                            t->term_off[it] = ipool;
                            t->term_len[it] = 0;
                            it++;
                            in_text = 1;
                        }
                        memcpy(t->pool + ipool, PyBytes_AS_STRING(b), (size_t)size);
                        ipool += size;
                        t->term_len[it - 1] += size;
                    }
                    Py_DECREF(b);
                } else {
                    t->syms[is++] = (int32_t)PyLong_AsLong(sym);
                    in_text = 0;
                }
            }
            t->prods[ip].sym_first = (int32_t)first_sym;
            t->prods[ip].sym_end = (int32_t)is;
            t->prods[ip].nodes = (int32_t)len;
        }
    }
    if (is != n_sym || it != n_term || ipool != pool_len) { /* strings changed under us */
        PyErr_SetString(PyExc_RuntimeError, "productions changed while being compiled");
        goto fail;
    }
    for (Py_ssize_t i = 0; i < n_nt; i++) Py_DECREF(per_nt[i]);
    PyMem_Free(per_nt);
    Py_DECREF(nts);
    return (PyObject *)t;

fail:
    if (per_nt != NULL) {
        for (Py_ssize_t i = 0; i < n_nt; i++) Py_XDECREF(per_nt[i]);
        PyMem_Free(per_nt);
    }
    Py_DECREF(nts);
    Py_DECREF(t);
    return NULL;
}

/* Codon at genome index i as an int64 with the same residues as the Python int for every
 * production count: the value itself, or for ints beyond 64 bits its residue modulo the lcm
 * of all production counts. -1 with an exception set on failure (*ok = 0). */
static int64_t convert_codon(Tables *t, PyObject *item, int *ok) {
    int overflow;
    long long v;
    *ok = 1;
    if (PyLong_CheckExact(item)) {
#if PY_VERSION_HEX < 0x030C0000 && PYLONG_BITS_IN_DIGIT == 30
        /* CPython <= 3.11 layout (cpython/longintrepr.h): sign in ob_size, 30-bit digits.
         * Codons below 2^60 take two digits at most; this saves most of the call's cost. */
        const Py_ssize_t size = Py_SIZE(item);
        const digit *d = ((PyLongObject *)item)->ob_digit;
        if (size == 1) return (int64_t)d[0];
        if (size == 2) return (int64_t)d[0] | ((int64_t)d[1] << 30);
        if (size == 0) return 0;
#elif PY_VERSION_HEX >= 0x030C0000
        if (PyUnstable_Long_IsCompact((PyLongObject *)item))
            return (int64_t)PyUnstable_Long_CompactValue((PyLongObject *)item);
#endif
        v = PyLong_AsLongLongAndOverflow(item, &overflow);
        if (overflow == 0) return (int64_t)v;
    } else {
        /* an int subclass or any object with __index__, as indexing in Python accepts */
        PyObject *index = PyNumber_Index(item);
        if (index == NULL) {
            *ok = 0;
            return -1;
        }
        v = PyLong_AsLongLongAndOverflow(index, &overflow);
        if (overflow == 0) {
            Py_DECREF(index);
            if (v == -1 && PyErr_Occurred()) {
                *ok = 0;
                return -1;
            }
            return (int64_t)v;
        }
        item = index; /* owned from here */
        goto big;
    }
    Py_INCREF(item);
big:
    if (t->codon_lcm == 0) {
        Py_DECREF(item);
        PyErr_SetString(PyExc_OverflowError,
                        "codon beyond 64 bits and the grammar's production counts have an "
                        "lcm beyond 2**62");
        *ok = 0;
        return -1;
    }
    PyObject *r = PyNumber_Remainder(item, t->codon_lcm_obj);
    Py_DECREF(item);
    if (r == NULL) {
        *ok = 0;
        return -1;
    }
    v = PyLong_AsLongLong(r); /* 0 <= r < codon_lcm <= 2**62 */
    Py_DECREF(r);
    if (v == -1 && PyErr_Occurred()) {
        *ok = 0;
        return -1;
    }
    return (int64_t)v;
}

static PyObject *make_result(Tables *t, PyObject *phenotype, int valid, int64_t used,
                             PyObject *wraps_obj, int64_t wraps, int64_t depth) {
    /* phenotype: new reference or NULL for None; wraps_obj: borrowed or NULL for `wraps` */
    PyObject *items = PyTuple_New(5);
    if (items == NULL) {
        Py_XDECREF(phenotype);
        return NULL;
    }
    if (phenotype == NULL) {
        phenotype = Py_None;
        Py_INCREF(Py_None);
    }
    PyTuple_SET_ITEM(items, 0, phenotype);
    PyObject *v = valid ? Py_True : Py_False;
    Py_INCREF(v);
    PyTuple_SET_ITEM(items, 1, v);
    PyObject *u = PyLong_FromLongLong(used);
    PyObject *w;
    if (wraps_obj != NULL) {
        Py_INCREF(wraps_obj);
        w = wraps_obj;
    } else {
        w = PyLong_FromLongLong(wraps);
    }
    PyObject *d = PyLong_FromLongLong(depth);
    if (u == NULL || w == NULL || d == NULL) {
        Py_XDECREF(u);
        Py_XDECREF(w);
        Py_XDECREF(d);
        Py_DECREF(items);
        return NULL;
    }
    PyTuple_SET_ITEM(items, 2, u);
    PyTuple_SET_ITEM(items, 3, w);
    PyTuple_SET_ITEM(items, 4, d);
    /* tuple.__new__(MapResult, items), as namedtuple's own _make does */
    PyObject *args = PyTuple_Pack(1, items);
    Py_DECREF(items);
    if (args == NULL) return NULL;
    PyObject *res = PyTuple_Type.tp_new(t->result_type, args, NULL);
    Py_DECREF(args);
    return res;
}

static PyObject *map_one(Tables *t, PyObject *genome, Work *w) {
    PyObject *seq = PySequence_Fast(genome, "a genome must be a sequence of ints");
    if (seq == NULL) return NULL;
    const Py_ssize_t length = PySequence_Fast_GET_SIZE(seq);
    PyObject *result = NULL;
    if (length > w->codons_cap &&
        grow((void **)&w->codons, &w->codons_cap, length, 0, sizeof(int64_t), w->codons0) < 0)
        goto done;
    /* codon reads allowed: length * (max_wraps + 1), saturated (reads never exceed nodes) */
    int64_t limit;
    if (length == 0)
        limit = 0;
    else if (t->max_wraps + 1 > INT64_MAX / length)
        limit = INT64_MAX;
    else
        limit = (int64_t)length * (t->max_wraps + 1);

    /* Everything the loop reads lives in locals: the char stores of the phenotype could
     * alias any memory, so fields read through pointers would be reloaded after each one. */
    const int32_t *const nprod = t->nprod, *const first = t->first, *const syms = t->syms;
    const Prod *const prods = t->prods;
    const Py_ssize_t *const term_off = t->term_off, *const term_len = t->term_len;
    const char *const pool = t->pool;
    const int64_t max_nodes = t->max_nodes;
    int64_t *const codons = w->codons;
    Frame *stack = w->stack;
    Py_ssize_t stack_cap = w->stack_cap;
    char *out = w->out;
    Py_ssize_t out_cap = w->out_cap;
    Py_ssize_t sp = 0, outlen = 0;
    int64_t pos = 0, depth = 0, nodes = 1;
    /* Leftmost derivation without a symbol stack: (cur, end, lvl) is the production being
     * written, in registers; descending into a non-terminal saves what is left of it (when
     * anything is) as a frame. Same order of codon reads and the same tree as the reference. */
    int32_t cur = 0, end = 0, lvl = 0, nt = t->start, level = 1;
    for (;;) {
        /* expand non-terminal nt at tree level `level` */
        if (level > depth) depth = level;
        const int32_t n = nprod[nt];
        int32_t p = first[nt];
        if (n > 1) {
            if (pos >= limit) {
                result = make_result(t, NULL, 0, limit, t->max_wraps_obj, 0, depth);
                goto done;
            }
            int64_t c;
            if (pos < length) { /* first pass: convert the codon, keep it for later wraps */
                if (length != PySequence_Fast_GET_SIZE(seq)) {
                    PyErr_SetString(PyExc_RuntimeError, "genome changed size during mapping");
                    goto done;
                }
                int ok;
                c = convert_codon(t, PySequence_Fast_ITEMS(seq)[pos], &ok);
                if (!ok) goto done;
                codons[pos] = c;
            } else {
                c = codons[pos % length];
            }
            int64_t r;
            if (((uint64_t)c >> 32) == 0) /* 32-bit division: several times faster than 64 */
                r = (int64_t)((uint32_t)c % (uint32_t)n);
            else if ((r = c % n) < 0)
                r += n; /* Python's floor modulo for negative codons */
            p += (int32_t)r;
            pos++;
        }
        nodes += prods[p].nodes;
        if (nodes > max_nodes) {
            result = make_result(t, NULL, 0, pos, NULL, pos ? (pos - 1) / length : 0, depth);
            goto done;
        }
        if (cur != end) { /* the parent production goes on after this subtree */
            if (sp == stack_cap) {
                int failed = grow((void **)&w->stack, &w->stack_cap, sp + 1, sp, sizeof(Frame),
                                  w->stack0);
                stack = w->stack;
                stack_cap = w->stack_cap;
                if (failed) goto done;
            }
            stack[sp].cur = cur;
            stack[sp].end = end;
            stack[sp].level = lvl;
            sp++;
        }
        cur = prods[p].sym_first;
        end = prods[p].sym_end;
        lvl = level + 1;
        /* write terminals up to the next non-terminal */
        for (;;) {
            while (cur == end) {
                if (sp == 0) goto finished;
                sp--;
                cur = stack[sp].cur;
                end = stack[sp].end;
                lvl = stack[sp].level;
            }
            const int32_t sym = syms[cur++];
            if (sym >= 0) {
                nt = sym;
                level = lvl;
                break;
            }
            const Py_ssize_t len = term_len[~sym];
            if (len > out_cap - SHORT_TEXT - outlen) {
                if (len > PY_SSIZE_T_MAX - SHORT_TEXT - outlen) {
                    PyErr_NoMemory();
                    goto done;
                }
                int failed = grow((void **)&w->out, &w->out_cap, outlen + len + SHORT_TEXT,
                                  outlen, 1, w->out0);
                out = w->out;
                out_cap = w->out_cap;
                if (failed) goto done;
            }
            const char *text = pool + term_off[~sym];
            if (len <= SHORT_TEXT)
                memcpy(out + outlen, text, SHORT_TEXT);
            else
                memcpy(out + outlen, text, (size_t)len);
            outlen += len;
        }
    }
finished:
    {
        PyObject *text;
        if (t->ascii) {
            text = PyUnicode_New(outlen, 127);
            if (text != NULL) memcpy(PyUnicode_1BYTE_DATA(text), out, (size_t)outlen);
        } else {
            text = PyUnicode_DecodeUTF8(out, outlen, "surrogatepass");
        }
        if (text == NULL) goto done;
        result = make_result(t, text, 1, pos, NULL, pos ? (pos - 1) / length : 0, depth);
    }
done:
    Py_DECREF(seq);
    return result;
}

static PyObject *tables_map(Tables *t, PyObject *genome) {
    Work w;
    work_init(&w);
    PyObject *r = map_one(t, genome, &w);
    work_free(&w);
    return r;
}

static PyObject *tables_map_many(Tables *t, PyObject *genomes) {
    PyObject *seq = PySequence_Fast(genomes, "genomes must be a sequence of genomes");
    if (seq == NULL) return NULL;
    Py_ssize_t n = PySequence_Fast_GET_SIZE(seq);
    PyObject *out = PyList_New(n);
    if (out == NULL) {
        Py_DECREF(seq);
        return NULL;
    }
    Work w;
    work_init(&w);
    for (Py_ssize_t i = 0; i < n; i++) {
        /* a codon's __index__ may have shrunk a list argument */
        if (i >= PySequence_Fast_GET_SIZE(seq)) {
            PyErr_SetString(PyExc_RuntimeError, "genomes changed size during mapping");
            Py_CLEAR(out);
            break;
        }
        PyObject *g = PySequence_Fast_ITEMS(seq)[i];
        Py_INCREF(g);
        PyObject *r = map_one(t, g, &w);
        Py_DECREF(g);
        if (r == NULL) {
            Py_CLEAR(out);
            break;
        }
        PyList_SET_ITEM(out, i, r);
    }
    work_free(&w);
    Py_DECREF(seq);
    return out;
}

static PyMethodDef tables_methods[] = {
    {"map", (PyCFunction)tables_map, METH_O,
     "map(genome) -> MapResult: one genome (a sequence of ints)."},
    {"map_many", (PyCFunction)tables_map_many, METH_O,
     "map_many(genomes) -> list[MapResult]: many genomes in one call."},
    {NULL, NULL, 0, NULL},
};

static PyTypeObject TablesType = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "muybridge.ge._cmapper.Tables",
    .tp_basicsize = sizeof(Tables),
    .tp_dealloc = (destructor)tables_dealloc,
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "Tables(productions, start, max_wraps, max_nodes, codon_lcm, result_type): one "
              "grammar compiled for mapping; immutable.",
    .tp_methods = tables_methods,
    .tp_new = tables_new,
};

static struct PyModuleDef cmapper_module = {
    PyModuleDef_HEAD_INIT,
    .m_name = "muybridge.ge._cmapper",
    .m_doc = "GE genotype-to-phenotype mapping in C (see muybridge.ge.mapper).",
    .m_size = -1,
};

PyMODINIT_FUNC PyInit__cmapper(void) {
    if (PyType_Ready(&TablesType) < 0) return NULL;
    PyObject *m = PyModule_Create(&cmapper_module);
    if (m == NULL) return NULL;
    Py_INCREF(&TablesType);
    if (PyModule_AddObject(m, "Tables", (PyObject *)&TablesType) < 0) {
        Py_DECREF(&TablesType);
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
