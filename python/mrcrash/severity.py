"""Crash severity metrics of a vehicle pulse and the SAE J211-1 channel filter.

``Pulse(t, a, v0)`` holds one pulse (times strictly increasing, acceleration along the direction
of travel in m/s^2, so negative while the vehicle slows; v0 > 0 the speed at t[0] in m/s), and its
methods compute the standard metrics on the samples' piecewise-linear interpolant, each with the
time(s) it is attained: ``asi()``, ``thiv()``, ``phd()``, ``olc()``, ``hic(window)``,
``delta_v()``, ``max_decel()``, ``crush()``, ``rebound()``. ``filter(cfc)`` passes every channel
through the CFC filter in place; ``channel(axis)`` reads one back. ``metrics(t, a, v0, cfc=None)``
gives all the table metrics at once, ``cfc_filter(t, x, cfc)`` filters an array,
``run_pulse(net, node, ...)`` runs a crash and returns (Pulse, Result) with the node's pulse taken
from the run itself (exact states joined by quintic Hermites, no sampling error), and
``result_pulse(result, node, v0)`` is the pulse of a node from a Result's stored samples. Units: ASI and HIC 1, THIV km/h,
PHD, OLC and max_decel g (9.81 m/s^2), delta_v and rebound m/s, crush m, times s. A condition
never met in the record (the head never travels 0.6 m, the vehicle still moving) raises
MrcrashError with code MRC_ERR_NOT_ATTAINED and the library's message; ``metrics`` gives None.
"""

import collections
from ctypes import byref, c_double, c_size_t

from . import _arrays
from ._core import Handle, MrcrashError, Status, check, lib
from ._lib import PulsePtr, ResultPtr
from .sim import Result, sim_options

#: A metric's value and the time it is attained (s): the instant, or the window's start.
Metric = collections.namedtuple("Metric", "value time")
#: The OLC and the two times of its construction (end of free flight, end of restraint).
Olc = collections.namedtuple("Olc", "value t1 t2")
#: HIC and its window [t1, t2].
Hic = collections.namedtuple("Hic", "value t1 t2")

#: g of every severity output, m/s^2.
G = 9.81
#: Axes of a pulse's channels (mrc_axis).
AXIS_X, AXIS_Y, AXIS_Z = 0, 1, 2
_AXES = {"x": AXIS_X, "y": AXIS_Y, "z": AXIS_Z}

#: (name, unit) of the metrics ``metrics`` returns, in the order of examples/severity --csv.
METRICS = (("asi", "1"), ("thiv", "km/h"), ("phd", "g"), ("olc", "g"), ("hic15", "1"),
           ("hic36", "1"), ("delta_v", "m/s"), ("max_decel", "g"))


def _axis(axis):
    if isinstance(axis, str):
        try:
            return _AXES[axis.lower()]
        except KeyError:
            raise ValueError("unknown axis %r; use 'x', 'y' or 'z'" % (axis,)) from None
    return int(axis)


