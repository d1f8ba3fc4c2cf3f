"""Parameter studies: many crashes of one network through the library's batch runs (mrc_batch_*).

``sweep(model, grid=..., outputs=...)`` runs every combination of a grid, a list of rows, or
random / Latin-hypercube samples of named parameters, and returns one table row per case: the
parameter values as given, the requested outputs and the row's ``status`` (0, or the library's
status code for a case that failed; its outputs are then NaN). The table is a numpy structured
array when numpy is there, a list of dicts otherwise, and a pandas DataFrame with
``table="pandas"``.

Parameter names (``<node>`` and ``<elem>`` are ids, or for a paper model the role names
``occupant``, ``front``, ``barrier``, ``series`` and ``mra``):

    speed            impact speed, m/s: initial velocity of every mass node
    speed_kmh        the same in km/h
    voltage          constant commanded voltage of every MRA element, V
    size             damper size factor: c0a, c0b, alpha_a, alpha_b of every MRA element times
                     the factor (relative to the network's values)
    voltage:<elem>, size:<elem>       the same for one MRA element
    mass:<node>, x0:<node>, v0:<node> a node's mass (kg), initial position (m) or velocity (m/s)
    coef:<elem>, d0:<elem>            a spring's k (N/m) or a dashpot's c (N s/m); a spring's d0 (m)
    mra:<elem>:<param>                an MRA parameter by its library name (c0a, alpha_b, n, ...)
    mra_state:<elem>:<y|z|u>          an MRA element's initial internal state

Output names:

    decel, crush, mra_force   (paper models) occupant peak |a| (m/s^2), front peak x (m), MRA peak |f| (N)
    peak:<kind>:<item>, peak_time:<kind>:<item>   any extremum, kind a Peak name ("node_max_x")
    ke0, residual_max, residual_end               the work-energy balance, J
    stat:<name>                                   an integrator statistic ("stat:steps")
    state:<index>                                 a component of the final flat state
    monitor:<k>, monitor_min:<k>                  maximum, minimum of value k of ``monitor``
    monitor_time:<k>, monitor_min_time:<k>        their times, s
    metric:<name>:<node>, metric_time:<name>:<node>   a severity metric of the node's pulse
                     (as ``mrcrash.severity.run_pulse``, ``Pulse.<name>``) and its time: asi, thiv (km/h),
                     phd (g), olc (g), hic15, hic36, delta_v (m/s), max_decel (g), crush (m),
                     rebound (m/s). A metric a case does not attain (THIV's 0.6 m, OLC's 65 mm)
                     is NaN and the case's status says why (Status.ERR_NOT_ATTAINED); its
                     other outputs are still there.

Execution: the table of library inputs is built once (vectorised with numpy), the rows are cut
into chunks, each one ctypes call of ``mrc_batch_run`` (ctypes releases the GIL for its duration)
reading its rows from that table and writing its outputs and statuses straight into the result
buffers, run by ``workers`` threads (default: every core), each thread with a network and a batch
of its own, built once. Chunks shrink towards the end of the table (guided scheduling), so the
threads finish together; the GIL is held only for a few calls per chunk. With ``client`` (a ``distributed.Client``) the
chunks go to the cluster's workers instead; each worker process loads the library and builds its
own network from the model name (or a picklable factory), so the results are those of the local
run bit for bit.
"""

import math
import os
import random
import threading
import uuid
from array import array
from concurrent.futures import ThreadPoolExecutor
from ctypes import POINTER, byref, c_double, c_int, c_size_t, c_void_p, cast

from . import _arrays
from ._core import MrcrashError, Peak, Stat, check, lib, text
from ._lib import BatchPtr
from .models import build_model
from .mra import PARAM_NAMES
from .sim import _monitor_callback, sim_options

_IN = dict(mass=0, x0=1, v0=2, speed=3, coef=4, d0=5, mra=6, voltage=7, mra_state=8)
_OUT = dict(peak=0, peak_time=1, monitor=2, monitor_time=3, work_energy=4, stat=5, state=6)
_MONITOR = dict(monitor=(_OUT["monitor"], 0), monitor_min=(_OUT["monitor"], 1),
                monitor_time=(_OUT["monitor_time"], 0), monitor_min_time=(_OUT["monitor_time"], 1))
