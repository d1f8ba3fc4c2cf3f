"""Errors, status codes, pinned enumerations and the handle life cycle shared by every wrapper.

A failing library call becomes a ``MrcrashError`` carrying the status code, its symbol and the
handle's detailed message. An exception raised inside a Python callback (voltage controller, ODE
right-hand side) cannot cross the C frames: the callback stores it, returns a negative code so the
library stops, and the wrapper that made the call raises ``CallbackError`` chained to it. Handles
are released by ``close()``, by a ``with`` block or by the garbage collector; ``__del__`` uses
only references held by the object itself, so it is safe at interpreter exit. A closed handle
raises ``ClosedError`` on use instead of passing NULL to the library.
"""

import enum

from . import _lib

lib = _lib.lib
text = _lib.text


def strerror(code):
    """Static English text of a status code."""
    return text(lib.mrc_strerror(code))


def status_name(code):
    """Symbol of a status code ("MRC_ERR_VALUE"), or None if the code is unknown."""
    return text(lib.mrc_status_name(code))


def _status_members():
    members = []
    code = 0
    while True:
        name = status_name(code)
        if name is None:
            break
        members.append((name[len("MRC_"):], code))
        code -= 1
    return members


#: Status codes as the library names them (``Status.ERR_VALUE == -4``), read from the library.
Status = enum.IntEnum("Status", _status_members(), module=__name__)


class MrcrashError(Exception):
    """A library call failed.

    ``code`` is the (negative) status, ``name`` its symbol ("MRC_ERR_VALUE") and ``message`` the
    library's detailed message for the handle involved (or the code's static text).
    """

    def __init__(self, code, message=None):
        self.code = int(code)
        self.name = status_name(self.code) or "MRC status %d" % self.code
        self.message = message or strerror(self.code)
        super().__init__("%s: %s" % (self.name, self.message))

    @property
    def status(self):
        """The code as a ``Status`` member (None for a code this binding does not know)."""
        try:
            return Status(self.code)
        except ValueError:
            return None


class CallbackError(MrcrashError):
    """A Python callback raised; the run was stopped. ``__cause__`` is the original exception."""


class ClosedError(ValueError):
    """Operation on a handle that was closed."""


class RejectStep(Exception):
    """Raise inside a right-hand side or controller to reject the step (C return code > 0).

    Adaptive methods retry with a smaller step; a fixed-step method fails with MRC_ERR_CALLBACK.
    """

    def __init__(self, code=1):
        if int(code) <= 0:
            raise ValueError("a rejection code must be positive, not %r" % (code,))
        self.code = int(code)
        super().__init__(self.code)


def check(code, message=None):
    """Raises MrcrashError for a negative status; returns the status otherwise."""
    if code < 0:
        raise MrcrashError(code, message)
    return code


class CallbackGuard:
    """Holds the first exception raised by a Python callback during one library call."""

    __slots__ = ("error",)

    def __init__(self):
        self.error = None

    def trap(self, exc):
        """Called from the callback's except clause; returns the C status to hand back."""
        if isinstance(exc, RejectStep):
            return exc.code
        if self.error is None:
            self.error = exc
        # MRC_ERR_CALLBACK rather than a bare -1, which would read as MRC_ERR_NULL wherever the
        # library hands a callback's code back unchanged (mrc_net_rhs does).
        return int(Status.ERR_CALLBACK)

    def raise_pending(self, code, message):
        """After a call returned ``code``: raises the stored exception chained, if there is one."""
        exc, self.error = self.error, None
        if exc is None:
            return
        if not isinstance(exc, Exception):
            # KeyboardInterrupt, SystemExit: the user's intent wins over a library error.
            raise exc
        raise CallbackError(Status.ERR_CALLBACK, message) from exc


class Handle:
    """Base of every wrapper owning one C handle."""

    _kind = "handle"
    _free_fn = None  # name of the library's free function
    _errmsg_fn = None  # name of the library's errmsg function, or None

    def __init__(self, ptr):
        self._ptr = ptr
        self._free = getattr(lib, self._free_fn)
        self._errmsg = getattr(lib, self._errmsg_fn) if self._errmsg_fn else None

    @property
    def closed(self):
        """True once the handle has been released."""
        return not getattr(self, "_ptr", None)

    @property
    def _h(self):
        ptr = self._ptr
        if not ptr:
            raise ClosedError("operation on a closed %s" % self._kind)
        return ptr

    def close(self):
        """Releases the C handle now. Further use raises ClosedError; closing twice is harmless."""
        ptr = getattr(self, "_ptr", None)  # None too when __init__ failed before owning one
        self._ptr = None
        if ptr:
            self._free(ptr)

    def __enter__(self):
        self._h  # entering a closed handle is a use after close
        return self

    def __exit__(self, *exc_info):
        self.close()
        return False

    def __del__(self):
        try:
            self.close()
        except Exception:  # pragma: no cover - only during interpreter teardown
            pass

    @property
    def errmsg(self):
        """The library's detailed message of the last failure on this handle ("" if none)."""
        if self._errmsg is None:
            return ""
        return text(self._errmsg(self._h)) or ""

    def _check(self, code):
        """Raises MrcrashError with this handle's message for a negative status."""
        if code < 0:
            message = None
            if self._errmsg is not None and self._ptr:
                message = text(self._errmsg(self._ptr)) or None
            raise MrcrashError(code, message)
        return code


