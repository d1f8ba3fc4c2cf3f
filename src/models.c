/* models.c -- the paper's eight vehicle crash models (its Tables 3 and 6): the 1-DoF Kelvin-Voigt
 * vehicle and the 2-DoF front-mass/cabin vehicle, each bare, with two MRAs in parallel with a
 * structure ("integrated") or in series with it through a massless node ("extended"). Every model
 * is assembled from nodes and elements through the public network API only, so nothing here
 * knows the paper's equations (8)-(15): they are consequences of the topology. A crash is a free
 * damped vibration: every node starts at x = 0, every mass with the impact speed toward the fixed
 * barrier, every MRA with y = z = 0 and the filtered voltage u(0) of the options. Nodes and
 * elements are created in one fixed order (documented at mrc_model_build in the header), which
 * makes mrc_model_role_id a pure function of (model, role). */
#include "internal.h"

#include <stddef.h>
#include <stdio.h>
#include <string.h>

static const char *const model_names[MRC_MODEL_COUNT] = {
    "1dof_base",          "1dof_integrated",  "1dof_extended",      "2dof_base",
    "2dof_integrated_m1", "2dof_extended_m1", "2dof_integrated_m2", "2dof_extended_m2"};

/* Where a model places its MRA element. */
typedef enum model_mra_place {
  MODEL_PLACE_NONE = 0,       /* base model */
  MODEL_PLACE_PARALLEL_FRONT, /* beside the barrier-side structure (k2|c2 or k3|c3) */
  MODEL_PLACE_SERIES_FRONT,   /* in series with the barrier-side structure */
  MODEL_PLACE_PARALLEL_CABIN, /* beside the M1-M2 structure k4|c4 */
  MODEL_PLACE_SERIES_CABIN    /* in series with the M1-M2 structure */
} model_mra_place;

static int model_dof(int model) { return model <= MRC_MODEL_1DOF_EXTENDED ? 1 : 2; }

static model_mra_place model_place(int model) {
  switch (model) {
  case MRC_MODEL_1DOF_INTEGRATED:
  case MRC_MODEL_2DOF_INTEGRATED_M1:
    return MODEL_PLACE_PARALLEL_FRONT;
  case MRC_MODEL_1DOF_EXTENDED:
  case MRC_MODEL_2DOF_EXTENDED_M1:
    return MODEL_PLACE_SERIES_FRONT;
  case MRC_MODEL_2DOF_INTEGRATED_M2:
    return MODEL_PLACE_PARALLEL_CABIN;
  case MRC_MODEL_2DOF_EXTENDED_M2:
    return MODEL_PLACE_SERIES_CABIN;
  default:
    return MODEL_PLACE_NONE;
  }
}

/* Options structs only grow (fields are appended): a caller compiled against a later header passes
 * a larger size, whose fields beyond this version's are left to it. This version is the first. */
#define MODEL_OPTIONS_V1_SIZE (offsetof(mrc_model_options, c4) + sizeof(double))

static void model_defaults(mrc_model_options *o) {
  double x0 = 0.0;
  memset(o, 0, sizeof *o);
  o->size = sizeof *o;
  o->speed = 35.0 / 3.6;
  o->voltage = 2.25;
  o->mra_count = 2;
  o->u0 = 0.0;
  (void)mrc_mra_param_default(MRC_MRA_X0, &x0);
  o->x0 = x0;
  o->mra = NULL;
  /* Table 4 (1-DoF) and Table 5 (2-DoF). */
  o->m = 873.0;
  o->k2 = 344150.0;
  o->c2 = 2427.0;
  o->m1 = 582.0;
  o->m2 = 291.0;
  o->k3 = 74681.0;
  o->c3 = 18176.0;
  o->k4 = 45821.0;
  o->c4 = 11196.0;
  o->occupant = 0;
  o->occupant_mass = 75.0;
  o->belt_slack = 0.02;
  o->belt_k = 1e5;
  o->belt_c = 2e3;
  o->barrier_contact = 0;
}

int mrc_model_options_init(mrc_model_options *o, size_t size) {
  mrc_model_options d;
  model_defaults(&d);
  return mrc__options_init(o, size, &d, sizeof d, MODEL_OPTIONS_V1_SIZE);
}

const char *mrc_model_name(int model) {
  if (model < 0 || model >= MRC_MODEL_COUNT)
    return NULL;
  return model_names[model];
}

