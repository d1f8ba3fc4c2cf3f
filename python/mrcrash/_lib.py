"""Loading of the mrcrash shared library and the one table of its C prototypes.

The library is looked up, in this order, through the MRCRASH_LIBRARY environment variable, next to
this package, in the build tree of the repository the package sits in (``build/`` beside
``python/``) and finally through the system's loader. Its ABI major is checked before anything else
is bound: a library of another ABI, or one missing a function of the table, is refused with an
ImportError that says which file was tried. Every exported function of ``include/mrcrash.h`` has
exactly one entry in ``PROTOTYPES``; handles are pointers to empty Structures, so that a handle of
one kind cannot be passed where another is expected, and only the size-versioned options structs
are mirrored. Nothing here is public: the wrappers in the sibling modules are the interface.
"""

import ctypes
import ctypes.util
import os
import sys
from ctypes import (CFUNCTYPE, POINTER, Structure, c_char_p, c_double, c_int, c_int64, c_size_t,
                    c_void_p)

#: The ABI major this binding is written against (MRC_ABI_VERSION of the header).
ABI_VERSION = 1


# ---- handles: opaque C structs, seen from Python as pointers to empty Structures ----------------
class MraStruct(Structure):
    """struct mrc_mra (opaque)."""
    _fields_ = []


class NetStruct(Structure):
    """struct mrc_net (opaque)."""
    _fields_ = []


class OdeStruct(Structure):
    """struct mrc_ode (opaque)."""
    _fields_ = []


class ResultStruct(Structure):
    """struct mrc_result (opaque)."""
    _fields_ = []


class PulseStruct(Structure):
    """struct mrc_pulse (opaque)."""
class BatchStruct(Structure):
    """struct mrc_batch (opaque)."""
    _fields_ = []


MraPtr = POINTER(MraStruct)
NetPtr = POINTER(NetStruct)
OdePtr = POINTER(OdeStruct)
ResultPtr = POINTER(ResultStruct)
PulsePtr = POINTER(PulseStruct)
BatchPtr = POINTER(BatchStruct)


# ---- the size-versioned options structs, field for field as in the header ----------------------
class OdeOptions(Structure):
    """struct mrc_ode_options."""
    _fields_ = [
        ("size", c_size_t),
        ("method", c_int),
        ("rtol", c_double),
        ("atol", c_double),
        ("h", c_double),
        ("hmin", c_double),
        ("hmax", c_double),
        ("max_steps", c_int64),
    ]


DoublePtr = POINTER(c_double)
#: int (*mrc_monitor_fn)(double t, const double *y, const double *x, const double *v,
#:                       const double *a, const double *d, const double *ddot, const double *f,
#:                       double *g, void *user)
MONITOR_FN = CFUNCTYPE(c_int, c_double, DoublePtr, DoublePtr, DoublePtr, DoublePtr, DoublePtr,
                       DoublePtr, DoublePtr, DoublePtr, c_void_p)


class SimOptions(Structure):
    """struct mrc_sim_options."""
    _fields_ = [
        ("size", c_size_t),
        ("ode", OdeOptions),
        ("t_end", c_double),
        ("sample_dt", c_double),
        ("peaks", c_int64),
        ("formulation", c_int),
        ("n_monitors", c_size_t),
        ("monitor", MONITOR_FN),
        ("monitor_user", c_void_p),
    ]


class ModelOptions(Structure):
    """struct mrc_model_options."""
    _fields_ = [
        ("size", c_size_t),
        ("speed", c_double),
        ("voltage", c_double),
        ("mra_count", c_int),
        ("u0", c_double),
        ("x0", c_double),
        ("mra", MraPtr),
        ("m", c_double),
        ("k2", c_double),
        ("c2", c_double),
        ("m1", c_double),
        ("m2", c_double),
        ("k3", c_double),
        ("c3", c_double),
        ("k4", c_double),
        ("c4", c_double),
        ("occupant", c_int),
        ("occupant_mass", c_double),
        ("belt_slack", c_double),
        ("belt_k", c_double),
        ("belt_c", c_double),
        ("barrier_contact", c_int),
    ]


