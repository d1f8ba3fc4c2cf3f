"""The paper's eight vehicle models, built by the library from primitive network elements.

``build_model("2dof_integrated_m1", speed=kmh(35), voltage=2.25)`` returns a finalised ``Model``,
a ``Network`` that also knows which of its nodes is the occupant cabin, the front mass, the barrier
and the series node, and which element is the MRA element. The keyword arguments are the fields of
``mrc_model_options`` (SI units: speed in m/s, masses in kg, k in N/m, c in N s/m); those left as
None keep the library's defaults, which are the paper's (``model_defaults()`` lists them). Models
are named as the library names them (``MODEL_NAMES``) or given by their pinned integer id.
"""

from ctypes import byref, c_int, create_string_buffer, sizeof

from ._core import MrcrashError, Role, Status, check, enum_value, lib, text
from ._lib import ModelOptions, NetPtr
from .mra import MRA
from .network import Network


def _model_names():
    names = []
    while True:
        name = text(lib.mrc_model_name(len(names)))
        if name is None:
            return tuple(names)
        names.append(name)


#: Model names in id order ("1dof_base", ..., "2dof_extended_m2").
MODEL_NAMES = _model_names()

#: Option names of build_model, in the order of mrc_model_options.
OPTION_NAMES = tuple(name for name, _ in ModelOptions._fields_ if name not in ("size", "mra"))

#: The paper's 9.81 m/s^2, with which its decelerations in g are printed.
G = 9.81


def kmh(speed_kmh):
    """A speed in km/h as m/s."""
    return speed_kmh / 3.6


def model_id(model):
    """The pinned id of a model given by name or id."""
    if isinstance(model, str):
        try:
            return MODEL_NAMES.index(model.lower())
        except ValueError:
            raise ValueError("unknown model %r; one of %s"
                             % (model, ", ".join(MODEL_NAMES))) from None
    return int(model)


def model_name(model):
    """The library's name of a model given by id or name."""
    ident = model_id(model)
    name = text(lib.mrc_model_name(ident))
    if name is None:
        raise MrcrashError(Status.ERR_MODEL, "no model with id %d" % ident)
    return name


def role_id(model, role):
    """The node or element id that plays a Role in a model, or None if the model has none."""
    ident = c_int()
    code = lib.mrc_model_role_id(model_id(model), enum_value(Role, role, "role"), byref(ident))
    if code == Status.ERR_MODEL and model_id(model) in range(len(MODEL_NAMES)):
        return None
    check(code)
    return ident.value


def model_options(**options):
    """A filled ``mrc_model_options`` struct: defaults, overridden by non-None keywords."""
    o = ModelOptions()
    check(lib.mrc_model_options_init(byref(o), sizeof(o)))
    for name, value in options.items():
        if value is None:
            continue
        if name == "mra":
            if not isinstance(value, MRA):
                raise TypeError("mra must be an MRA, not %s" % type(value).__name__)
            o.mra = value._h
        elif name in OPTION_NAMES:
            setattr(o, name, value)
        else:
            raise TypeError("unknown model option %r; options are %s"
                            % (name, ", ".join(OPTION_NAMES + ("mra",))))
    return o


def model_defaults():
    """The library's default model options as a {name: value} dict (SI units)."""
    o = model_options()
    return {name: getattr(o, name) for name in OPTION_NAMES}


class Model(Network):
    """A finalised network of one of the paper's models, with its roles as attributes.

    ``occupant``, ``front`` and ``barrier`` are node ids (for 1-DoF models ``occupant`` and
    ``front`` are both the mass M), ``series`` the massless series node of extended models and
    ``mra`` the MRA element (None where the model has none). ``options`` holds the option values
    the model was built with.
    """

    _kind = "model network"

    def __init__(self, ptr, model, options):
        super().__init__(_ptr=ptr, _finalized=True)
        self.model = model
        self.name = model_name(model)
        self.options = options
        self.occupant = role_id(model, Role.OCCUPANT)
        self.front = role_id(model, Role.FRONT)
        self.barrier = role_id(model, Role.BARRIER)
        self.mra = role_id(model, Role.MRA)
        self.series = role_id(model, Role.SERIES)
        # with the occupant option: the belted occupant (node) and its belt (contact element)
        belted = bool(options.get("occupant"))
        self.belted = role_id(model, Role.BELTED) if belted else None
        self.belt = role_id(model, Role.BELT) if belted else None

    def __repr__(self):
        if self.closed:
            return "<Model %s (closed)>" % self.name
        return "<Model %s: %d nodes, %d elements>" % (
            self.name, self.node_count, self.element_count)


def _why(ident, o):
    """The library's reason why building model ``ident`` with options ``o`` fails (or "")."""
    msg = create_string_buffer(256)
    lib.mrc_model_check(ident, byref(o), msg, len(msg))
    return text(msg.value) or None


def check_model(model, **options):
    """None if ``build_model(model, **options)`` would succeed; otherwise the MrcrashError it
    would raise (status and the library's message naming the field or element at fault)."""
    ident = model_id(model)
    o = model_options(**options)
    msg = create_string_buffer(256)
    code = lib.mrc_model_check(ident, byref(o), msg, len(msg))
    return MrcrashError(code, text(msg.value) or None) if code < 0 else None


def build_model(model, *, speed=None, voltage=None, mra_count=None, u0=None, x0=None, mra=None,
                **structure):
    """Builds one of the paper's models as a finalised Model.

    ``model`` is a name of MODEL_NAMES or an id; ``speed`` is the impact speed (m/s, see kmh),
    ``voltage`` the commanded MRA voltage (V), ``mra_count`` the devices per MRA element, ``u0`` the
    filtered voltage at impact (V), ``x0`` the accumulator offset of eq 1 (m), ``mra`` an MRA whose
    other parameters are used, and the remaining keywords (m, k2, c2, m1, m2, k3, c3, k4, c4) the
    structure; ``occupant=1`` (with occupant_mass, belt_slack, belt_k, belt_c) adds a belted
    occupant (``Model.belted``, its belt ``Model.belt``) and ``barrier_contact=1`` joins the
    barrier by contact instead of a bond. A bad option raises MrcrashError (MRC_ERR_VALUE) whose message names the field, a
    bad model MRC_ERR_MODEL; see ``check_model``.
    """
    ident = model_id(model)
    o = model_options(speed=speed, voltage=voltage, mra_count=mra_count, u0=u0, x0=x0, mra=mra,
                      **structure)
    out = NetPtr()
    code = lib.mrc_model_build(ident, byref(o), None, byref(out))
    if code < 0:
        if out:  # the contract says NULL on failure; never leak if it is not
            lib.mrc_net_free(out)
        check(code, _why(ident, o))
    used = {name: getattr(o, name) for name in OPTION_NAMES}
    return Model(out, ident, used)