# ---- pinned enumerations of the header (values never change) -----------------------------------
class Method(enum.IntEnum):
    """Integration methods (mrc_method)."""
    RK4 = 1
    RK45 = 2
    RK45_HYST = 3  # crash runs only: RK45 with Formulation.HYSTERESIS (compatible alias)
    RODAS = 4  # Rosenbrock 4(3), L-stable, for stiff systems (Jacobian: callback or differences)
    AUTO = 5  # stiffness switching: RK45 in non-stiff phases, RODAS in stiff ones


class Interp(enum.IntEnum):
    """Stroke interpolation across a co-simulation step (mrc_mra_interp)."""
    HERMITE = 0
    LINEAR = 1


class NodeKind(enum.IntEnum):
    """mrc_node_kind."""
    FIXED = 0
    MASS = 1
    MASSLESS = 2


class ElementKind(enum.IntEnum):
    """mrc_element_kind."""
    SPRING = 0
    DASHPOT = 1
    MRA = 2
    CONTACT = 3
    CRUSH = 4


class ElementEvent(enum.IntEnum):
    """Mode switches of contact and crush elements (mrc_element_event)."""
    CONTACT_CLOSE = 0
    CONTACT_OPEN = 1
    CRUSH_UNLOAD = 2
    CRUSH_RELOAD = 3
    CRUSH_FREE = 4
    CRUSH_TOUCH = 5
    CRUSH_POINT = 6


class StateVar(enum.IntEnum):
    """What a flat state index holds (mrc_state_var)."""
    NODE_X = 0
    NODE_V = 1
    MRA_Y = 2
    MRA_Z = 3
    MRA_U = 4
    ENERGY = 5
    CRUSH_MAX = 6
    CRUSH_DISSIPATED = 7
    CRUSH_STORED = 8


class Stat(enum.IntEnum):
    """Integrator statistics keys (mrc_stat)."""
    STEPS = 0
    ACCEPTED = 1
    REJECTED = 2
    RHS_CALLS = 3
    JACOBIANS = 4
    LU = 5
    METHOD_SWITCHES = 6


class Series(enum.IntEnum):
    """Stored series of a result (mrc_series)."""
    TIME = 0
    NODE_X = 1
    NODE_V = 2
    NODE_A = 3
    ELEM_D = 4
    ELEM_DDOT = 5
    ELEM_FORCE = 6
    ELEM_ENERGY = 7
    MRA_Y = 8
    MRA_Z = 9
    MRA_U = 10
    MRA_VOLTAGE = 11
    KINETIC_ENERGY = 12  # the network's total kinetic energy (J); no item
    CRUSH_MAX = 13
    CRUSH_DISSIPATED = 14
    CRUSH_STORED = 15


class Formulation(enum.IntEnum):
    """How a run evaluates the network's state (mrc_formulation)."""
    PLAIN = 0
    HYSTERESIS = 1  # MRA Bouc-Wen z in closed form along the stroke; reversals are events


class MonitorExtremum(enum.IntEnum):
    """Which extremum of a user monitor value (mrc_monitor_extremum)."""
    MAX = 0
    MIN = 1


class Peak(enum.IntEnum):
    """Extrema of a result (mrc_peak)."""
    NODE_MAX_X = 0
    NODE_MAX_ABS_A = 1
    NODE_MAX_ABS_V = 2
    ELEM_MAX_ABS_F = 3
    ELEM_MAX_ABS_D = 4
    ELEM_MAX_ENERGY = 5
    ELEM_MAX_FD = 6


class Role(enum.IntEnum):
    """Roles of a paper model's nodes and elements (mrc_model_role)."""
    OCCUPANT = 0
    FRONT = 1
    BARRIER = 2
    MRA = 3
    SERIES = 4
    BELTED = 5
    BELT = 6


class Sense(enum.IntEnum):
    """Whether a weighted-product criterion is minimised or maximised (mrc_wpm_sense)."""
    MINIMIZE = 0
    MAXIMIZE = 1


def enum_value(enum_type, value, what):
    """An enum member from a member, its int value or its (case-insensitive) name."""
    if isinstance(value, str):
        try:
            return enum_type[value.upper()]
        except KeyError:
            raise ValueError("unknown %s %r; one of %s"
                             % (what, value, ", ".join(m.name.lower() for m in enum_type))
                             ) from None
    try:
        return enum_type(value)
    except ValueError:
        # An integer the binding does not know is passed on: the library's own check answers
        # (MRC_ERR_KEY and friends), so a newer library's additions stay reachable.
        return int(value)