# ---- callback types (MONITOR_FN is above, with the struct that holds it) ----------------------
#: int (*mrc_rhs_fn)(double t, const double *y, double *dydt, void *user)
RHS_FN = CFUNCTYPE(c_int, c_double, DoublePtr, DoublePtr, c_void_p)
#: int (*mrc_voltage_fn)(double t, size_t n_nodes, const double *x, const double *v,
#:                       double *volts, void *user)
VOLTAGE_FN = CFUNCTYPE(c_int, c_double, c_size_t, DoublePtr, DoublePtr, DoublePtr, c_void_p)
#: int (*mrc_jac_fn)(double t, const double *y, const double *f, double *dfdy, double *dfdt,
#:                   void *user)
JAC_FN = CFUNCTYPE(c_int, c_double, DoublePtr, DoublePtr, DoublePtr, DoublePtr, c_void_p)
#: int (*mrc_scalar_fn)(double t, double *value, void *user)
SCALAR_FN = CFUNCTYPE(c_int, c_double, DoublePtr, c_void_p)

# Argument type shorthands of the table. The allocator is never needed from Python: always None.
_i, _d, _z, _s = c_int, c_double, c_size_t, c_char_p
_pi, _pd, _pz, _p64 = POINTER(c_int), DoublePtr, POINTER(c_size_t), POINTER(c_int64)
_alloc = c_void_p

