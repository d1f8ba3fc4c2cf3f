"""The library's generic ODE integrators (RK4, Dormand-Prince RK45, Rosenbrock RODAS) over any
right-hand side.

``Ode(rhs, y0, t0=0.0, method="rk45", rtol=..., atol=...)`` wraps one ``mrc_ode`` handle. The
right-hand side is either a Python callable ``rhs(t, y) -> dydt`` (``y`` a fresh array copy,
``dydt`` any sequence of the same length) or a finalised ``Network``, whose C right-hand side is
then called directly without passing through Python. Raising ``RejectStep`` in the callable rejects
the step (adaptive methods retry smaller); any other exception stops the integration and is raised
again as ``CallbackError`` chained to it. The callable's C wrapper lives as long as the Ode.
``method="rodas"`` takes the Jacobian by finite differences, or from ``jacobian(t, y, f)``
returning ``dfdy`` (n x n, nested or flat row-major) or ``(dfdy, dfdt)``, under the same rules.
"""

import ctypes
from ctypes import byref, c_double, c_int64, sizeof

from . import _arrays
from ._core import (CallbackGuard, Handle, Method, MrcrashError, Stat, Status, check, enum_value,
                    lib)
from ._lib import JAC_FN, RHS_FN, SCALAR_FN, OdeOptions, OdePtr
from .network import Network


def ode_options(method=None, rtol=None, atol=None, h=None, hmin=None, hmax=None, max_steps=None):
    """A filled ``mrc_ode_options`` struct: library defaults, overridden by non-None arguments."""
    o = OdeOptions()
    check(lib.mrc_ode_options_init(byref(o), sizeof(o)))
    if method is not None:
        o.method = enum_value(Method, method, "integration method")
    for name, value in (("rtol", rtol), ("atol", atol), ("h", h), ("hmin", hmin), ("hmax", hmax),
                        ("max_steps", max_steps)):
        if value is not None:
            setattr(o, name, value)
    return o


def _python_rhs(fn, n, guard):
    from_pointer = _arrays.from_pointer
    np = _arrays.np

    def callback(t, y, dydt, user):
        try:
            out = fn(t, from_pointer(y, n))
            if np is not None:
                out = np.asarray(out, dtype=np.float64)
                if out.shape != (n,):
                    raise ValueError("the right-hand side returned shape %r, expected (%d,)"
                                     % (out.shape, n))
                ctypes.memmove(dydt, out.ctypes.data, 8 * n)
            else:
                values = [float(v) for v in out]
                if len(values) != n:
                    raise ValueError("the right-hand side returned %d values, expected %d"
                                     % (len(values), n))
                for i in range(n):
                    dydt[i] = values[i]
            return 0
        except BaseException as exc:  # noqa: B902 - nothing may unwind through the C frames
            return guard.trap(exc)

    return RHS_FN(callback)


def _flat(values, count, what):
    """The floats of a sequence (nested one level, as rows, or flat) with count entries."""
    np = _arrays.np
    if np is not None:
        out = np.asarray(values, dtype=np.float64).reshape(-1)
        if out.size != count:
            raise ValueError("the Jacobian callback's %s has %d entries, expected %d"
                             % (what, out.size, count))
        return out.tolist()
    flat = []
    for v in values:
        if isinstance(v, (int, float)):
            flat.append(float(v))
        else:
            flat.extend(float(x) for x in v)
    if len(flat) != count:
        raise ValueError("the Jacobian callback's %s has %d entries, expected %d"
                         % (what, len(flat), count))
    return flat


def _python_jacobian(fn, n, guard):
    from_pointer = _arrays.from_pointer

    def callback(t, y, f, dfdy, dfdt, user):
        try:
            out = fn(t, from_pointer(y, n), from_pointer(f, n))
            if isinstance(out, tuple) and len(out) == 2:
                jac, ft = out
            else:
                jac, ft = out, None
            values = _flat(jac, n * n, "dfdy")
            for i in range(n * n):
                dfdy[i] = values[i]
            if ft is not None:
                values = _flat(ft, n, "dfdt")
                for i in range(n):
                    dfdt[i] = values[i]
            return 0
        except BaseException as exc:  # noqa: B902 - nothing may unwind through the C frames
            return guard.trap(exc)

    return JAC_FN(callback)