_PD, _PI = POINTER(c_double), POINTER(c_int)
#: Severity metrics by their mrc_batch_metric key.
METRICS = ("asi", "thiv", "phd", "olc", "hic15", "hic36", "delta_v", "max_decel", "crush", "rebound")
_METRIC_OUT = dict(metric=7, metric_time=8)
_ENERGY = dict(ke0=0, residual_max=1, residual_end=2)
_SIZE_PARAMS = ("c0a", "c0b", "alpha_a", "alpha_b")
_ROLES = ("occupant", "front", "barrier", "series", "mra")
_ALIASES = dict(decel="peak:node_max_abs_a:occupant", crush="peak:node_max_x:front",
                mra_force="peak:elem_max_abs_f:mra")


# ---- names -> library columns ------------------------------------------------------------------
def _item(net, text_id, what):
    if text_id in _ROLES:
        ident = getattr(net, text_id, None)
        if ident is None:
            raise ValueError("%s: the network has no %r (role names need a paper model)"
                             % (what, text_id))
        return ident
    try:
        return int(text_id)
    except ValueError:
        raise ValueError("%s: %r is neither an id nor a role (%s)"
                         % (what, text_id, ", ".join(_ROLES))) from None


def _mra_elements(net):
    return [e for e in range(net.element_count) if net.element_kind(e) == 2]


def input_columns(net, name, position=0):
    """The library input columns of parameter ``name``: [(target, item, key, scale)], each set to
    value * scale (or value / 3.6 for speed_kmh, scale None). ValueError for an unknown name."""
    what = "parameter %r (column %d)" % (name, position)
    parts = name.split(":")
    head, args = parts[0], parts[1:]
    if head in ("speed", "speed_kmh") and not args:
        return [(_IN["speed"], 0, 0, 1.0 if head == "speed" else None)]
    if head in ("voltage", "size") and len(args) <= 1:
        elems = [_item(net, args[0], what)] if args else _mra_elements(net)
        if not elems:
            raise ValueError("%s: the network has no MRA element" % what)
        if head == "voltage":
            return [(_IN["voltage"], e, 0, 1.0) for e in elems]
        cols = []
        for e in elems:
            for p in _SIZE_PARAMS:
                key = PARAM_NAMES.index(p)
                base = c_double()
                check(lib.mrc_net_get_mra_param(net._h, e, key, byref(base)))
                cols.append((_IN["mra"], e, key, base.value))
        return cols
    if head in ("mass", "x0", "v0", "coef", "d0") and len(args) == 1:
        return [(_IN[head], _item(net, args[0], what), 0, 1.0)]
    if head == "mra" and len(args) == 2 and args[1] in PARAM_NAMES:
        return [(_IN["mra"], _item(net, args[0], what), PARAM_NAMES.index(args[1]), 1.0)]
    if head == "mra_state" and len(args) == 2 and args[1] in ("y", "z", "u"):
        return [(_IN["mra_state"], _item(net, args[0], what), "yzu".index(args[1]), 1.0)]
    raise ValueError("unknown %s; names are speed, speed_kmh, voltage[:<elem>], size[:<elem>], "
                     "mass:<node>, x0:<node>, v0:<node>, coef:<elem>, d0:<elem>, "
                     "mra:<elem>:<%s>, mra_state:<elem>:<y|z|u>" % (what, "|".join(PARAM_NAMES)))