#: name -> (restype, argtypes), one entry for every MRC_API function of the header, in its order.
PROTOTYPES = {
    # versions and status codes
    "mrc_version_string": (_s, []),
    "mrc_version_number": (_i, []),
    "mrc_abi_version": (_i, []),
    "mrc_strerror": (_s, [_i]),
    "mrc_status_name": (_s, [_i]),
    # the MRA device
    "mrc_mra_create": (_i, [POINTER(MraPtr), _alloc]),
    "mrc_mra_clone": (_i, [MraPtr, POINTER(MraPtr), _alloc]),
    "mrc_mra_free": (None, [MraPtr]),
    "mrc_mra_errmsg": (_s, [MraPtr]),
    "mrc_mra_param_name": (_s, [_i]),
    "mrc_mra_param_default": (_i, [_i, _pd]),
    "mrc_mra_param_bounds": (_i, [_i, _pd, _pd]),
    "mrc_mra_set": (_i, [MraPtr, _i, _d]),
    "mrc_mra_get": (_i, [MraPtr, _i, _pd]),
    "mrc_mra_set_voltage": (_i, [MraPtr, _d]),
    "mrc_mra_get_voltage": (_i, [MraPtr, _pd]),
    "mrc_mra_get_state": (_i, [MraPtr, _pd]),
    "mrc_mra_set_state": (_i, [MraPtr, _pd]),
    "mrc_mra_reset": (_i, [MraPtr]),
    "mrc_mra_affine": (_i, [MraPtr, _pd, _d, _pd, _pd]),
    "mrc_mra_force": (_i, [MraPtr, _pd, _d, _d, _pd]),
    "mrc_mra_derivs": (_i, [MraPtr, _pd, _d, _d, _pd]),
    "mrc_mra_set_interp": (_i, [MraPtr, _i]),
    "mrc_mra_get_interp": (_i, [MraPtr, _pi]),
    "mrc_mra_set_stroke": (_i, [MraPtr, _d, _d]),
    "mrc_mra_advance": (_i, [MraPtr, _d, _d, _d, _pd]),
    "mrc_mra_time": (_i, [MraPtr, _pd]),
    "mrc_mra_energy": (_i, [MraPtr, _pd]),
    "mrc_mra_get_stroke": (_i, [MraPtr, _pd, _pd]),
    "mrc_mra_stat": (_i, [MraPtr, _i, _p64]),
    # networks
    "mrc_net_create": (_i, [POINTER(NetPtr), _alloc]),
    "mrc_net_free": (None, [NetPtr]),
    "mrc_net_errmsg": (_s, [NetPtr]),
    "mrc_net_add_fixed": (_i, [NetPtr, _d, _pi]),
    "mrc_net_add_mass": (_i, [NetPtr, _d, _d, _d, _pi]),
    "mrc_net_add_massless": (_i, [NetPtr, _d, _pi]),
    "mrc_net_add_spring": (_i, [NetPtr, _i, _i, _d, _d, _pi]),
    "mrc_net_add_dashpot": (_i, [NetPtr, _i, _i, _d, _pi]),
    "mrc_net_add_mra": (_i, [NetPtr, _i, _i, MraPtr, _i, _pi]),
    "mrc_net_add_contact": (_i, [NetPtr, _i, _i, _d, _d, _d, _d, _pi]),
    "mrc_net_add_crush": (_i, [NetPtr, _i, _i, _pd, _pd, _z, _d, _pi]),
    "mrc_net_finalize": (_i, [NetPtr]),
    "mrc_net_node_count": (_i, [NetPtr, _pi]),
    "mrc_net_element_count": (_i, [NetPtr, _pi]),
    "mrc_net_node_kind": (_i, [NetPtr, _i, _pi]),
    "mrc_net_element_kind": (_i, [NetPtr, _i, _pi]),
    "mrc_net_element_nodes": (_i, [NetPtr, _i, _pi, _pi]),
    "mrc_net_mra_count": (_i, [NetPtr, _i, _pi]),
    "mrc_net_set_initial": (_i, [NetPtr, _i, _d, _d]),
    "mrc_net_set_mass": (_i, [NetPtr, _i, _d]),
    "mrc_net_set_coef": (_i, [NetPtr, _i, _d]),
    "mrc_net_set_mra_param": (_i, [NetPtr, _i, _i, _d]),
    "mrc_net_get_mra_param": (_i, [NetPtr, _i, _i, _pd]),
    "mrc_net_set_mra_state": (_i, [NetPtr, _i, _pd]),
    "mrc_net_set_voltage": (_i, [NetPtr, _i, _d]),
    "mrc_net_set_voltage_schedule": (_i, [NetPtr, _i, _pd, _pd, _z]),
    "mrc_net_set_voltage_controller": (_i, [NetPtr, _i, VOLTAGE_FN, c_void_p]),
    "mrc_net_state_size": (_i, [NetPtr, _pz]),
    "mrc_net_state_index": (_i, [NetPtr, _i, _i, _pz]),
    "mrc_net_initial_state": (_i, [NetPtr, _pd, _z]),
    "mrc_net_rhs": (_i, [NetPtr, _d, _pd, _pd]),
    "mrc_net_rhs_callback": (_i, [_d, _pd, _pd, c_void_p]),
    "mrc_net_eval": (_i, [NetPtr, _d, _pd, _pd, _pd, _pd, _pd, _pd, _pd]),
    "mrc_net_get_mass": (_i, [NetPtr, _i, _pd]),
    "mrc_net_get_initial": (_i, [NetPtr, _i, _pd, _pd]),
    "mrc_net_get_coef": (_i, [NetPtr, _i, _pd]),
    "mrc_net_set_d0": (_i, [NetPtr, _i, _d]),
    "mrc_net_get_d0": (_i, [NetPtr, _i, _pd]),
    "mrc_net_voltage_mode": (_i, [NetPtr, _i, _pi]),
    "mrc_net_get_voltage": (_i, [NetPtr, _i, _pd]),
    "mrc_net_get_voltage_schedule": (_i, [NetPtr, _i, _pd, _pd, _z, _pz]),
    "mrc_net_get_mra_state": (_i, [NetPtr, _i, _pd]),
    # generic ODE integrators
    "mrc_ode_options_init": (_i, [POINTER(OdeOptions), _z]),
    "mrc_ode_create": (_i, [POINTER(OdePtr), _z, POINTER(OdeOptions), _alloc]),
    "mrc_ode_free": (None, [OdePtr]),
    "mrc_ode_errmsg": (_s, [OdePtr]),
    "mrc_ode_init": (_i, [OdePtr, RHS_FN, c_void_p, _d, _pd]),
    "mrc_ode_step": (_i, [OdePtr, _d]),
    "mrc_ode_evolve": (_i, [OdePtr, _d, _pd]),
    "mrc_ode_dense": (_i, [OdePtr, _d, _pd]),
    "mrc_ode_time": (_i, [OdePtr, _pd]),
    "mrc_ode_state": (_i, [OdePtr, _pd]),
    "mrc_ode_last_step": (_i, [OdePtr, _pd, _pd, _pd]),
    "mrc_ode_set_jacobian": (_i, [OdePtr, JAC_FN, c_void_p]),
    "mrc_ode_stat": (_i, [OdePtr, _i, _p64]),
    # runs and results
    "mrc_sim_options_init": (_i, [POINTER(SimOptions), _z]),
    "mrc_sim_run": (_i, [NetPtr, POINTER(SimOptions), POINTER(ResultPtr)]),
    "mrc_result_free": (None, [ResultPtr]),
    "mrc_result_sample_count": (_i, [ResultPtr, _pz]),
    "mrc_result_node_count": (_i, [ResultPtr, _pi]),
    "mrc_result_element_count": (_i, [ResultPtr, _pi]),
    "mrc_result_state_size": (_i, [ResultPtr, _pz]),
    "mrc_result_stat": (_i, [ResultPtr, _i, _p64]),
    "mrc_result_series": (_i, [ResultPtr, _i, _i, _pd, _z]),
    "mrc_result_peak": (_i, [ResultPtr, _i, _i, _pd, _pd]),
    "mrc_result_final_state": (_i, [ResultPtr, _pd, _z]),
    "mrc_result_monitor_count": (_i, [ResultPtr, _pz]),
    "mrc_result_monitor": (_i, [ResultPtr, _z, _i, _pd, _pd]),
    "mrc_result_monitor_crossings": (_i, [ResultPtr, _z, _pd, _pi, _z, _pz]),
    "mrc_result_work_energy": (_i, [ResultPtr, _pd, _pd, _pd]),
    "mrc_result_element_events": (_i, [ResultPtr, _i, _pd, _pi, _pd, _z, _pz]),
    # the paper's models
    "mrc_model_options_init": (_i, [POINTER(ModelOptions), _z]),
    "mrc_model_name": (_s, [_i]),
    "mrc_model_build": (_i, [_i, POINTER(ModelOptions), _alloc, POINTER(NetPtr)]),
    "mrc_model_role_id": (_i, [_i, _i, _pi]),
    "mrc_model_check": (_i, [_i, POINTER(ModelOptions), c_char_p, _z]),
    # weighted product method
    "mrc_wpm": (_i, [_z, _z, _pd, _pd, _pi, _pd, _pd, _pd]),
    "mrc_maximize": (_i, [SCALAR_FN, c_void_p, _d, _d, _d, _d, _pd, _pd]),
    # crash severity
    "mrc_pulse_create": (_i, [POINTER(PulsePtr), _alloc]),
    "mrc_pulse_free": (None, [PulsePtr]),
    "mrc_pulse_errmsg": (_s, [PulsePtr]),
    "mrc_pulse_set": (_i, [PulsePtr, _pd, _pd, _z, _d]),
    "mrc_pulse_set_axis": (_i, [PulsePtr, _i, _pd, _z]),
    "mrc_pulse_size": (_i, [PulsePtr, _pz]),
    "mrc_pulse_channel": (_i, [PulsePtr, _i, _pd, _z]),
    "mrc_pulse_filter": (_i, [PulsePtr, _d]),
    "mrc_pulse_run": (_i, [PulsePtr, NetPtr, POINTER(SimOptions), _i, POINTER(ResultPtr)]),
    "mrc_pulse_asi": (_i, [PulsePtr, _pd, _pd]),
    "mrc_pulse_thiv": (_i, [PulsePtr, _pd, _pd]),
    "mrc_pulse_phd": (_i, [PulsePtr, _pd, _pd]),
    "mrc_pulse_olc": (_i, [PulsePtr, _pd, _pd, _pd]),
    "mrc_pulse_hic": (_i, [PulsePtr, _d, _pd, _pd, _pd]),
    "mrc_pulse_delta_v": (_i, [PulsePtr, _pd, _pd]),
    "mrc_pulse_max_decel": (_i, [PulsePtr, _pd, _pd]),
    "mrc_pulse_crush": (_i, [PulsePtr, _pd, _pd]),
    "mrc_pulse_rebound": (_i, [PulsePtr, _pd, _pd]),
    "mrc_cfc_filter": (_i, [_pd, _pd, _z, _d, _pd]),
    # batch runs
    "mrc_batch_create": (_i, [NetPtr, POINTER(SimOptions), POINTER(BatchPtr)]),
    "mrc_batch_free": (None, [BatchPtr]),
    "mrc_batch_errmsg": (_s, [BatchPtr]),
    "mrc_batch_add_input": (_i, [BatchPtr, _i, _i, _i, _pz]),
    "mrc_batch_add_output": (_i, [BatchPtr, _i, _i, _i, _pz]),
    "mrc_batch_input_count": (_i, [BatchPtr, _pz]),
    "mrc_batch_output_count": (_i, [BatchPtr, _pz]),
    "mrc_batch_run": (_i, [BatchPtr, _z, _pd, _z, _pd, _z, _pi, _pz]),
}


