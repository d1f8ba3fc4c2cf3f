"""Networks of lumped elements: nodes (fixed, mass, massless) joined by springs, dashpots and MRAs.

``Network`` wraps one ``mrc_net`` handle. Nodes and elements get consecutive integer ids from 0 in
order of creation, as in the C API; an element joins node ``a`` (vehicle side) to node ``b``
(barrier side), its compression is d = x_a - x_b and its force is positive in compression. After
``finalize()`` the topology is frozen; initial conditions, coefficients and voltages may still
change. An MRA element's commanded voltage is a constant, a piecewise-linear schedule or a Python
controller ``fn(t, x, v) -> volts`` called with every node's position and velocity; an exception
raised by the controller stops the library call and is raised again as ``CallbackError`` chained
to it. The network holds every controller it installed for as long as the handle lives. While a
library call that may run its controllers is in progress (``rhs``, ``run``), the network is busy:
``close()`` raises instead of freeing the handle under the running call, and the library refuses
calls that would evaluate or change the network (MRC_ERR_STATE).
"""

import collections
import ctypes
import enum
from ctypes import byref, c_int, c_size_t

from . import _arrays
from ._core import (CallbackGuard, ElementKind, Handle, MrcrashError, NodeKind, RejectStep,
                    StateVar, Status, check, enum_value, lib)
from ._lib import VOLTAGE_FN, NetPtr
from .mra import MRA, param_key

#: Every node's x, v, a and every element's d, ddot, f at one state (arrays, SI units).
NetEval = collections.namedtuple("NetEval", "x v a d ddot f")


class VoltageMode(enum.IntEnum):
    """How an MRA element's commanded voltage is given (mrc_voltage_mode)."""
    CONSTANT = 0
    SCHEDULE = 1
    CONTROLLER = 2


def _controller_callback(fn, guard):
    """A C voltage controller calling ``fn(t, x, v)``; exceptions are trapped by ``guard``."""
    from_pointer = _arrays.from_pointer

    def callback(t, n_nodes, x, v, volts, user):
        try:
            volts[0] = float(fn(t, from_pointer(x, n_nodes), from_pointer(v, n_nodes)))
            return 0
        except BaseException as exc:  # noqa: B902 - nothing may unwind through the C frames
            return guard.trap(exc)

    return VOLTAGE_FN(callback)