int mrc_model_role_id(int model, int role, int *id) {
  const int dof = (model >= 0 && model < MRC_MODEL_COUNT) ? model_dof(model) : 0;
  const model_mra_place place = dof ? model_place(model) : MODEL_PLACE_NONE;
  if (id == NULL)
    return MRC_ERR_NULL;
  if (dof == 0)
    return MRC_ERR_MODEL;
  switch (role) {
  case MRC_ROLE_BARRIER:
    *id = 0;
    return MRC_OK;
  case MRC_ROLE_FRONT:
    *id = 1;
    return MRC_OK;
  case MRC_ROLE_OCCUPANT:
    *id = dof == 1 ? 1 : 2;
    return MRC_OK;
  case MRC_ROLE_MRA:
    if (place == MODEL_PLACE_NONE)
      return MRC_ERR_MODEL;
    *id = dof == 1 ? 2 : 4;
    return MRC_OK;
  case MRC_ROLE_BELTED:
    *id = (dof == 1 ? 2 : 3) + (place == MODEL_PLACE_SERIES_FRONT || place == MODEL_PLACE_SERIES_CABIN);
    return MRC_OK;
  case MRC_ROLE_BELT:
    *id = (dof == 1 ? 2 : 4) + (place != MODEL_PLACE_NONE);
    return MRC_OK;
  case MRC_ROLE_SERIES:
    if (place != MODEL_PLACE_SERIES_FRONT && place != MODEL_PLACE_SERIES_CABIN)
      return MRC_ERR_MODEL;
    *id = dof == 1 ? 2 : 3;
    return MRC_OK;
  default:
    return MRC_ERR_MODEL;
  }
}

/* The checked double fields: name, unit, offset, and whether 0 is allowed. */
typedef struct model_field {
  const char *name, *unit;
  size_t offset;
  int zero_ok;
} model_field;

static const model_field model_fields[] = {
    {"speed", "m/s", offsetof(mrc_model_options, speed), 0},   {"voltage", "V", offsetof(mrc_model_options, voltage), 1},
    {"u0", "V", offsetof(mrc_model_options, u0), 1},           {"m", "kg", offsetof(mrc_model_options, m), 0},
    {"m1", "kg", offsetof(mrc_model_options, m1), 0},          {"m2", "kg", offsetof(mrc_model_options, m2), 0},
    {"k2", "N/m", offsetof(mrc_model_options, k2), 1},         {"c2", "N s/m", offsetof(mrc_model_options, c2), 1},
    {"k3", "N/m", offsetof(mrc_model_options, k3), 1},         {"c3", "N s/m", offsetof(mrc_model_options, c3), 1},
    {"k4", "N/m", offsetof(mrc_model_options, k4), 1},         {"c4", "N s/m", offsetof(mrc_model_options, c4), 1},
    {"occupant_mass", "kg", offsetof(mrc_model_options, occupant_mass), 0},
    {"belt_slack", "m", offsetof(mrc_model_options, belt_slack), 1},
    {"belt_k", "N/m", offsetof(mrc_model_options, belt_k), 0},
    {"belt_c", "N s/m", offsetof(mrc_model_options, belt_c), 1},
};

/* Every field is checked, whichever model is built, so one options struct is valid for all. The
 * message (err, MRC_ERRMSG_CAP bytes) names the first field at fault. */
static int model_check_options(const mrc_model_options *o, char *err) {
  size_t i;
  for (i = 0; i < sizeof model_fields / sizeof *model_fields; i++) {
    const model_field *f = &model_fields[i];
    const double x = *(const double *)(const void *)((const char *)o + f->offset);
    if (!(mrc__finite(x) && (x > 0.0 || (f->zero_ok && x == 0.0))))
      return mrc__fail(err, MRC_ERR_VALUE, "mrc_model_options.%s = %g %s must be finite and %s", f->name, x, f->unit,
                       f->zero_ok ? ">= 0" : "> 0");
  }
  if (!mrc__finite(o->x0))
    return mrc__fail(err, MRC_ERR_VALUE, "mrc_model_options.x0 = %g m must be finite", o->x0);
  if (o->mra_count < 1)
    return mrc__fail(err, MRC_ERR_VALUE, "mrc_model_options.mra_count = %d must be >= 1", o->mra_count);
  return MRC_OK;
}

/* The device every MRA element copies: Table 2 or the caller's parameters, then the options'
 * accumulator offset, commanded voltage and initial state (y, z, u) = (0, 0, u0). */