def _library_file_names():
    """File names of the shared library on this platform, the ABI-versioned one first."""
    if sys.platform == "win32":
        return ["mrcrash-%d.dll" % ABI_VERSION, "mrcrash.dll", "libmrcrash.dll"]
    if sys.platform == "darwin":
        return ["libmrcrash.%d.dylib" % ABI_VERSION, "libmrcrash.dylib"]
    return ["libmrcrash.so.%d" % ABI_VERSION, "libmrcrash.so"]


def _candidates():
    """(how it was found, path or loader name) in lookup order."""
    env = os.environ.get("MRCRASH_LIBRARY")
    if env:
        # An explicit choice is final: falling back silently would hide a wrong setting.
        yield "MRCRASH_LIBRARY", env
        return
    here = os.path.dirname(os.path.abspath(__file__))
    build = os.path.join(os.path.dirname(os.path.dirname(here)), "build")
    for folder, how in ((here, "next to the package"), (build, "build tree")):
        for name in _library_file_names():
            path = os.path.join(folder, name)
            if os.path.exists(path):
                yield how, path
    found = ctypes.util.find_library("mrcrash")
    if found:
        yield "system loader", found
    # find_library may not search LD_LIBRARY_PATH-like settings everywhere; let the loader try.
    for name in _library_file_names():
        yield "system loader", name