class Network(Handle):
    """A network under construction or finalised. Use ``run()`` to simulate it."""

    _kind = "network"
    _free_fn = "mrc_net_free"
    _errmsg_fn = "mrc_net_errmsg"

    def __init__(self, _ptr=None, _finalized=False):
        if _ptr is None:
            _ptr = NetPtr()
            check(lib.mrc_net_create(byref(_ptr), None))
        super().__init__(_ptr)
        self._guard = CallbackGuard()
        self._callbacks = []  # every controller handed to C, alive as long as the handle
        self._finalized = _finalized
        self._busy = 0  # library calls in progress that may run this network's callbacks

    def _run_c(self, fn, *args):
        """``fn(*args)``: a library call that may run this network's Python callbacks, during
        which ``close()`` is refused."""
        self._busy += 1
        try:
            return fn(*args)
        finally:
            self._busy -= 1

    def close(self):
        """Releases the C handle now (see ``Handle.close``). Raises MrcrashError (ERR_STATE) when
        called from inside one of this network's own callbacks: the running call still uses it."""
        if getattr(self, "_busy", 0):
            raise MrcrashError(Status.ERR_STATE,
                               "Network.close() called from inside a callback of this network")
        super().close()

    def _call(self, code):
        """Status of a call that may have run Python controllers: their exception first."""
        self._guard.raise_pending(code, self.errmsg if code < 0 else None)
        return self._check(code)

    # ---- building ------------------------------------------------------------------------------
    def _added(self, code, ident):
        self._check(code)
        return ident.value

    def add_fixed(self, x=0.0):
        """A node at prescribed position x (m), e.g. the rigid barrier. Returns its id."""
        ident = c_int()
        return self._added(lib.mrc_net_add_fixed(self._h, x, byref(ident)), ident)

    def add_mass(self, m, x0=0.0, v0=0.0):
        """A node of mass m (kg, > 0) starting at x0 (m) with velocity v0 (m/s). Returns its id."""
        ident = c_int()
        return self._added(lib.mrc_net_add_mass(self._h, m, x0, v0, byref(ident)), ident)

    def add_massless(self, x0=0.0):
        """A massless node starting at x0 (m); its velocity follows from the force balance."""
        ident = c_int()
        return self._added(lib.mrc_net_add_massless(self._h, x0, byref(ident)), ident)

    def add_spring(self, a, b, k, d0=0.0):
        """Spring f = k*(d - d0) from node a to node b, k in N/m (>= 0). Returns its id."""
        ident = c_int()
        return self._added(lib.mrc_net_add_spring(self._h, a, b, k, d0, byref(ident)), ident)

    def add_dashpot(self, a, b, c):
        """Dashpot f = c*ddot from node a to node b, c in N s/m (>= 0). Returns its id."""
        ident = c_int()
        return self._added(lib.mrc_net_add_dashpot(self._h, a, b, c, byref(ident)), ident)

    def add_mra(self, a, b, device=None, count=1):
        """``count`` identical MRAs in parallel from node a to node b, each a copy of ``device``
        (parameters, commanded voltage and state; an MRA, or None for a Table 2 device at 0 V).
        The element's force and energy are totals over its devices. Returns its id."""
        own = device is None
        if own:
            device = MRA()
        elif not isinstance(device, MRA):
            raise TypeError("device must be an MRA or None, not %s" % type(device).__name__)
        try:
            ident = c_int()
            return self._added(lib.mrc_net_add_mra(self._h, a, b, device._h, count, byref(ident)),
                               ident)
        finally:
            if own:
                device.close()

    def add_contact(self, a, b, k, c=0.0, gap=0.0, exponent=1.0):
        """Unilateral contact from node a to node b (mrc_net_add_contact): with the penetration
        delta = d - gap, while closed f = k*delta + c*ddot (exponent 1) or the Hunt-Crossley
        f = k*delta^p + c*delta^p*ddot (p = exponent), kept >= 0: no tension, no sticking. Closing
        and opening are events of a run (``Result.element_events``). Returns its id."""
        ident = c_int()
        return self._added(lib.mrc_net_add_contact(self._h, a, b, k, c, gap, exponent, byref(ident)),
                           ident)

    def add_crush(self, a, b, d, F, k_unload):
        """Plastic crush element from node a to node b (mrc_net_add_crush): loading curve F(d)
        piecewise linear through the points (d[i], F[i]) (m, N; d[0] = 0, d increasing, F >= 0),
        unloading and reloading along k_unload (N/m) from the largest compression reached, down to
        zero force (permanent set, no tension). Returns its id."""
        dk, dp, n = _arrays.doubles(d, "d")
        fk, fp, _ = _arrays.doubles(F, "F", n)
        ident = c_int()
        return self._added(lib.mrc_net_add_crush(self._h, a, b, dp, fp, n, k_unload, byref(ident)),
                           ident)

    def finalize(self):
        """Validates the network and sizes its work arrays; the topology is frozen after it."""
        self._check(lib.mrc_net_finalize(self._h))
        self._finalized = True
        return self

    @property
    def finalized(self):
        """True once ``finalize()`` succeeded (models are built finalised)."""
        return self._finalized

    # ---- queries -------------------------------------------------------------------------------
    def _int_query(self, fn, *args):
        out = c_int()
        self._check(fn(self._h, *args, byref(out)))
        return out.value

    @property
    def node_count(self):
        """Number of nodes."""
        return self._int_query(lib.mrc_net_node_count)

    @property
    def element_count(self):
        """Number of elements."""
        return self._int_query(lib.mrc_net_element_count)

    def node_kind(self, node):
        """NodeKind of a node."""
        return NodeKind(self._int_query(lib.mrc_net_node_kind, node))

    def element_kind(self, elem):
        """ElementKind of an element."""
        return ElementKind(self._int_query(lib.mrc_net_element_kind, elem))

    def element_nodes(self, elem):
        """(a, b): the element's vehicle-side and barrier-side nodes."""
        a, b = c_int(), c_int()
        self._check(lib.mrc_net_element_nodes(self._h, elem, byref(a), byref(b)))
        return a.value, b.value

    def mra_count(self, elem):
        """Number of devices of an MRA element."""
        return self._int_query(lib.mrc_net_mra_count, elem)

    # ---- changing values (before and after finalisation) --------------------------------------
    def set_initial(self, node, x0, v0=0.0):
        """Initial x0 (m) and v0 (m/s) of a mass node, or x0 of another node (v0 must be 0)."""
        self._check(lib.mrc_net_set_initial(self._h, node, x0, v0))

    def set_mass(self, node, m):
        """Mass (kg, > 0) of a mass node."""
        self._check(lib.mrc_net_set_mass(self._h, node, m))

    def set_coef(self, elem, value):
        """k of a spring (N/m) or c of a dashpot (N s/m), >= 0."""
        self._check(lib.mrc_net_set_coef(self._h, elem, value))

    def set_mra_param(self, elem, param, value):
        """A parameter (name or key) of every device of an MRA element."""
        self._check(lib.mrc_net_set_mra_param(self._h, elem, param_key(param), value))

    def get_mra_param(self, elem, param):
        """A parameter (name or key) of an MRA element's devices."""
        value = ctypes.c_double()
        self._check(lib.mrc_net_get_mra_param(self._h, elem, param_key(param), byref(value)))
        return value.value

    def set_mra_state(self, elem, state):
        """Initial (y, z, u) of an MRA element's devices."""
        keep, ptr, _ = _arrays.doubles(state, "state (y, z, u)", 3)
        self._check(lib.mrc_net_set_mra_state(self._h, elem, ptr))

    # ---- reading back what was set --------------------------------------------------------------
    def _double_query(self, fn, *args):
        out = ctypes.c_double()
        self._check(fn(self._h, *args, byref(out)))
        return out.value

    def get_mass(self, node):
        """Mass (kg) of a mass node."""
        return self._double_query(lib.mrc_net_get_mass, node)

    def get_initial(self, node):
        """(x0, v0): initial position (m) and velocity (m/s) of a node (fixed, massless: v0 = 0)."""
        x0, v0 = ctypes.c_double(), ctypes.c_double()
        self._check(lib.mrc_net_get_initial(self._h, node, byref(x0), byref(v0)))
        return x0.value, v0.value

    def get_coef(self, elem):
        """k of a spring (N/m) or c of a dashpot (N s/m)."""
        return self._double_query(lib.mrc_net_get_coef, elem)

    def get_d0(self, elem):
        """Zero-force compression d0 (m) of a spring."""
        return self._double_query(lib.mrc_net_get_d0, elem)

    def set_d0(self, elem, d0):
        """Zero-force compression d0 (m, finite) of a spring, f = k*(d - d0)."""
        self._check(lib.mrc_net_set_d0(self._h, elem, d0))

    def get_mra_state(self, elem):
        """Initial (y, z, u) of an MRA element's devices, as a tuple (m, m, V)."""
        out, ptr = _arrays.new(3)
        self._check(lib.mrc_net_get_mra_state(self._h, elem, ptr))
        return tuple(float(x) for x in out)

    def voltage_mode(self, elem):
        """VoltageMode of an MRA element: CONSTANT, SCHEDULE or CONTROLLER."""
        return VoltageMode(self._int_query(lib.mrc_net_voltage_mode, elem))

    def get_voltage(self, elem):
        """Constant commanded voltage (V) of an MRA element (MrcrashError ERR_STATE when its
        voltage is a schedule or a controller)."""
        return self._double_query(lib.mrc_net_get_voltage, elem)

    def get_voltage_schedule(self, elem):
        """(t, v): the points of an MRA element's voltage schedule (arrays, s and V; MrcrashError
        ERR_STATE when its voltage is not a schedule)."""
        n = c_size_t()
        self._check(lib.mrc_net_get_voltage_schedule(self._h, elem, None, None, 0, byref(n)))
        t, tp = _arrays.new(n.value)
        v, vp = _arrays.new(n.value)
        self._check(lib.mrc_net_get_voltage_schedule(self._h, elem, tp, vp, n.value, byref(n)))
        return t, v

    # ---- voltage -------------------------------------------------------------------------------
    def set_voltage(self, elem, volts):
        """Constant commanded voltage (V, >= 0) of an MRA element."""
        self._check(lib.mrc_net_set_voltage(self._h, elem, volts))

    def set_voltage_schedule(self, elem, t, v):
        """Commanded voltage piecewise linear through (t[i], v[i]) (s, V), held constant outside."""
        tk, tp, n = _arrays.doubles(t, "t")
        vk, vp, _ = _arrays.doubles(v, "v", n)
        self._check(lib.mrc_net_set_voltage_schedule(self._h, elem, tp, vp, n))

    def set_voltage_controller(self, elem, fn):
        """Commanded voltage from a controller ``fn(t, x, v) -> volts``.

        ``x`` and ``v`` are copies of every node's position (m) and velocity (m/s) in id order.
        The return value must be finite and >= 0. Raise ``RejectStep`` to have an adaptive method
        retry a smaller step; any other exception stops the run and is re-raised, chained, as
        ``CallbackError``.
        """
        if not callable(fn):
            raise TypeError("the controller must be callable, not %s" % type(fn).__name__)
        callback = _controller_callback(fn, self._guard)
        self._check(lib.mrc_net_set_voltage_controller(self._h, elem, callback, None))
        self._callbacks.append(callback)

    # ---- the flat state and the right-hand side -------------------------------------------------
    @property
    def state_size(self):
        """Length of the flat state vector (finalised network)."""
        n = c_size_t()
        self._check(lib.mrc_net_state_size(self._h, byref(n)))
        return n.value

    def state_index(self, var, item):
        """Position of a variable (StateVar or its name) of a node or element in the state."""
        index = c_size_t()
        var = enum_value(StateVar, var, "state variable")
        self._check(lib.mrc_net_state_index(self._h, var, item, byref(index)))
        return index.value

    def initial_state(self):
        """The initial flat state (array)."""
        n = self.state_size
        out, ptr = _arrays.new(n)
        self._check(lib.mrc_net_initial_state(self._h, ptr, n))
        return out

    def rhs(self, t, y):
        """dy/dt of the finalised network at time t (s) and flat state y (array).

        A controller's rejection (> 0) raises RejectStep, so this can be called from the
        right-hand side of an ``Ode`` and keeps its meaning there.
        """
        n = self.state_size
        keep, yp, _ = _arrays.doubles(y, "y", n)
        out, op = _arrays.new(n)
        self._guard.error = None
        code = self._run_c(lib.mrc_net_rhs, self._h, t, yp, op)
        if code == Status.ERR_NULL:
            # Every pointer passed here is valid: the -1 is a controller's failure (a bad voltage)
            # that mrc_net_rhs hands back as the raw -1 of its check.
            code = int(Status.ERR_CALLBACK)
        self._call(code)
        if code > 0:
            raise RejectStep(code)
        return out

    def eval(self, t, y):
        """Every node's x, v, a and every element's d, ddot, f at state y, as a NetEval."""
        n = self.state_size
        keep, yp, _ = _arrays.doubles(y, "y", n)
        nodes, elems = self.node_count, self.element_count
        outs = [_arrays.new(nodes) for _ in range(3)] + [_arrays.new(elems) for _ in range(3)]
        self._guard.error = None
        code = lib.mrc_net_eval(self._h, t, yp, *[p for _, p in outs])
        self._call(code)
        if code > 0:
            raise RejectStep(code)
        return NetEval(*[a for a, _ in outs])

    def run(self, **options):
        """Simulates the network; see ``mrcrash.run`` for the options. Returns a Result."""
        from .sim import run
        return run(self, **options)

    def __repr__(self):
        if self.closed:
            return "<Network (closed)>"
        return "<Network %d nodes, %d elements%s>" % (
            self.node_count, self.element_count, ", finalised" if self._finalized else "")