class Pulse(Handle):
    """One pulse: longitudinal acceleration a(t) (m/s^2) at times t (s) of a vehicle moving at v0
    (m/s) at t[0]; optional lateral ``ay`` and vertical ``az`` channels (for the ASI)."""

    _kind = "pulse"
    _free_fn = "mrc_pulse_free"
    _errmsg_fn = "mrc_pulse_errmsg"

    def __init__(self, t=None, a=None, v0=None, ay=None, az=None):
        ptr = PulsePtr()
        check(lib.mrc_pulse_create(byref(ptr), None))
        super().__init__(ptr)
        self._n = 0
        if t is None:  # an empty pulse, for run_pulse
            return
        self.set(t, a, v0)
        if ay is not None:
            self.set_axis(AXIS_Y, ay)
        if az is not None:
            self.set_axis(AXIS_Z, az)

    def set(self, t, a, v0):
        """Replaces the pulse (lateral and vertical channels are cleared)."""
        tk, tp, n = _arrays.doubles(t, "t")
        ak, ap, _ = _arrays.doubles(a, "a", n)
        self._check(lib.mrc_pulse_set(self._h, tp, ap, n, float(v0)))
        self._n = n

    def __len__(self):
        return self._n

    @property
    def size(self):
        """Samples of the pulse (knots for a pulse recorded from a run)."""
        n = c_size_t()
        self._check(lib.mrc_pulse_size(self._h, byref(n)))
        return n.value

    def set_axis(self, axis, a):
        """A lateral ("y") or vertical ("z") channel at the pulse's times; None removes it."""
        if a is None:
            self._check(lib.mrc_pulse_set_axis(self._h, _axis(axis), None, 0))
            return
        ak, ap, n = _arrays.doubles(a, "a_" + str(axis))
        self._check(lib.mrc_pulse_set_axis(self._h, _axis(axis), ap, n))

    def channel(self, axis="x"):
        """A copy of one channel (m/s^2), as set or filtered."""
        out, ptr = _arrays.new(self._n)
        self._check(lib.mrc_pulse_channel(self._h, _axis(axis), ptr, self._n))
        return out

    def filter(self, cfc):
        """Filters every channel in place with the SAE J211-1 filter of class ``cfc`` (60, 180,
        600, 1000 or any value > 0); the sampling must be uniform and at least 10 cfc Hz."""
        self._check(lib.mrc_pulse_filter(self._h, float(cfc)))
        return self

    def _pair(self, fn, *args):
        v, t = c_double(), c_double()
        self._check(fn(self._h, *args, byref(v), byref(t)))
        return Metric(v.value, t.value)

    def asi(self):
        """Acceleration Severity Index (EN 1317-1), and the start of its 50 ms window."""
        return self._pair(lib.mrc_pulse_asi)

    def thiv(self):
        """Theoretical Head Impact Velocity (km/h, EN 1317-1), and the head impact time."""
        return self._pair(lib.mrc_pulse_thiv)

    def phd(self):
        """Post-impact Head Deceleration (g, EN 1317-1), and the start of its 10 ms window."""
        return self._pair(lib.mrc_pulse_phd)

    def olc(self):
        """Occupant Load Criterion (g, Euro NCAP) with the end of free flight t1 and of restraint t2."""
        v, t1, t2 = c_double(), c_double(), c_double()
        self._check(lib.mrc_pulse_olc(self._h, byref(v), byref(t1), byref(t2)))
        return Olc(v.value, t1.value, t2.value)

    def hic(self, window=0.015):
        """Head Injury Criterion over windows up to ``window`` s (0.015: HIC15, 0.036: HIC36)."""
        v, t1, t2 = c_double(), c_double(), c_double()
        self._check(lib.mrc_pulse_hic(self._h, float(window), byref(v), byref(t1), byref(t2)))
        return Hic(v.value, t1.value, t2.value)

    def delta_v(self):
        """Velocity change v0 - min v (m/s), and the time of the minimum."""
        return self._pair(lib.mrc_pulse_delta_v)

    def max_decel(self):
        """Maximum deceleration (g) and its time."""
        return self._pair(lib.mrc_pulse_max_decel)

    def crush(self):
        """Dynamic crush, the largest displacement (m), and the time the vehicle comes to rest."""
        return self._pair(lib.mrc_pulse_crush)

    def rebound(self):
        """Rebound speed max(0, -min v) (m/s) and the time of the minimum of v."""
        return self._pair(lib.mrc_pulse_rebound)

    def metrics(self):
        """{name: Metric or None} of METRICS; None where the condition is never met."""
        calls = {"asi": self.asi, "thiv": self.thiv, "phd": self.phd,
                 "olc": lambda: self.olc(), "hic15": lambda: self.hic(0.015),
                 "hic36": lambda: self.hic(0.036), "delta_v": self.delta_v,
                 "max_decel": self.max_decel}
        out = {}
        for name, _ in METRICS:
            try:
                r = calls[name]()
            except MrcrashError as exc:
                if exc.code not in (Status.ERR_NOT_ATTAINED, Status.ERR_RANGE):
                    raise
                out[name] = None
                continue
            # the time of a value: OLC's is t2, where the occupant meets the vehicle; HIC's the
            # window's start
            if name == "olc":
                r = Metric(r.value, r.t2)
            elif name.startswith("hic"):
                r = Metric(r.value, r.t1)
            out[name] = r
        return out


def metrics(t, a, v0, cfc=None):
    """All the METRICS of a pulse (optionally CFC-filtered first) as {name: Metric or None}."""
    with Pulse(t, a, v0) as p:
        if cfc is not None:
            p.filter(cfc)
        return p.metrics()


def cfc_filter(t, x, cfc):
    """x sampled uniformly at times t, filtered by the SAE J211-1 filter of class cfc."""
    tk, tp, n = _arrays.doubles(t, "t")
    xk, xp, _ = _arrays.doubles(x, "x", n)
    out, op = _arrays.new(n)
    check(lib.mrc_cfc_filter(tp, xp, n, float(cfc), op))
    return out


def run_pulse(net, node, t_end=None, sample_dt=None, method=None, rtol=None, atol=None,
              formulation=None):
    """Runs the crash of a finalised Network and returns (Pulse, Result): the pulse of mass node
    ``node`` taken from the run itself (the node's exact states wherever the run evaluates the
    network, joined by quintic Hermites: no sampling error), v0 its initial velocity. Options as
    for ``mrcrash.run``; store samples (``sample_dt=1e-4``) for HIC's windows to end at 10 kHz
    points, every other metric is located on the continuous pulse."""
    o = sim_options(t_end=t_end, sample_dt=sample_dt, method=method, rtol=rtol, atol=atol,
                    formulation=formulation)
    p = Pulse()
    out = ResultPtr()
    p._check(lib.mrc_pulse_run(p._h, net._h, byref(o), int(node), byref(out)))
    res = Result(out)
    p._n = p.size
    return p, res


def result_pulse(result, node, v0, end=None):
    """The pulse of a node of a crash run's Result, from its stored samples up to time ``end``
    (s, default: all of them); v0 is the node's initial speed (m/s)."""
    t = result.time
    a = result.a(node)
    if end is not None:
        keep = sum(1 for x in t if x <= end)
        t, a = t[:keep], a[:keep]
    return Pulse(t, a, v0)