def output_column(net, name, position=0):
    """The library output column (output, item, key) of output ``name``."""
    what = "output %r (column %d)" % (name, position)
    parts = _ALIASES.get(name, name).split(":")
    head, args = parts[0], parts[1:]
    if head in ("peak", "peak_time") and len(args) == 2:
        try:
            kind = Peak[args[0].upper()]
        except KeyError:
            raise ValueError("%s: unknown peak %r; peaks are %s" % (
                what, args[0], ", ".join(p.name.lower() for p in Peak))) from None
        return (_OUT[head], _item(net, args[1], what), int(kind))
    if head in _ENERGY and not args:
        return (_OUT["work_energy"], 0, _ENERGY[head])
    if head == "stat" and len(args) == 1 and args[0].upper() in Stat.__members__:
        return (_OUT["stat"], 0, int(Stat[args[0].upper()]))
    if head == "state" and len(args) == 1 and args[0].isdigit():
        return (_OUT["state"], int(args[0]), 0)
    if head in _MONITOR and len(args) == 1 and args[0].isdigit():
        return (_MONITOR[head][0], int(args[0]), _MONITOR[head][1])
    if head in _METRIC_OUT and len(args) == 2:
        if args[0] not in METRICS:
            raise ValueError("%s: unknown metric %r; metrics are %s"
                             % (what, args[0], ", ".join(METRICS)))
        return (_METRIC_OUT[head], _item(net, args[1], what), METRICS.index(args[0]))
    raise ValueError("unknown %s; outputs are decel, crush, mra_force, peak:<kind>:<item>, "
                     "peak_time:<kind>:<item>, ke0, residual_max, residual_end, stat:<name>, "
                     "state:<index>, monitor:<k>, monitor_min:<k>, monitor_time:<k>, "
                     "monitor_min_time:<k>, metric:<name>:<node>, metric_time:<name>:<node>"
                     % what)


# ---- flat numeric buffers (numpy arrays, or array.array without numpy) -------------------------
def _buffer(n, typecode="d"):
    """A zeroed flat buffer of n doubles ("d") or C ints ("i")."""
    np = _arrays.np
    if np is not None:
        return np.zeros(n, dtype=np.float64 if typecode == "d" else np.intc)
    return array(typecode, bytes(array(typecode).itemsize * n))


def _pointer(buf, offset, ptype):
    """A C pointer to element ``offset`` of a flat buffer (kept alive by the caller)."""
    np = _arrays.np
    if np is not None and isinstance(buf, np.ndarray):
        base, size = buf.ctypes.data, buf.itemsize
    else:
        base, size = buf.buffer_info()[0], buf.itemsize
    return cast(c_void_p(base + offset * size), ptype)


# ---- one worker's network and batch ----------------------------------------------------------
class _Runner:
    """A network and a batch over it for one spec, used by one thread at a time."""

    def __init__(self, spec):
        factory = spec["factory"]
        self.net = factory() if factory is not None else build_model(spec["model"],
                                                                     **spec["model_options"])
        self.inputs = []
        for j, name in enumerate(spec["params"]):
            self.inputs.append(input_columns(self.net, name, j))
        outs = [output_column(self.net, name, j) for j, name in enumerate(spec["outputs"])]
        peaks = sorted({Peak(key) for (what, _, key) in outs if what in (0, 1)})
        o = sim_options(peaks=peaks, **spec["sim"])
        self.callback = None
        if spec["monitor"] is not None:
            net = self.net
            self.callback = _monitor_callback(spec["monitor"], spec["n_monitors"],
                                              (net.state_size, net.node_count, net.element_count),
                                              net._guard)
            o.n_monitors = spec["n_monitors"]
            o.monitor = self.callback
        self.batch = BatchPtr()
        code = lib.mrc_batch_create(self.net._h, byref(o), byref(self.batch))
        check(code, text(lib.mrc_net_errmsg(self.net._h)))
        for cols in self.inputs:
            for (target, item, key, _) in cols:
                self._check(lib.mrc_batch_add_input(self.batch, target, item, key, None))
        for (what, item, key) in outs:
            self._check(lib.mrc_batch_add_output(self.batch, what, item, key, None))
        self.n_in = sum(len(c) for c in self.inputs)
        self.n_out = len(outs)

    def __del__(self):
        try:
            self.close()
        except Exception:  # noqa: BLE001 - at interpreter exit the library may be gone
            pass

    def _check(self, code):
        if code < 0:
            raise MrcrashError(code, text(lib.mrc_batch_errmsg(self.batch)))

    def close(self):
        if getattr(self, "batch", None):
            lib.mrc_batch_free(self.batch)
            self.batch = BatchPtr()
        if getattr(self, "net", None) is not None:
            self.net.close()

    def expand(self, values):
        """The library's input matrix (flat, row-major) of a table of user values (an n x p numpy
        array, or a list of rows): each column set to value * scale (speed_kmh: value / 3.6)."""
        np = _arrays.np
        if np is not None:
            n = values.shape[0]
            flat = np.empty((n, self.n_in))
            c = 0
            for j, cols in enumerate(self.inputs):
                for (_, _, _, scale) in cols:
                    flat[:, c] = values[:, j] / 3.6 if scale is None else values[:, j] * scale
                    c += 1
            return flat.reshape(-1)
        scales = [(j, scale) for j, cols in enumerate(self.inputs) for (_, _, _, scale) in cols]
        return array("d", (row[j] / 3.6 if scale is None else row[j] * scale
                           for row in values for (j, scale) in scales))

    def run(self, inp, out, status, lo, hi):
        """Rows lo..hi-1 of the flat input matrix ``inp`` into the same rows of the flat output
        matrix ``out`` and of ``status``: one mrc_batch_run (the GIL released meanwhile)."""
        n = hi - lo
        if n <= 0:
            return
        p_in = _pointer(inp, lo * self.n_in, _PD) if self.n_in else None
        p_out = _pointer(out, lo * self.n_out, _PD) if self.n_out else None
        failed = c_size_t()
        code = self.net._run_c(lib.mrc_batch_run, self.batch, n, p_in, self.n_in, p_out,
                               self.n_out, _pointer(status, lo, _PI), byref(failed))
        self.net._guard.raise_pending(code, text(lib.mrc_batch_errmsg(self.batch)))
        self._check(code)


