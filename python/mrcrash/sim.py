"""Crash runs and their results.

``run(net, t_end=..., sample_dt=..., method=..., rtol=..., atol=...)`` integrates a finalised
network from its initial state and returns a ``Result`` owning one ``mrc_result`` handle. Series
(time; per node x, v, a; per element d, ddot, force, energy; MRA internals) come back as numpy
arrays when numpy is importable and ``array('d')`` otherwise. Peaks are located by the library on
the integrator's continuous extension, not read off the samples; each is a ``PeakValue`` (value,
time). A user ``monitor`` adds values whose extrema and zero crossings are located the same way.
Options left as None keep the library's defaults (``mrc_sim_options_init``).
"""

import collections
from ctypes import byref, c_double, c_int, c_int64, c_size_t, sizeof

from . import _arrays
from ._core import (ElementEvent, Formulation, Handle, Method, MonitorExtremum, Peak, Series, Stat, check,
                    enum_value, lib)
from ._lib import MONITOR_FN, ResultPtr, SimOptions

#: An extremum and the time (s) it happens.
PeakValue = collections.namedtuple("PeakValue", "value time")
#: The zero crossings of a monitor value: times (s) and directions (+1 rising, -1 falling).
Crossings = collections.namedtuple("Crossings", "times directions")
#: The mode switches of a contact or crush element: times (s), kinds (ElementEvent) and the
#: compression rate at each (m/s; minus the separation velocity at an opening).
ElementEvents = collections.namedtuple("ElementEvents", "times kinds rates")
#: The work-energy balance of a run (J): KE(0), max |residual| over the step ends, residual at the end.
WorkEnergy = collections.namedtuple("WorkEnergy", "ke0 residual_max residual_end")

_ODE_FIELDS = ("rtol", "atol", "h", "hmin", "hmax", "max_steps")


def _monitor_callback(fn, n, sizes, guard):
    """A C monitor calling ``fn(t, y, x, v, a, d, ddot, f)`` -> n values; exceptions are trapped
    by ``guard`` (the run stops with MRC_ERR_CALLBACK and the exception is raised after it)."""
    from_pointer = _arrays.from_pointer
    n_state, nn, ne = sizes

    def callback(t, y, x, v, a, d, ddot, f, g, user):
        try:
            values = fn(t, from_pointer(y, n_state), from_pointer(x, nn), from_pointer(v, nn),
                        from_pointer(a, nn), from_pointer(d, ne), from_pointer(ddot, ne),
                        from_pointer(f, ne))
            values = [float(value) for value in values]
            if len(values) != n:
                raise ValueError("the monitor returned %d values, expected n_monitors = %d"
                                 % (len(values), n))
            for k, value in enumerate(values):
                g[k] = value
            return 0
        except BaseException as exc:  # noqa: B902 - nothing may unwind through the C frames
            return guard.trap(exc)

    return MONITOR_FN(callback)


