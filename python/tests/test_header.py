"""The binding against the public header: one prototype for every exported function, with the
C types of the declaration; the mirrored options structs field for field; every pinned enum value;
the status map; the version macros."""

import ctypes
import os
import re
from ctypes import POINTER, c_char_p, c_double, c_int, c_int64, c_size_t, c_void_p

import mrcrash
from mrcrash import _lib

from support import (Case, REPO, header_define, header_enum_values, header_functions,
                     header_struct_fields, header_text)

# How each C type of the header is seen through ctypes. The allocator is always passed as None.
CTYPE_OF = {
    "void": None,
    "int": c_int,
    "double": c_double,
    "size_t": c_size_t,
    "const char *": c_char_p,
    "char *": c_char_p,
    "void *": c_void_p,
    "double *": POINTER(c_double),
    "const double *": POINTER(c_double),
    "int *": POINTER(c_int),
    "const int *": POINTER(c_int),
    "size_t *": POINTER(c_size_t),
    "int64_t *": POINTER(c_int64),
    "const mrc_allocator *": c_void_p,
    "mrc_rhs_fn": _lib.RHS_FN,
    "mrc_voltage_fn": _lib.VOLTAGE_FN,
    "mrc_jac_fn": _lib.JAC_FN,
    "mrc_scalar_fn": _lib.SCALAR_FN,
    "mrc_ode_options *": POINTER(_lib.OdeOptions),
    "const mrc_ode_options *": POINTER(_lib.OdeOptions),
    "mrc_sim_options *": POINTER(_lib.SimOptions),
    "const mrc_sim_options *": POINTER(_lib.SimOptions),
    "mrc_model_options *": POINTER(_lib.ModelOptions),
    "const mrc_model_options *": POINTER(_lib.ModelOptions),
}
for _c, _py in (("mrc_mra", _lib.MraPtr), ("mrc_net", _lib.NetPtr), ("mrc_ode", _lib.OdePtr),
                ("mrc_result", _lib.ResultPtr), ("mrc_pulse", _lib.PulsePtr), ("mrc_batch", _lib.BatchPtr)):
    CTYPE_OF[_c + " *"] = _py
    CTYPE_OF["const " + _c + " *"] = _py
    CTYPE_OF[_c + " **"] = POINTER(_py)


class PrototypeTable(Case):
    def test_covers_exactly_the_header(self):
        declared = set(header_functions())
        self.assertGreater(len(declared), 80)  # the parser found the declarations
        self.assertEqual(set(_lib.PROTOTYPES) - declared, set(), "in the table, not the header")
        self.assertEqual(declared - set(_lib.PROTOTYPES), set(), "in the header, not the table")

    def test_types_follow_the_declarations(self):
        for name, (ret, params) in header_functions().items():
            restype, argtypes = _lib.PROTOTYPES[name]
            self.assertIn(ret, CTYPE_OF, "%s returns an unmapped type" % name)
            self.assertIs(restype, CTYPE_OF[ret], "%s: return type %s" % (name, ret))
            self.assertEqual(len(argtypes), len(params), "%s: parameter count" % name)
            for i, (p, a) in enumerate(zip(params, argtypes)):
                self.assertIn(p, CTYPE_OF, "%s: parameter %d has unmapped type %s" % (name, i, p))
                self.assertIs(a, CTYPE_OF[p], "%s: parameter %d (%s)" % (name, i, p))

    def test_loaded_functions_carry_the_table(self):
        for name, (restype, argtypes) in _lib.PROTOTYPES.items():
            fn = getattr(_lib.lib, name)
            self.assertIs(fn.restype, restype, name)
            self.assertEqual(list(fn.argtypes), list(argtypes), name)

    def test_library_exports_only_mrc_names(self):
        # Everything the binding binds is mrc_*; the table is the whole interface.
        self.assertEqual([n for n in _lib.PROTOTYPES if not n.startswith("mrc_")], [])