static int model_make_device(const mrc_model_options *o, const mrc_allocator *alloc, mrc_mra **out, char *err) {
  mrc_mra *dev = NULL;
  double state[MRC_MRA_STATE_COUNT];
  int rc = o->mra != NULL ? mrc_mra_clone(o->mra, &dev, alloc) : mrc_mra_create(&dev, alloc);
  if (rc != MRC_OK)
    return mrc__fail(err, rc, "the MRA device of the model");
  state[MRC_MRA_STATE_Y] = 0.0;
  state[MRC_MRA_STATE_Z] = 0.0;
  state[MRC_MRA_STATE_U] = o->u0;
  rc = mrc_mra_set(dev, MRC_MRA_X0, o->x0);
  if (rc == MRC_OK)
    rc = mrc_mra_set_voltage(dev, o->voltage);
  if (rc == MRC_OK)
    rc = mrc_mra_set_state(dev, state);
  if (rc != MRC_OK) {
    snprintf(err, MRC_ERRMSG_CAP, "%s", mrc_mra_errmsg(dev));
    mrc_mra_free(dev);
    return rc;
  }
  *out = dev;
  return MRC_OK;
}

/* A structure of the paper: spring k and dashpot c in parallel between nodes a and b. */
static int model_add_structure(mrc_net *net, int a, int b, double k, double c) {
  int rc = mrc_net_add_spring(net, a, b, k, 0.0, NULL);
  if (rc == MRC_OK)
    rc = mrc_net_add_dashpot(net, a, b, c, NULL);
  return rc;
}

/* The barrier-side structure: bonded, or (barrier_contact) through a contact with the barrier
 * that carries k and c, the dashpot keeping c only where node a is massless (its damping path). */
static int model_add_barrier_structure(mrc_net *net, const mrc_model_options *o, int a, int b, double k, double c) {
  int kind = MRC_NODE_MASS, rc;
  if (!o->barrier_contact)
    return model_add_structure(net, a, b, k, c);
  (void)mrc_net_node_kind(net, a, &kind);
  rc = mrc_net_add_contact(net, a, b, k, kind == MRC_NODE_MASSLESS ? 0.0 : c, 0.0, 1.0, NULL);
  if (rc == MRC_OK)
    rc = mrc_net_add_dashpot(net, a, b, kind == MRC_NODE_MASSLESS ? c : 0.0, NULL);
  return rc;
}

/* The belted occupant: a mass moving with the vehicle, held by the belt (a contact) to the cabin. */
static int model_add_occupant(mrc_net *net, const mrc_model_options *o, int cabin) {
  int occ = -1;
  int rc;
  if (!o->occupant)
    return MRC_OK;
  rc = mrc_net_add_mass(net, o->occupant_mass, 0.0, o->speed, &occ);
  if (rc == MRC_OK)
    rc = mrc_net_add_contact(net, occ, cabin, o->belt_k, o->belt_c, o->belt_slack, 1.0, NULL);
  return rc;
}

/* Node ids 0 barrier, 1 M; 2 the series node s (extended). Elements 0 k2, 1 c2, 2 the MRA. */
static int model_build_1dof(mrc_net *net, const mrc_model_options *o, model_mra_place place,
                            const mrc_mra *dev) {
  int barrier = -1, mass = -1, series;
  int rc = mrc_net_add_fixed(net, 0.0, &barrier);
  if (rc == MRC_OK)
    rc = mrc_net_add_mass(net, o->m, 0.0, o->speed, &mass);
  series = mass;
  if (rc == MRC_OK && place == MODEL_PLACE_SERIES_FRONT)
    rc = mrc_net_add_massless(net, 0.0, &series);
  if (rc == MRC_OK)
    rc = model_add_barrier_structure(net, o, series, barrier, o->k2, o->c2);
  if (rc == MRC_OK && place != MODEL_PLACE_NONE)
    rc = mrc_net_add_mra(net, mass, place == MODEL_PLACE_SERIES_FRONT ? series : barrier, dev, o->mra_count,
                         NULL);
  if (rc == MRC_OK)
    rc = model_add_occupant(net, o, mass);
  return rc;
}

/* Node ids 0 barrier, 1 M1, 2 M2; 3 the series node s1 or s2 (extended). Elements 0 k3, 1 c3,
 * 2 k4, 3 c4, 4 the MRA. The series node takes the place of the structure's vehicle-side end. */
