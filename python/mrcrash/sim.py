"""Crash runs and their results.

``run(net, t_end=..., sample_dt=..., method=..., rtol=..., atol=...)`` integrates a finalised
network from its initial state and returns a ``Result`` owning one ``mrc_result`` handle. Series
(time; per node x, v, a; per element d, ddot, force, energy; MRA internals) come back as numpy
arrays when numpy is importable and ``array('d')`` otherwise. Peaks are located by the library on
the integrator's continuous extension, not read off the samples; each is a ``PeakValue`` (value,
time). Options left as None keep the library's defaults (``mrc_sim_options_init``).
"""

import collections
from ctypes import byref, c_double, c_int, c_int64, c_size_t, sizeof

from . import _arrays
from ._core import Handle, Method, Peak, Series, Stat, check, enum_value, lib
from ._lib import ResultPtr, SimOptions

#: An extremum and the time (s) it happens.
PeakValue = collections.namedtuple("PeakValue", "value time")

_ODE_FIELDS = ("rtol", "atol", "h", "hmin", "hmax", "max_steps")


def sim_options(t_end=None, sample_dt=None, method=None, rtol=None, atol=None, h=None, hmin=None,
                hmax=None, max_steps=None, peaks=None):
    """A filled ``mrc_sim_options`` struct: library defaults, overridden by non-None arguments.
    ``peaks`` is an iterable of Peak members or names (the extrema to locate; default all)."""
    o = SimOptions()
    check(lib.mrc_sim_options_init(byref(o), sizeof(o)))
    if peaks is not None:
        mask = 0
        for p in peaks:
            mask |= 1 << int(enum_value(Peak, p, "peak"))
        o.peaks = mask
    if t_end is not None:
        o.t_end = t_end
    if sample_dt is not None:
        o.sample_dt = sample_dt
    if method is not None:
        o.ode.method = enum_value(Method, method, "integration method")
    given = dict(rtol=rtol, atol=atol, h=h, hmin=hmin, hmax=hmax, max_steps=max_steps)
    for name in _ODE_FIELDS:
        if given[name] is not None:
            setattr(o.ode, name, given[name])
    return o


def run(net, t_end=None, sample_dt=None, method=None, rtol=None, atol=None, h=None, hmin=None,
        hmax=None, max_steps=None, peaks=None):
    """Integrates a finalised Network from its initial state to ``t_end`` (s, default 1).

    ``sample_dt`` (s, default 1e-3; 0 stores no series, only peaks) spaces the stored samples;
    ``method`` is "rk45" (default), "rk45_hyst" (crash runs with MRAs: the Bouc-Wen variable in
    closed form, far fewer steps) or "rk4" (then ``h``, the fixed step, is required); ``rtol``,
    ``atol``, ``h``, ``hmin``, ``hmax`` and ``max_steps`` are the integrator's options
    (``mrc_ode_options``); ``peaks`` limits the extrema located (e.g. ``["node_max_x"]``). Errors raise MrcrashError with the network's message (what and when);
    an exception in a Python voltage controller raises CallbackError chained to it.
    """
    o = sim_options(t_end, sample_dt, method, rtol, atol, h, hmin, hmax, max_steps, peaks)
    out = ResultPtr()
    net._guard.error = None
    code = net._run_c(lib.mrc_sim_run, net._h, byref(o), byref(out))  # close() refused meanwhile
    if code < 0:
        if out:  # the contract says NULL on failure; never leak if it is not
            lib.mrc_result_free(out)
        net._call(code)
    return Result(out)