def sim_options(t_end=None, sample_dt=None, method=None, rtol=None, atol=None, h=None, hmin=None,
                hmax=None, max_steps=None, peaks=None, formulation=None):
    """A filled ``mrc_sim_options`` struct: library defaults, overridden by non-None arguments.
    ``peaks`` is an iterable of Peak members or names (the extrema to locate; default all);
    ``formulation`` a Formulation member or name ("plain", "hysteresis")."""
    o = SimOptions()
    check(lib.mrc_sim_options_init(byref(o), sizeof(o)))
    if formulation is not None:
        o.formulation = enum_value(Formulation, formulation, "formulation")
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
        hmax=None, max_steps=None, peaks=None, formulation=None, monitor=None, n_monitors=None):
    """Integrates a finalised Network from its initial state to ``t_end`` (s, default 1).

    ``sample_dt`` (s, default 1e-3; 0 stores no series, only peaks) spaces the stored samples;
    ``method`` is "rk45" (default), "rodas" or "rk4" (then ``h``, the fixed step, is required),
    and "rk45_hyst" the compatible name of RK45 with ``formulation="hysteresis"``;
    ``formulation`` is "plain" (default) or "hysteresis" (crash runs with MRAs: the Bouc-Wen
    variable in closed form, far fewer steps; with any method); ``rtol``, ``atol``, ``h``,
    ``hmin``, ``hmax`` and ``max_steps`` are the integrator's options (``mrc_ode_options``);
    ``peaks`` limits the extrema located (e.g. ``["node_max_x"]``).

    ``monitor`` is a callable ``(t, y, x, v, a, d, ddot, f) -> n_monitors values`` of the time,
    the flat state, the nodes' positions, velocities and accelerations and the elements'
    compressions, rates and forces; the run locates each value's maximum, minimum and zero
    crossings on the dense output (``Result.monitor``, ``Result.crossings``). ``n_monitors`` is
    the number of values; left as None, the monitor is called once at the initial state (with
    ``Network.eval``'s outputs) to count them. While the monitor runs inside the run the network
    is busy (calls on it raise).

    Errors raise MrcrashError with the network's message (what and when); an exception in a
    Python voltage controller or monitor raises CallbackError chained to it.
    """
    o = sim_options(t_end, sample_dt, method, rtol, atol, h, hmin, hmax, max_steps, peaks,
                    formulation)
    callback = None
    if monitor is not None:
        if n_monitors is None:
            # one call at the initial state tells how many values the monitor returns
            y0 = net.initial_state()
            n_monitors = len(monitor(0.0, y0, *net.eval(0.0, y0)))
        if int(n_monitors) < 1:
            raise ValueError("a monitor needs n_monitors >= 1 (the number of values it returns)")
        n = int(n_monitors)
        callback = _monitor_callback(monitor, n, (net.state_size, net.node_count,
                                                  net.element_count), net._guard)
        o.n_monitors = n
        o.monitor = callback
    elif n_monitors:
        raise ValueError("n_monitors = %r without a monitor" % (n_monitors,))
    out = ResultPtr()
    net._guard.error = None
    code = net._run_c(lib.mrc_sim_run, net._h, byref(o), byref(out))  # close() refused meanwhile
    del callback  # C no longer calls it: the run is over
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

    # ---- user monitors ---------------------------------------------------------------------------
    @property
    def monitor_count(self):
        """Number of user monitor values of the run (0 without a monitor)."""
        n = c_size_t()
        self._check(lib.mrc_result_monitor_count(self._h, byref(n)))
        return n.value

    def monitor(self, k, which="max"):
        """The maximum or minimum (``which``: "max", "min" or MonitorExtremum) of monitor value k
        as PeakValue(value, time)."""
        value, time = c_double(), c_double()
        which = enum_value(MonitorExtremum, which, "monitor extremum")
        self._check(lib.mrc_result_monitor(self._h, k, which, byref(value), byref(time)))
        return PeakValue(value.value, time.value)

    def crossings(self, k):
        """The zero crossings of monitor value k as Crossings(times, directions): times (s) in
        order, directions +1 rising and -1 falling (lists)."""
        count = c_size_t()
        self._check(lib.mrc_result_monitor_crossings(self._h, k, None, None, 0, byref(count)))
        n = count.value
        times, dirs = (c_double * max(n, 1))(), (c_int * max(n, 1))()
        self._check(lib.mrc_result_monitor_crossings(self._h, k, times, dirs, n, byref(count)))
        return Crossings(list(times[:n]), list(dirs[:n]))

    def element_events(self, elem):
        """The mode switches of element elem (contact or crush) as ElementEvents(times, kinds,
        rates), lists in time order; kinds are ElementEvent values."""
        count = c_size_t()
        self._check(lib.mrc_result_element_events(self._h, elem, None, None, None, 0, byref(count)))
        n = count.value
        times, kinds, rates = (c_double * max(n, 1))(), (c_int * max(n, 1))(), (c_double * max(n, 1))()
        self._check(lib.mrc_result_element_events(self._h, elem, times, kinds, rates, n, byref(count)))
        return ElementEvents(list(times[:n]), [ElementEvent(k) for k in kinds[:n]], list(rates[:n]))

    def crush_state(self, elem):
        """(largest compression (m), dissipated energy (J), stored energy (J)) series of a crush
        element."""
        return (self.series(Series.CRUSH_MAX, elem), self.series(Series.CRUSH_DISSIPATED, elem),
                self.series(Series.CRUSH_STORED, elem))

    # ---- energies ---------------------------------------------------------------------------------
    @property
    def kinetic_energy(self):
        """Total kinetic energy of the network at the samples (J)."""
        return self.series(Series.KINETIC_ENERGY)

    @property
    def work_energy(self):
        """WorkEnergy(ke0, residual_max, residual_end) in J: the residual
        KE(0) - KE(t) - sum of absorbed energies, checked at every accepted step end."""
        ke0, rmax, rend = c_double(), c_double(), c_double()
        self._check(lib.mrc_result_work_energy(self._h, byref(ke0), byref(rmax), byref(rend)))
        return WorkEnergy(ke0.value, rmax.value, rend.value)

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

