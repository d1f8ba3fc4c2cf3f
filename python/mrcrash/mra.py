"""The MRA device: Spencer's modified Bouc-Wen magneto-rheological absorber (the paper's eqs 1-7).

``MRA`` wraps one ``mrc_mra`` handle. Its fourteen parameters are attributes named as the library
names them (``c0a``, ``alpha_b``, ``gamma``, ...; SI units, defaults the paper's Table 2) and can be
given as keyword arguments. Two ways of using a device are offered, as in the C API: model
exchange, where a host solver integrates the internal state (y, z, u) and asks for the affine force
coefficients, the force or the state derivatives at a stroke d (m) and stroke rate ddot (m/s); and
co-simulation, where the device keeps its own time and state and ``advance`` moves it across a host
step, integrating the stiff Bouc-Wen law inside with error control.
"""

from ctypes import byref, c_double, c_int, c_int64

from . import _arrays
from ._core import Handle, Interp, Stat, check, enum_value, lib, text
from ._lib import MraPtr


def _param_names():
    names = []
    key = 0
    while True:
        name = text(lib.mrc_mra_param_name(key))
        if name is None:
            return tuple(names)
        names.append(name)
        key += 1


#: Parameter names in key order, as the library names them.
PARAM_NAMES = _param_names()
_KEY_OF = {name: key for key, name in enumerate(PARAM_NAMES)}


def param_key(param):
    """The integer key of a parameter given by name or key (unknown ints go to the library)."""
    if isinstance(param, str):
        try:
            return _KEY_OF[param]
        except KeyError:
            raise ValueError("unknown MRA parameter %r; one of %s"
                             % (param, ", ".join(PARAM_NAMES))) from None
    return int(param)


def param_default(param):
    """Table 2 value of a parameter (SI units)."""
    value = c_double()
    check(lib.mrc_mra_param_default(param_key(param), byref(value)))
    return value.value


def param_bounds(param):
    """Closed physical range (lo, hi) of a parameter; see mrc_mra_param_bounds for eta and x0."""
    lo, hi = c_double(), c_double()
    check(lib.mrc_mra_param_bounds(param_key(param), byref(lo), byref(hi)))
    return lo.value, hi.value


def _state_arg(state):
    """(keep-alive, pointer) of an optional (y, z, u) state; None means the device's own."""
    if state is None:
        return None, None
    keep, ptr, _ = _arrays.doubles(state, "state (y, z, u)", 3)
    return keep, ptr