class Result(Handle):
    """Samples, peaks and statistics of one run (SI units)."""

    _kind = "result"
    _free_fn = "mrc_result_free"
    _errmsg_fn = None  # results keep no message: failures carry the code's text

    def __init__(self, ptr):
        super().__init__(ptr)
        n = c_size_t()
        self._check(lib.mrc_result_state_size(self._h, byref(n)))
        self._state_size = n.value

    # ---- sizes and statistics ------------------------------------------------------------------
    @property
    def sample_count(self):
        """Number of stored samples (0 when the run stored no series)."""
        n = c_size_t()
        self._check(lib.mrc_result_sample_count(self._h, byref(n)))
        return n.value

    def __len__(self):
        return self.sample_count

    @property
    def node_count(self):
        """Nodes of the network that was run."""
        n = c_int()
        self._check(lib.mrc_result_node_count(self._h, byref(n)))
        return n.value

    @property
    def element_count(self):
        """Elements of the network that was run."""
        n = c_int()
        self._check(lib.mrc_result_element_count(self._h, byref(n)))
        return n.value

    def stat(self, key):
        """One integrator statistic of the run (Stat member, name or key)."""
        value = c_int64()
        self._check(lib.mrc_result_stat(self._h, enum_value(Stat, key, "statistic"), byref(value)))
        return value.value

    @property
    def stats(self):
        """Integrator statistics {"steps", "accepted", "rejected", "rhs_calls", "jacobians",
        "lu"}."""
        return {s.name.lower(): self.stat(s) for s in Stat}

    # ---- series --------------------------------------------------------------------------------
    def series(self, kind, item=0):
        """A stored series (Series member, name or key) of a node or element (item)."""
        n = self.sample_count
        out, ptr = _arrays.new(n)
        kind = enum_value(Series, kind, "series")
        self._check(lib.mrc_result_series(self._h, kind, item, ptr, n))
        return out

    @property
    def time(self):
        """Sample times (s)."""
        return self.series(Series.TIME)

    def x(self, node):
        """Position of a node (m)."""
        return self.series(Series.NODE_X, node)

    def v(self, node):
        """Velocity of a node (m/s)."""
        return self.series(Series.NODE_V, node)

    def a(self, node):
        """Acceleration of a mass node (m/s^2; 0 for fixed and massless nodes)."""
        return self.series(Series.NODE_A, node)

    def d(self, elem):
        """Compression of an element (m)."""
        return self.series(Series.ELEM_D, elem)

    def ddot(self, elem):
        """Compression rate of an element (m/s)."""
        return self.series(Series.ELEM_DDOT, elem)

    def force(self, elem):
        """Force of an element, total over its devices (N, positive in compression)."""
        return self.series(Series.ELEM_FORCE, elem)

    def energy(self, elem):
        """Absorbed energy of an element, the running integral of f*ddot (J, total)."""
        return self.series(Series.ELEM_ENERGY, elem)

    def mra_state(self, elem):
        """(y, z, u) series of an MRA element: m, m, V."""
        return tuple(self.series(s, elem) for s in (Series.MRA_Y, Series.MRA_Z, Series.MRA_U))

    def voltage(self, elem):
        """Commanded voltage of an MRA element (V)."""
        return self.series(Series.MRA_VOLTAGE, elem)

    # ---- peaks ---------------------------------------------------------------------------------
    def peak(self, kind, item):
        """An extremum (Peak member, name or key) of a node or element as PeakValue(value, time)."""
        value, time = c_double(), c_double()
        kind = enum_value(Peak, kind, "peak")
        self._check(lib.mrc_result_peak(self._h, kind, item, byref(value), byref(time)))
        return PeakValue(value.value, time.value)

    def max_x(self, node):
        """Largest position of a node: the crush of a vehicle node (m)."""
        return self.peak(Peak.NODE_MAX_X, node)

    def max_abs_a(self, node):
        """Largest |a| of a mass node: its peak deceleration (m/s^2)."""
        return self.peak(Peak.NODE_MAX_ABS_A, node)

    def max_abs_v(self, node):
        """Largest |v| of a node (m/s)."""
        return self.peak(Peak.NODE_MAX_ABS_V, node)

    def max_abs_force(self, elem):
        """Largest |f| of an element, total over its devices (N)."""
        return self.peak(Peak.ELEM_MAX_ABS_F, elem)

    def max_stroke(self, elem):
        """Largest |d| of an element, its stroke (m)."""
        return self.peak(Peak.ELEM_MAX_ABS_D, elem)

    def max_energy(self, elem):
        """Largest running absorbed energy of an element (J, total)."""
        return self.peak(Peak.ELEM_MAX_ENERGY, elem)

    def max_fd(self, elem):
        """Largest f*d of an element (J, total)."""
        return self.peak(Peak.ELEM_MAX_FD, elem)

    def final_state(self):
        """The flat state at t_end (array of the network's state size)."""
        out, ptr = _arrays.new(self._state_size)
        self._check(lib.mrc_result_final_state(self._h, ptr, self._state_size))
        return out

    def __repr__(self):
        if self.closed:
            return "<Result (closed)>"
        return "<Result %d samples, %d nodes, %d elements>" % (
            self.sample_count, self.node_count, self.element_count)