_local = threading.local()


def _runner(spec, key):
    """This thread's runner of a spec (built at its first chunk; the runner of an earlier sweep
    is closed then, so a long-lived worker keeps one)."""
    cache = getattr(_local, "runners", None)
    if cache is None:
        cache = _local.runners = {}
    if key not in cache:
        for old in list(cache):
            cache.pop(old).close()
        cache[key] = _Runner(spec)
    return cache[key]


def _run_slice(spec, key, inp, out, status, lo, hi):
    """Rows lo..hi-1 of the shared buffers, in a thread of the local pool."""
    _runner(spec, key).run(inp, out, status, lo, hi)


def _run_rows(spec, key, inp, n):
    """A chunk of n rows (its own input matrix) on a Dask worker: (outputs, statuses)."""
    r = _runner(spec, key)
    out, status = _buffer(n * r.n_out), _buffer(n, "i")
    r.run(inp, out, status, 0, n)
    return out, status


def _drop_runners(key):
    cache = getattr(_local, "runners", {})
    r = cache.pop(key, None)
    if r is not None:
        r.close()


def _chunks(n, workers, chunk, smallest):
    """(lo, hi) row ranges: of ``chunk`` rows when given; else guided, each a quarter of the rows
    left per worker (at most 4096, at least ``smallest``), so that the last ones are short and
    the workers finish together whatever the cost of each row."""
    if chunk is not None:
        size = max(1, int(chunk))
        return [(lo, min(n, lo + size)) for lo in range(0, n, size)]
    if workers <= 1:
        return [(0, n)] if n else []
    out, lo = [], 0
    while lo < n:
        size = min(4096, max(smallest, -(-(n - lo) // (4 * workers))))
        out.append((lo, min(n, lo + size)))
        lo += size
    return out


# ---- the table of cases -----------------------------------------------------------------------
def _grid_rows(grid):
    names = list(grid)
    axes = []
    for name in names:
        values = [float(v) for v in grid[name]]
        if not values:
            raise ValueError("grid parameter %r has no values" % name)
        axes.append(values)
    np = _arrays.np
    if np is not None and names:
        mesh = np.meshgrid(*[np.array(a) for a in axes], indexing="ij")  # last name fastest
        return names, np.stack([m.reshape(-1) for m in mesh], axis=1)
    rows = [[]]
    for values in axes:
        rows = [r + [v] for r in rows for v in values]
    return names, rows


def _sample_rows(bounds, n, design, seed):
    names = list(bounds)
    rng = random.Random(seed)
    cols = []
    for j, name in enumerate(names):
        lo, hi = (float(b) for b in bounds[name])
        if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
            raise ValueError("bounds of %r (column %d): (%r, %r) must be finite with lo <= hi"
                             % (name, j, lo, hi))
        if design == "lhs":
            strata = list(range(n))
            rng.shuffle(strata)
            u = [(s + rng.random()) / n for s in strata]
        elif design == "random":
            u = [rng.random() for _ in range(n)]
        else:
            raise ValueError("design %r: 'lhs' (Latin hypercube) or 'random'" % (design,))
        cols.append([lo + x * (hi - lo) for x in u])
    return names, [list(r) for r in zip(*cols)]


def _list_rows(rows, params):
    if rows and isinstance(rows[0], dict):
        names = list(params) if params is not None else list(rows[0])
        out = []
        for i, r in enumerate(rows):
            missing = [n for n in names if n not in r]
            if missing or len(r) != len(names):
                raise ValueError("row %d has parameters %s, expected %s"
                                 % (i, sorted(r), names))
            out.append([float(r[n]) for n in names])
        return names, out
    if params is None:
        raise ValueError("rows given as sequences need params=[names]")
    names = list(params)
    out = []
    for i, r in enumerate(rows):
        r = [float(v) for v in r]
        if len(r) != len(names):
            raise ValueError("row %d has %d values, expected %d (%s)"
                             % (i, len(r), len(names), ", ".join(names)))
        out.append(r)
    return names, out


def _as_values(names, rows):
    """The table of user values: an n x p float64 array with numpy, the list of rows without."""
    np = _arrays.np
    if np is None:
        return rows
    if isinstance(rows, np.ndarray):
        return rows
    return np.array(rows, dtype=np.float64).reshape(len(rows), len(names))


def _check_values(names, values):
    np = _arrays.np
    if np is not None:
        bad = np.argwhere(~np.isfinite(values))
        if len(bad):
            i, j = (int(k) for k in bad[0])
            raise ValueError("row %d, column %d (%s): %r is not finite"
                             % (i, j, names[j], float(values[i, j])))
        return
    for i, r in enumerate(values):
        for j, v in enumerate(r):
            if not math.isfinite(v):
                raise ValueError("row %d, column %d (%s): %r is not finite" % (i, j, names[j], v))


def _table(names, outputs, values, out, status, table):
    fields = list(names) + list(outputs)
    nout = len(outputs)
    np = _arrays.np
    if table == "auto":
        table = "numpy" if np is not None else "dicts"
    if table == "dicts":
        rows = values.tolist() if np is not None else values
        outs = out.tolist() if np is not None else list(out)
        return [dict(zip(fields, list(r) + outs[i * nout:(i + 1) * nout]), status=int(status[i]))
                for i, r in enumerate(rows)]
    if table not in ("numpy", "pandas"):
        raise ValueError("table %r: 'auto', 'numpy', 'dicts' or 'pandas'" % (table,))
    if np is None:
        raise ImportError("table=%r needs numpy" % table)
    if len(set(fields)) != len(fields) or "status" in fields:
        raise ValueError("parameter and output names must be distinct and not 'status'")
    n = len(status)
    arr = np.zeros(n, dtype=[(f, "f8") for f in fields] + [("status", "i4")])
    outs = out.reshape(n, nout)
    for j, f in enumerate(names):
        arr[f] = values[:, j]
    for j, f in enumerate(outputs):
        arr[f] = outs[:, j]
    arr["status"] = status
    if table == "pandas":
        try:
            import pandas
        except ImportError:
            raise ImportError("table='pandas' needs pandas installed") from None
        return pandas.DataFrame(arr)
    return arr


def _monitor_count(spec, monitor, n_monitors):
    """n_monitors of a sweep's monitor: as given, or counted by one call at the initial state of
    the model's network."""
    if monitor is None:
        if n_monitors:
            raise ValueError("n_monitors = %r without a monitor" % (n_monitors,))
        return 0
    if n_monitors is None:
        factory = spec["factory"]
        net = factory() if factory is not None else build_model(spec["model"],
                                                                **spec["model_options"])
        try:
            y0 = net.initial_state()
            n_monitors = len(monitor(0.0, y0, *net.eval(0.0, y0)))
        finally:
            net.close()
    if int(n_monitors) < 1:
        raise ValueError("a monitor needs n_monitors >= 1 (the number of values it returns)")
    return int(n_monitors)


def sweep(model, grid=None, rows=None, samples=None, *, params=None, bounds=None, design="lhs",
          seed=0, outputs=("decel", "crush"), model_options=None, t_end=0.3, method=None,
          rtol=1e-6, atol=None, formulation="hysteresis", monitor=None, n_monitors=None,
          workers=None, chunk=None, client=None, table="auto"):
    """Runs a study of crashes and returns its table (see the module's documentation).

    ``model`` is a paper model's name or id (built with ``model_options``), or a callable that
    returns a finalised Network (picklable for a Dask ``client``). Exactly one of ``grid`` (a dict
    name -> values: every combination, the last name varying fastest), ``rows`` (dicts, or
    sequences with ``params``) and ``samples`` (a number of cases drawn in ``bounds``, a dict
    name -> (lo, hi), by ``design`` "lhs" or "random" with ``seed``). Runs for ``t_end`` s with
    ``method``, ``rtol``, ``atol`` and ``formulation`` (default the hysteresis formulation), no
    series stored. ``monitor`` (as in ``run``: ``(t, y, x, v, a, d, ddot, f) -> n_monitors
    values``, picklable for a ``client``) gives the ``monitor:<k>`` outputs; being Python, it
    holds the GIL whenever the library calls it, so threads then mostly take turns.
    ``workers`` threads (default: every core) run chunks of ``chunk`` rows (default: guided,
    shrinking towards the end); with ``client`` (distributed.Client) the chunks run on the
    cluster. Unknown names, rows of the wrong width and non-finite values raise ValueError naming
    the row and column; a case the library refuses or cannot run has its status and NaN outputs.
    """
    given = [x is not None for x in (grid, rows, samples)]
    if sum(given) != 1:
        raise ValueError("give exactly one of grid, rows and samples")
    if grid is not None:
        names, table_rows = _grid_rows(grid)
    elif rows is not None:
        names, table_rows = _list_rows(list(rows), params)
    else:
        if bounds is None:
            raise ValueError("samples need bounds={name: (lo, hi)}")
        names, table_rows = _sample_rows(bounds, int(samples), design, seed)
    values = _as_values(names, table_rows)
    _check_values(names, values)
    outputs = list(outputs)
    spec = dict(model=model if not callable(model) else None,
                factory=model if callable(model) else None,
                model_options=dict(model_options or {}), params=names, outputs=outputs,
                sim=dict(t_end=t_end, sample_dt=0.0, method=method, rtol=rtol, atol=atol,
                         formulation=formulation), monitor=monitor)
    spec["n_monitors"] = _monitor_count(spec, monitor, n_monitors)
    # names are resolved here once, so that a bad one fails before any work is sent out; the
    # probe also turns the user's values into the library's input matrix, once for all chunks
    probe = _Runner(spec)
    try:
        inp = probe.expand(values)
        n_in, n_out = probe.n_in, probe.n_out
    finally:
        probe.close()
    n = len(values)
    if client is not None and workers is None:
        workers = sum(client.nthreads().values())
    if workers is None:
        workers = os.cpu_count() or 1
    workers = max(1, int(workers))
    # a Dask task costs milliseconds to send, a thread's chunk microseconds
    pieces = _chunks(n, workers, chunk, 256 if client is not None else 32)
    out, status = _buffer(n * n_out), _buffer(n, "i")
    key = uuid.uuid4().hex  # names this sweep's runners in every thread and worker
    if client is not None:
        futures = client.map(_run_rows, [spec] * len(pieces), [key] * len(pieces),
                             [inp[lo * n_in:hi * n_in] for lo, hi in pieces],
                             [hi - lo for lo, hi in pieces], pure=False)
        for (lo, hi), (o, st) in zip(pieces, client.gather(futures)):
            out[lo * n_out:hi * n_out] = o
            status[lo:hi] = st
    elif workers <= 1 or len(pieces) <= 1:
        try:
            for lo, hi in pieces:
                _run_slice(spec, key, inp, out, status, lo, hi)
        finally:
            _drop_runners(key)
    else:
        with ThreadPoolExecutor(max_workers=workers) as pool:
            try:
                list(pool.map(lambda p: _run_slice(spec, key, inp, out, status, p[0], p[1]),
                              pieces))
            finally:
                list(pool.map(lambda _: _drop_runners(key), range(workers)))
    return _table(names, outputs, values, out, status, table)