def _bind(lib, path):
    missing = []
    for name, (restype, argtypes) in PROTOTYPES.items():
        try:
            fn = getattr(lib, name)
        except AttributeError:
            missing.append(name)
            continue
        fn.restype = restype
        fn.argtypes = argtypes
    if missing:
        raise ImportError("mrcrash: the library %s lacks %d function(s) this binding needs: %s"
                          % (path, len(missing), ", ".join(missing)))


def load():
    """Finds, checks and binds the library. Returns (ctypes library, path it was loaded from)."""
    tried = []
    for how, path in _candidates():
        try:
            lib = ctypes.CDLL(path)
        except OSError as exc:
            tried.append("%s (%s): %s" % (path, how, exc))
            continue
        try:
            abi_fn = lib.mrc_abi_version
        except AttributeError:
            raise ImportError("mrcrash: %s (%s) is not an mrcrash library (no mrc_abi_version)"
                              % (path, how)) from None
        abi_fn.restype = c_int
        abi_fn.argtypes = []
        abi = abi_fn()
        if abi != ABI_VERSION:
            raise ImportError("mrcrash: %s (%s) has ABI version %d, but this binding needs ABI "
                              "version %d; rebuild the library or install the matching binding"
                              % (path, how, abi, ABI_VERSION))
        _bind(lib, path)
        return lib, path
    raise ImportError("mrcrash: shared library not found. Build it (cmake -S . -B build && cmake "
                      "--build build) or set MRCRASH_LIBRARY to its path. Tried:\n  "
                      + "\n  ".join(tried))


lib, path = load()


def text(raw):
    """A C string returned by the library as str (None stays None)."""
    return None if raw is None else raw.decode("utf-8", "replace")