class Ode(Handle):
    """An integrator of y' = rhs(t, y) for n = len(y0) components."""

    _kind = "ODE integrator"
    _free_fn = "mrc_ode_free"
    _errmsg_fn = "mrc_ode_errmsg"

    def __init__(self, rhs, y0, t0=0.0, *, method=None, rtol=None, atol=None, h=None, hmin=None,
                 hmax=None, max_steps=None, jacobian=None):
        keep, y0p, n = _arrays.doubles(y0, "y0")
        if n < 1:
            raise ValueError("y0 must have at least one component")
        o = ode_options(method, rtol, atol, h, hmin, hmax, max_steps)
        ptr = OdePtr()
        code = lib.mrc_ode_create(byref(ptr), n, byref(o), None)
        if code < 0:
            check(code)
        super().__init__(ptr)
        self._running = 0  # calls in progress that may run the callbacks
        self._n = n
        try:
            self._method = Method(o.method)
        except ValueError:  # a method of a newer library than this binding
            self._method = o.method
        if isinstance(rhs, Network):
            if rhs.state_size != n:
                self.close()
                raise ValueError("y0 has %d values, the network's state has %d"
                                 % (n, rhs.state_size))
            self._guard = rhs._guard
            self._callback = RHS_FN(("mrc_net_rhs_callback", lib))
            self._user = ctypes.cast(rhs._h, ctypes.c_void_p)
            self._owner = rhs  # the network must outlive the integrator's use of it
        elif callable(rhs):
            self._guard = CallbackGuard()
            self._callback = _python_rhs(rhs, n, self._guard)
            self._user = None
            self._owner = None
        else:
            self.close()
            raise TypeError("rhs must be callable or a Network, not %s" % type(rhs).__name__)
        self._jac_callback = None
        if jacobian is not None:
            self.set_jacobian(jacobian)
        self.reinit(t0, y0)

    def set_jacobian(self, jacobian):
        """The Jacobian RODAS uses: ``jacobian(t, y, f)`` returning ``dfdy`` (n x n) or
        ``(dfdy, dfdt)``; None returns to finite differences. The explicit methods ignore it."""
        if jacobian is None:
            self._check(lib.mrc_ode_set_jacobian(self._h, JAC_FN(), None))
            self._jac_callback = None
            return
        if not callable(jacobian):
            raise TypeError("jacobian must be callable or None, not %s" % type(jacobian).__name__)
        callback = _python_jacobian(jacobian, self._n, self._guard)
        self._check(lib.mrc_ode_set_jacobian(self._h, callback, None))
        self._jac_callback = callback  # C keeps calling it: it lives as long as it is set

    @property
    def _hr(self):
        """The handle, for calls that may evaluate the right-hand side: a network used as the
        right-hand side must still be open, or C would read freed memory."""
        if self._owner is not None:
            self._owner._h
        return self._h

    def _call(self, fn, *args):
        """fn(self._hr, *args), a call that may run the callbacks, with its status checked."""
        self._running += 1
        try:
            code = fn(self._hr, *args)
        finally:
            self._running -= 1
        self._guard.raise_pending(code, self.errmsg if code < 0 else None)
        return self._check(code)

    def close(self):
        """Releases the C handle now. Inside one of the integrator's own callbacks it raises
        MrcrashError (MRC_ERR_STATE) instead, and the handle stays open: the step in progress uses
        it. Further use after closing raises ClosedError; closing twice is harmless."""
        if getattr(self, "_running", 0):
            raise MrcrashError(Status.ERR_STATE, "Ode.close() called from inside the integrator's own "
                               "callback; close it after the call has returned")
        super().close()

    @property
    def n(self):
        """Number of components."""
        return self._n

    @property
    def method(self):
        """The integration method (Method)."""
        return self._method

    def reinit(self, t0, y0):
        """Restarts at (t0, y0) with the same right-hand side; statistics are zeroed."""
        keep, y0p, _ = _arrays.doubles(y0, "y0", self._n)
        self._guard.error = None
        self._call(lib.mrc_ode_init, self._callback, self._user, t0, y0p)

    def step(self, t_stop):
        """Takes one accepted step, never beyond t_stop; returns the new time (s)."""
        self._guard.error = None
        self._call(lib.mrc_ode_step, t_stop)
        return self.t

    def evolve(self, t_out):
        """Steps until the time is t_out exactly; returns y(t_out)."""
        out, ptr = _arrays.new(self._n)
        self._guard.error = None
        self._call(lib.mrc_ode_evolve, t_out, ptr)
        return out

    def solve(self, times):
        """y at each of the given increasing times: a 2-D array (numpy) or a list of arrays."""
        states = [self.evolve(t) for t in times]
        np = _arrays.np
        if np is not None:
            return np.array(states).reshape(len(states), self._n)
        return states

    def dense(self, t):
        """y(t) from the continuous extension of the last accepted step (t in [t_prev, t])."""
        out, ptr = _arrays.new(self._n)
        self._check(lib.mrc_ode_dense(self._h, t, ptr))
        return out

    @property
    def t(self):
        """Current time (s)."""
        t = c_double()
        self._check(lib.mrc_ode_time(self._h, byref(t)))
        return t.value

    @property
    def y(self):
        """Current state (array)."""
        out, ptr = _arrays.new(self._n)
        self._check(lib.mrc_ode_state(self._h, ptr))
        return out

    @property
    def last_step(self):
        """(t_prev, t, h_next) of the last accepted step."""
        a, b, h = c_double(), c_double(), c_double()
        self._check(lib.mrc_ode_last_step(self._h, byref(a), byref(b), byref(h)))
        return a.value, b.value, h.value

    def stat(self, key):
        """One statistic (Stat member, name or key)."""
        value = c_int64()
        self._check(lib.mrc_ode_stat(self._h, enum_value(Stat, key, "statistic"), byref(value)))
        return value.value

    @property
    def stats(self):
        """Statistics {"steps", "accepted", "rejected", "rhs_calls", "jacobians", "lu"}."""
        return {s.name.lower(): self.stat(s) for s in Stat}

    def __repr__(self):
        if self.closed:
            return "<Ode (closed)>"
        return "<Ode n=%d %s t=%g>" % (self._n, getattr(self._method, "name", self._method), self.t)



def maximize(g, a, b, x0=None, tol=None):
    """The maximum of a Python function ``g(t)`` on [a, b] by the library's Brent search
    (``mrc_maximize``), from ``x0`` (default the middle) to a tolerance ``tol`` in t (default
    1e-9 of the interval, at least 1e-300); the ends are candidates too. Returns (t_max, g_max).
    ``g`` is only called on [a, b]; a NaN or infinite value raises MrcrashError (ERR_NONFINITE).
    An exception inside ``g`` stops the search and is re-raised, chained."""
    guard = CallbackGuard()
    a, b = float(a), float(b)
    x0 = 0.5 * (a + b) if x0 is None else float(x0)
    tol = max(1e-9 * (b - a), 1e-300) if tol is None else float(tol)

    def c_g(t, value, user):
        try:
            value[0] = float(g(t))
            return 0
        except BaseException as exc:  # noqa: B902 - handed back to Python after the call
            return guard.trap(exc)

    fn = SCALAR_FN(c_g)
    t_max, g_max = c_double(), c_double()
    code = lib.mrc_maximize(fn, None, a, b, x0, tol, byref(t_max), byref(g_max))
    guard.raise_pending(code, "the function raised inside mrc_maximize")
    check(code)
    return t_max.value, g_max.value