static int model_build_2dof(mrc_net *net, const mrc_model_options *o, model_mra_place place,
                            const mrc_mra *dev) {
  int barrier = -1, front = -1, cabin = -1, series = -1, mra_a, mra_b;
  int rc = mrc_net_add_fixed(net, 0.0, &barrier);
  if (rc == MRC_OK)
    rc = mrc_net_add_mass(net, o->m1, 0.0, o->speed, &front);
  if (rc == MRC_OK)
    rc = mrc_net_add_mass(net, o->m2, 0.0, o->speed, &cabin);
  if (rc == MRC_OK && (place == MODEL_PLACE_SERIES_FRONT || place == MODEL_PLACE_SERIES_CABIN))
    rc = mrc_net_add_massless(net, 0.0, &series);
  if (rc != MRC_OK)
    return rc;
  rc = model_add_barrier_structure(net, o, place == MODEL_PLACE_SERIES_FRONT ? series : front, barrier, o->k3, o->c3);
  if (rc == MRC_OK)
    rc = model_add_structure(net, place == MODEL_PLACE_SERIES_CABIN ? series : cabin, front, o->k4, o->c4);
  if (rc != MRC_OK)
    return rc;
  if (place == MODEL_PLACE_NONE)
    return model_add_occupant(net, o, cabin);
  switch (place) {
  case MODEL_PLACE_PARALLEL_FRONT:
    mra_a = front;
    mra_b = barrier;
    break;
  case MODEL_PLACE_SERIES_FRONT:
    mra_a = front;
    mra_b = series;
    break;
  case MODEL_PLACE_PARALLEL_CABIN:
    mra_a = cabin;
    mra_b = front;
    break;
  default: /* MODEL_PLACE_SERIES_CABIN */
    mra_a = cabin;
    mra_b = series;
    break;
  }
  rc = mrc_net_add_mra(net, mra_a, mra_b, dev, o->mra_count, NULL);
  return rc == MRC_OK ? model_add_occupant(net, o, cabin) : rc;
}

/* mrc_model_build, with the reason of a failure in err (MRC_ERRMSG_CAP bytes): the options
 * field, the device's or the network's own message. */
static int model_build(int model, const mrc_model_options *o, const mrc_allocator *alloc, mrc_net **out, char *err) {
  mrc_model_options opts;
  mrc_net *net = NULL;
  mrc_mra *dev = NULL;
  model_mra_place place;
  int rc;
  if (out == NULL)
    return mrc__fail(err, MRC_ERR_NULL, "the output pointer is NULL");
  *out = NULL;
  if (model < 0 || model >= MRC_MODEL_COUNT)
    return mrc__fail(err, MRC_ERR_MODEL, "model %d (valid 0..%d)", model, MRC_MODEL_COUNT - 1);
  /* The known prefix of the caller's options over the defaults. */
  model_defaults(&opts);
  if (o != NULL) {
    mrc_model_options d;
    model_defaults(&d);
    rc = mrc__options_read(&opts, &d, sizeof opts, MODEL_OPTIONS_V1_SIZE, o, "mrc_model_options", err);
    if (rc != MRC_OK)
      return rc;
  }
  o = &opts;
  rc = model_check_options(o, err);
  if (rc != MRC_OK)
    return rc;
  place = model_place(model);
  if (place != MODEL_PLACE_NONE) {
    rc = model_make_device(o, alloc, &dev, err);
    if (rc != MRC_OK)
      return rc;
  }
  rc = mrc_net_create(&net, alloc);
  if (rc == MRC_OK)
    rc = model_dof(model) == 1 ? model_build_1dof(net, o, place, dev) : model_build_2dof(net, o, place, dev);
  if (rc == MRC_OK)
    rc = mrc_net_finalize(net);
  mrc_mra_free(dev);
  if (rc != MRC_OK) {
    if (net != NULL)
      snprintf(err, MRC_ERRMSG_CAP, "%s: %s", mrc_model_name(model), mrc_net_errmsg(net));
    else
      mrc__fail(err, rc, "creating the network of %s", mrc_model_name(model));
    mrc_net_free(net);
    return rc;
  }
  mrc__fail(err, MRC_OK, NULL);
  *out = net;
  return MRC_OK;
}

int mrc_model_build(int model, const mrc_model_options *o, const mrc_allocator *alloc, mrc_net **out) {
  char err[MRC_ERRMSG_CAP];
  return model_build(model, o, alloc, out, err);
}

int mrc_model_check(int model, const mrc_model_options *o, char *msg, size_t cap) {
  char err[MRC_ERRMSG_CAP];
  mrc_net *net = NULL;
  const int rc = model_build(model, o, NULL, &net, err);
  mrc_net_free(net);
  if (msg != NULL && cap > 0)
    snprintf(msg, cap, "%s", err);
  return rc;
}
