"""mrcrash: vehicle frontal crashes with lumped mass-spring-damper networks fitted with
magneto-rheological absorbers, from Python.

A pure-Python binding over ctypes to the mrcrash C library (found through MRCRASH_LIBRARY, next to
this package, in the repository's ``build/`` folder or by the system loader). numpy is used when
present (MRCRASH_NO_NUMPY=1 turns it off); series are then numpy arrays, ``array('d')`` otherwise.
Units are SI throughout. The main entry points:

- ``MRA``: one Spencer modified Bouc-Wen absorber (model exchange and co-simulation).
- ``Network``: nodes and elements; ``run(net, ...)`` or ``net.run(...)`` gives a ``Result``.
- ``build_model(name, speed=..., voltage=...)``: the paper's eight models.
- ``Ode``: the library's integrators over a Python right-hand side.
- ``wpm(x, weights)``: the weighted product method.
- ``sweep(model, grid=...)``: studies of many crashes (batch runs on every core or a Dask cluster).

Library failures raise ``MrcrashError`` (``.code``, ``.name``, ``.message``).
"""

from ._arrays import np as _np
from ._core import (CallbackError, ClosedError, ElementEvent, ElementKind, Formulation, Interp, Method,
                    MonitorExtremum, MrcrashError, NodeKind, Peak, RejectStep, Role, Sense,
                    Series, Stat, StateVar, Status,
                    lib as _clib, status_name, strerror, text as _text)
from ._lib import ABI_VERSION
from ._lib import path as library_path
from .models import (G, MODEL_NAMES, Model, build_model, check_model, kmh, model_defaults,
                     model_id, model_name, role_id)
from .mra import MRA, PARAM_NAMES, param_bounds, param_default
from .network import NetEval, Network, VoltageMode
from .ode import Ode, maximize
from .sim import Crossings, ElementEvents, PeakValue, Result, WorkEnergy, run
from .sweep import sweep
from .wpm import WpmResult, wpm

#: Version of the library actually loaded, "MAJOR.MINOR.PATCH".
__version__ = _text(_clib.mrc_version_string())
#: (major, minor, patch) of the library actually loaded.
version_info = tuple(int(p) for p in __version__.split("."))

#: True when series and tables are numpy arrays (numpy importable and not disabled).
HAVE_NUMPY = _np is not None

__all__ = [
    "ABI_VERSION", "CallbackError", "ClosedError", "Crossings", "ElementEvent", "ElementKind", "Formulation", "G",
    "ElementEvents", "HAVE_NUMPY", "Interp", "MonitorExtremum", "WorkEnergy",
    "MODEL_NAMES", "MRA", "Method", "Model", "MrcrashError", "NetEval", "Network", "NodeKind",
    "Ode", "PARAM_NAMES", "Peak", "PeakValue", "RejectStep", "Result", "Role", "Sense", "Series",
    "Stat", "StateVar", "Status", "WpmResult", "build_model", "check_model", "kmh", "library_path",
    "maximize", "model_defaults", "model_id", "model_name", "param_bounds", "param_default",
    "role_id", "run", "sweep",
    "status_name", "strerror", "version_info", "VoltageMode", "wpm",
]