class MirroredStructs(Case):
    def test_fields_in_header_order(self):
        for cname, py in (("mrc_ode_options", _lib.OdeOptions),
                          ("mrc_sim_options", _lib.SimOptions),
                          ("mrc_model_options", _lib.ModelOptions)):
            self.assertEqual([f for f, _ in py._fields_], header_struct_fields(cname), cname)

    def test_library_accepts_the_sizes(self):
        for init, py in ((_lib.lib.mrc_ode_options_init, _lib.OdeOptions),
                         (_lib.lib.mrc_sim_options_init, _lib.SimOptions),
                         (_lib.lib.mrc_model_options_init, _lib.ModelOptions)):
            o = py()
            self.assertEqual(init(ctypes.byref(o), ctypes.sizeof(o)), 0, py.__name__)
            self.assertEqual(o.size, ctypes.sizeof(o))

    def test_defaults_land_in_the_right_fields(self):
        # A shifted field would read garbage: the documented defaults pin the layout.
        o = _lib.SimOptions()
        _lib.lib.mrc_sim_options_init(ctypes.byref(o), ctypes.sizeof(o))
        self.assertEqual(o.ode.size, ctypes.sizeof(_lib.OdeOptions))
        self.assertEqual(o.ode.method, 2)
        self.assertEqual(o.ode.rtol, 1e-6)
        self.assertEqual(o.ode.atol, 1e-9)
        self.assertEqual(o.ode.max_steps, 10000000)
        self.assertEqual(o.t_end, 1.0)
        self.assertEqual(o.sample_dt, 1e-3)
        m = _lib.ModelOptions()
        _lib.lib.mrc_model_options_init(ctypes.byref(m), ctypes.sizeof(m))
        self.assertClose(m.speed, 35 / 3.6, 1e-4)
        self.assertEqual(m.voltage, 2.25)
        self.assertEqual(m.mra_count, 2)
        self.assertEqual(m.u0, 0.0)
        self.assertEqual(m.x0, 0.143)
        self.assertFalse(m.mra)
        self.assertEqual((m.m, m.k2, m.c2), (873.0, 344150.0, 2427.0))
        self.assertEqual((m.m1, m.m2), (582.0, 291.0))
        self.assertEqual((m.k3, m.c3, m.k4, m.c4), (74681.0, 18176.0, 45821.0, 11196.0))

    def test_bad_size_is_refused(self):
        o = _lib.OdeOptions()
        self.assertEqual(_lib.lib.mrc_ode_options_init(ctypes.byref(o), 3), mrcrash.Status.ERR_SIZE)


class PinnedEnums(Case):
    def check(self, py_enum, prefix, drop=("COUNT",)):
        values = {k: v for k, v in header_enum_values(prefix).items() if k not in drop}
        self.assertEqual({m.name: int(m) for m in py_enum}, values, prefix)

    def test_enums(self):
        self.check(mrcrash.Method, "METHOD_")
        self.check(mrcrash.Interp, "INTERP_")
        self.check(mrcrash.NodeKind, "NODE_")
        self.check(mrcrash.ElementKind, "ELEMENT_")
        self.check(mrcrash.StateVar, "VAR_")
        self.check(mrcrash.Stat, "STAT_")
        self.check(mrcrash.Series, "SERIES_")
        self.check(mrcrash.Peak, "PEAK_")
        self.check(mrcrash.Role, "ROLE_")
        self.check(mrcrash.Sense, "WPM_")

    def test_mra_parameter_names_follow_the_keys(self):
        keys = {k: v for k, v in header_enum_values("MRA_").items()
                if not k.startswith("STATE_") and k != "PARAM_COUNT"}
        self.assertEqual(len(mrcrash.PARAM_NAMES), header_enum_values("MRA_")["PARAM_COUNT"])
        self.assertEqual({n.upper(): i for i, n in enumerate(mrcrash.PARAM_NAMES)}, keys)

    def test_models_follow_the_ids(self):
        ids = {k: v for k, v in header_enum_values("MODEL_").items() if k != "COUNT"}
        self.assertEqual(len(mrcrash.MODEL_NAMES), header_enum_values("MODEL_")["COUNT"])
        self.assertEqual({n.upper(): i for i, n in enumerate(mrcrash.MODEL_NAMES)}, ids)

    def test_status_map(self):
        src = header_text()
        listed = {m.group(1): int(m.group(2))
                  for m in re.finditer(r"X\((MRC_\w+),\s*(-?\d+),", src)}
        self.assertEqual({"MRC_" + s.name: int(s) for s in mrcrash.Status}, listed)
        for name, code in listed.items():
            self.assertEqual(mrcrash.status_name(code), name)
            self.assertTrue(mrcrash.strerror(code))
        self.assertIsNone(mrcrash.status_name(1))


class Versions(Case):
    def test_version_is_the_header_one(self):
        v = tuple(header_define("MRC_VERSION_" + p) for p in ("MAJOR", "MINOR", "PATCH"))
        self.assertEqual(mrcrash.version_info, v)
        self.assertEqual(mrcrash.__version__, "%d.%d.%d" % v)
        self.assertEqual(_lib.lib.mrc_version_number(), v[0] * 10000 + v[1] * 100 + v[2])
        self.assertEqual(mrcrash.ABI_VERSION, header_define("MRC_ABI_VERSION"))

    def test_package_metadata_version(self):
        path = os.path.join(REPO, "python", "pyproject.toml")
        if not os.path.exists(path):
            self.skipTest("pyproject.toml not at hand")
        with open(path, encoding="utf-8") as f:
            m = re.search(r'^version\s*=\s*"([^"]+)"', f.read(), flags=re.M)
        self.assertEqual(m.group(1), mrcrash.__version__)