class MRA(Handle):
    """One magneto-rheological absorber.

    ``MRA(voltage=2.25, x0=0.0, c0a=2100.0)`` creates a device with Table 2 parameters, overridden
    by the keyword arguments, and the given commanded voltage (V, default 0). Its state is reset:
    y = 0, z = 0, u = the commanded voltage at creation (u stays a state: set ``state`` to change
    it).
    Parameter values outside their physical range raise MrcrashError (MRC_ERR_VALUE) and leave
    the device unchanged.
    """

    _kind = "MRA device"
    _free_fn = "mrc_mra_free"
    _errmsg_fn = "mrc_mra_errmsg"

    def __init__(self, voltage=None, *, state=None, interp=None, _ptr=None, **params):
        if _ptr is None:
            _ptr = MraPtr()
            check(lib.mrc_mra_create(byref(_ptr), None))
        super().__init__(_ptr)
        for name, value in params.items():
            if name not in _KEY_OF:
                self.close()
                raise TypeError("MRA() got an unexpected keyword argument %r; parameters are %s"
                                % (name, ", ".join(PARAM_NAMES)))
            self.set(name, value)
        if voltage is not None:
            self.voltage = voltage
            self.reset()  # u starts at the commanded voltage, as after creation
        if state is not None:
            self.state = state
        if interp is not None:
            self.interp = interp

    # ---- parameters ------------------------------------------------------------------------
    def set(self, param, value):
        """Sets a parameter by name or key."""
        self._check(lib.mrc_mra_set(self._h, param_key(param), value))

    def get(self, param):
        """A parameter's value by name or key."""
        value = c_double()
        self._check(lib.mrc_mra_get(self._h, param_key(param), byref(value)))
        return value.value

    def params(self):
        """Every parameter as a {name: value} dict, in key order."""
        return {name: self.get(key) for key, name in enumerate(PARAM_NAMES)}

    @staticmethod
    def param_names():
        """Parameter names in key order."""
        return PARAM_NAMES

    param_default = staticmethod(param_default)
    param_bounds = staticmethod(param_bounds)

    # ---- voltage and state -----------------------------------------------------------------
    @property
    def voltage(self):
        """Commanded voltage v (V, finite, >= 0); the filtered voltage u follows it by eq 7."""
        value = c_double()
        self._check(lib.mrc_mra_get_voltage(self._h, byref(value)))
        return value.value

    @voltage.setter
    def voltage(self, volts):
        self._check(lib.mrc_mra_set_voltage(self._h, volts))

    @property
    def state(self):
        """Internal state (y, z, u): piston coordinate (m), hysteretic variable (m), filtered
        voltage (V)."""
        out = (c_double * 3)()
        self._check(lib.mrc_mra_get_state(self._h, out))
        return tuple(out)

    @state.setter
    def state(self, yzu):
        keep, ptr = _state_arg(yzu)
        self._check(lib.mrc_mra_set_state(self._h, ptr))

    def reset(self):
        """y = 0, z = 0, u = commanded voltage; time, stroke, rate and energy to 0."""
        self._check(lib.mrc_mra_reset(self._h))

    def clone(self):
        """An independent device with the same parameters, voltage, state and history."""
        out = MraPtr()
        self._check(lib.mrc_mra_clone(self._h, byref(out), None))
        twin = MRA(_ptr=out)
        return twin

    __copy__ = clone

    def __deepcopy__(self, memo):
        return self.clone()

    # ---- model exchange: pure evaluations ----------------------------------------------------
    def affine(self, d, state=None):
        """(f0, c) of F = f0 + c*ddot at stroke d (m): N and N s/m. ``state`` is (y, z, u) or None
        for the device's own state."""
        keep, ptr = _state_arg(state)
        f0, c = c_double(), c_double()
        self._check(lib.mrc_mra_affine(self._h, ptr, d, byref(f0), byref(c)))
        return f0.value, c.value

    def force(self, d, ddot, state=None):
        """Force F (N) at stroke d (m) and stroke rate ddot (m/s), eq 1 with eq 2."""
        keep, ptr = _state_arg(state)
        f = c_double()
        self._check(lib.mrc_mra_force(self._h, ptr, d, ddot, byref(f)))
        return f.value

    def derivs(self, d, ddot, state=None):
        """(ydot, zdot, udot) by eqs 2, 3 and 7 at (d, ddot) and the commanded voltage."""
        keep, ptr = _state_arg(state)
        out = (c_double * 3)()
        self._check(lib.mrc_mra_derivs(self._h, ptr, d, ddot, out))
        return tuple(out)

    # ---- co-simulation -----------------------------------------------------------------------
    @property
    def interp(self):
        """How ``advance`` moves the stroke across a host step (Interp.HERMITE or LINEAR)."""
        how = c_int()
        self._check(lib.mrc_mra_get_interp(self._h, byref(how)))
        return enum_value(Interp, how.value, "interpolation")

    @interp.setter
    def interp(self, how):
        how = enum_value(Interp, how, "interpolation")
        self._check(lib.mrc_mra_set_interp(self._h, how))

    @property
    def stroke(self):
        """(d, ddot): stroke (m) and rate (m/s) at the device's current time."""
        d, ddot = c_double(), c_double()
        self._check(lib.mrc_mra_get_stroke(self._h, byref(d), byref(ddot)))
        return d.value, ddot.value

    def set_stroke(self, d, ddot=0.0):
        """Sets stroke d (m) and rate ddot (m/s) at the current time, the next step's start."""
        self._check(lib.mrc_mra_set_stroke(self._h, d, ddot))

    def advance(self, dt, d, ddot):
        """Advances over a host step dt (s) to stroke (d, ddot) at its end; returns F (N) there."""
        f = c_double()
        self._check(lib.mrc_mra_advance(self._h, dt, d, ddot, byref(f)))
        return f.value

    @property
    def time(self):
        """Device time since reset (s)."""
        t = c_double()
        self._check(lib.mrc_mra_time(self._h, byref(t)))
        return t.value

    @property
    def energy(self):
        """Energy absorbed since reset, the integral of F d(stroke) (J)."""
        e = c_double()
        self._check(lib.mrc_mra_energy(self._h, byref(e)))
        return e.value

    def stat(self, key):
        """A counter of the integrator inside ``advance`` since creation (Stat, name or key)."""
        value = c_int64()
        self._check(lib.mrc_mra_stat(self._h, enum_value(Stat, key, "statistic"), byref(value)))
        return value.value

    @property
    def stats(self):
        """Counters {"steps", "accepted", "rejected", "rhs_calls", "jacobians", "lu"} of
        ``advance``'s integrator."""
        return {s.name.lower(): self.stat(s) for s in Stat}

    def drive(self, t, d, ddot):
        """Co-simulates a prescribed stroke history; returns the force (N) at every sample.

        ``t`` (s, strictly increasing), ``d`` (m) and ``ddot`` (m/s) are equal-length sequences.
        The stroke is set to (d[0], ddot[0]) at the device's current time, then the device is
        advanced from sample to sample. The first force is F at the first sample.
        """
        t = [float(v) for v in t]
        d = [float(v) for v in d]
        ddot = [float(v) for v in ddot]
        if not (len(t) == len(d) == len(ddot)):
            raise ValueError("t, d and ddot must have equal lengths (%d, %d, %d)"
                             % (len(t), len(d), len(ddot)))
        out, _ = _arrays.new(len(t))
        if not t:
            return out
        h = self._h
        f = c_double()
        self.set_stroke(d[0], ddot[0])
        out[0] = self.force(d[0], ddot[0])
        advance = lib.mrc_mra_advance
        fref = byref(f)
        for i in range(1, len(t)):
            code = advance(h, t[i] - t[i - 1], d[i], ddot[i], fref)
            if code < 0:
                self._check(code)
            out[i] = f.value
        return out

    def __repr__(self):
        if self.closed:
            return "<MRA (closed)>"
        return "<MRA voltage=%g V state=(%g, %g, %g)>" % ((self.voltage,) + self.state)


def _param_property(key, name):
    def fget(self):
        return self.get(key)

    def fset(self, value):
        self.set(key, value)

    lo, hi = param_bounds(key)
    doc = "MRA parameter %r (key %d), SI units; Table 2 default %r, range [%r, %r]." % (
        name, key, param_default(key), lo, hi)
    return property(fget, fset, doc=doc)


for _key, _name in enumerate(PARAM_NAMES):
    if hasattr(MRA, _name):  # pragma: no cover - a library name clashing with a method
        raise ImportError("mrcrash: MRA parameter name %r clashes with an MRA attribute" % _name)
    setattr(MRA, _name, _param_property(_key, _name))
del _key, _name
