/* mujoco_host.c -- the 1-DoF integrated model in MuJoCo (see mujoco_host.h). The model is MJCF
 * text generated here and loaded from memory: one body of mass M on a slide joint along x (toward
 * the barrier), the joint's stiffness k2 and damping c2 being the structure, no gravity, no
 * contacts, RK4 at a fixed timestep. The joint position is the crush, which is also the stroke of
 * every MRA device (the MRA joins the vehicle to the fixed barrier). Each MuJoCo step sees one
 * constant applied force, so the coupling decides what that force is (docs/hosts.md). */
#include "mujoco_host.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <mujoco/mujoco.h>

#define XML_NAME "mrcrash_1dof.xml"

/* ---- the MuJoCo model -------------------------------------------------------------------------- */
static int model_xml(char *buf, size_t size, const host_setup *s) {
  const mrc_model_options *o = s->model;
  const int n = snprintf(buf, size,
                         "<mujoco model=\"mrcrash_1dof\">\n"
                         "  <option timestep=\"%.17g\" integrator=\"RK4\" gravity=\"0 0 0\"/>\n"
                         "  <worldbody>\n"
                         "    <body name=\"vehicle\">\n"
                         "      <inertial pos=\"0 0 0\" mass=\"%.17g\" diaginertia=\"1 1 1\"/>\n"
                         "      <joint name=\"crush\" type=\"slide\" axis=\"1 0 0\" stiffness=\"%.17g\""
                         " damping=\"%.17g\"/>\n"
                         "    </body>\n"
                         "  </worldbody>\n"
                         "</mujoco>\n",
                         s->dt, o->m, o->k2, o->c2);
  return (n > 0 && (size_t)n < size) ? 0 : 1;
}

/* Loads MJCF text through MuJoCo's virtual file system, so no file is written. */
static mjModel *load_model(const char *xml) {
  mjVFS *vfs = malloc(sizeof *vfs); /* about 2 MB: not for the stack */
  const size_t len = strlen(xml);
  char err[1000] = "";
  mjModel *m = NULL;
  if (vfs == NULL) {
    fprintf(stderr, "mujoco_crash: out of memory for MuJoCo's file system\n");
    return NULL;
  }
  mj_defaultVFS(vfs);
  if (mj_makeEmptyFileVFS(vfs, XML_NAME, (int)len) == 0) {
    memcpy(vfs->filedata[mj_findFileVFS(vfs, XML_NAME)], xml, len);
    m = mj_loadXML(XML_NAME, vfs, err, (int)sizeof err);
  } else {
    snprintf(err, sizeof err, "could not add the model to the virtual file system");
  }
  if (m == NULL)
    fprintf(stderr, "mujoco_crash: MuJoCo refused the generated model: %s\n", err);
  mj_deleteVFS(vfs);
  free(vfs);
  return m;
}

/* ---- the MRA devices --------------------------------------------------------------------------- */
static void report_mra(const char *what, int rc, const mrc_mra *m) {
  fprintf(stderr, "mujoco_crash: %s failed: %s%s%s\n", what, mrc_strerror(rc), m ? ": " : "",
          m ? mrc_mra_errmsg(m) : "");
}

/* One device as the library's model builds it: Table 2 (or o->mra), x0, voltage, (0, 0, u0), and
 * the stroke at impact (0, v0), where the first host step starts. */
static int device_open(const mrc_model_options *o, mrc_mra **out) {
  const double state[MRC_MRA_STATE_COUNT] = {0.0, 0.0, o->u0};
  int rc = o->mra ? mrc_mra_clone(o->mra, out, NULL) : mrc_mra_create(out, NULL);
  if (rc == MRC_OK)
    rc = mrc_mra_set(*out, MRC_MRA_X0, o->x0);
  if (rc == MRC_OK)
    rc = mrc_mra_set_voltage(*out, o->voltage);
  if (rc == MRC_OK)
    rc = mrc_mra_set_state(*out, state);
  if (rc == MRC_OK)
    rc = mrc_mra_set_stroke(*out, 0.0, o->speed);
  if (rc != MRC_OK)
    report_mra("setting up an MRA device", rc, *out);
  return rc;
}

/* Total force (N, positive in compression) of the devices at the stroke (d, ddot) of their state. */
static int devices_force(mrc_mra *const *dev, int count, double d, double ddot, double *total) {
  int i, rc = MRC_OK;
  *total = 0.0;
  for (i = 0; i < count && rc == MRC_OK; i++) {
    double f = 0.0;
    rc = mrc_mra_force(dev[i], NULL, d, ddot, &f);
    *total += f;
  }
  if (rc != MRC_OK)
    report_mra("the MRA force at impact", rc, dev[i - 1]);
  return rc;
}

/* Advances every device over the host step to the stroke (d, ddot); *total is their force. */
static int devices_advance(mrc_mra *const *dev, int count, double dt, double d, double ddot, double *total) {
  int i, rc = MRC_OK;
  *total = 0.0;
  for (i = 0; i < count && rc == MRC_OK; i++) {
    double f = 0.0;
    rc = mrc_mra_advance(dev[i], dt, d, ddot, &f);
    *total += f;
  }
  if (rc != MRC_OK)
    report_mra("mrc_mra_advance", rc, dev[i - 1]);
  return rc;
}

/* ---- peaks off the step ends ------------------------------------------------------------------- */
/* The largest of a sampled quantity, raised at every interior local maximum to the vertex of the
 * parabola through it and its two neighbours (equal spacing), which removes the sampling error of
 * order dt^2 that would otherwise hide the coupling error. */
typedef struct peak {
  double f0, f1, best;
  int count;
} peak;

static void peak_add(peak *p, double f) {
  if (p->count == 0 || f > p->best)
    p->best = f;
  if (p->count >= 2 && p->f1 >= p->f0 && p->f1 > f) {
    const double curvature = p->f0 - 2.0 * p->f1 + f; /* < 0 at a strict maximum */
    const double vertex = p->f1 - (f - p->f0) * (f - p->f0) / (8.0 * curvature);
    if (curvature < 0.0 && vertex > p->best)
      p->best = vertex;
  }
  p->f0 = p->f1;
  p->f1 = f;
  p->count++;
}

typedef struct run_peaks {
  peak crush, decel, energy;
} run_peaks;

static void sample(run_peaks *p, const mjData *d, mrc_mra *const *dev, int count) {
  double e = 0.0;
  if (count > 0)
    (void)mrc_mra_energy(dev[0], &e);
  peak_add(&p->crush, d->qpos[0]);
  peak_add(&p->decel, fabs(d->qacc[0]));
  peak_add(&p->energy, e);
}

/* ---- the co-simulation loop -------------------------------------------------------------------- */
/* Each step: MuJoCo integrates with the held MRA force; the devices are advanced over the step to
 * the joint's new stroke and rate; their force at the step's end is applied and mj_forward gives
 * the host's acceleration there. */
static int cosimulate(const host_setup *s, const mjModel *m, mjData *d, mrc_mra *const *dev, int count,
                      host_peaks *out) {
  const int64_t steps = (int64_t)floor(s->t_end / s->dt + 0.5);
  run_peaks p;
  double force = 0.0, force_prev;
  int64_t n;
  memset(&p, 0, sizeof p);
  d->qvel[0] = s->model->speed;
  if (count > 0 && devices_force(dev, count, 0.0, s->model->speed, &force) != MRC_OK)
    return 1;
  d->qfrc_applied[0] = -force;
  mj_forward(m, d);
  sample(&p, d, dev, count);
  force_prev = force;
  for (n = 0; n < steps; n++) {
    d->qfrc_applied[0] = s->coupling == HOST_EXTRAPOLATE ? -(1.5 * force - 0.5 * force_prev) : -force;
    mj_step(m, d);
    if (d->warning[mjWARN_BADQACC].number > 0) {
      fprintf(stderr, "mujoco_crash: MuJoCo found a bad acceleration at step %lld\n", (long long)n);
      return 1;
    }
    force_prev = force;
    if (count > 0 && devices_advance(dev, count, s->dt, d->qpos[0], d->qvel[0], &force) != MRC_OK)
      return 1;
    d->qfrc_applied[0] = -force;
    mj_forward(m, d);
    sample(&p, d, dev, count);
  }
  out->max_crush = p.crush.best;
  out->max_decel = p.decel.best;
  out->mra_energy = p.energy.best;
  out->steps = steps;
  return 0;
}

int host_run(const host_setup *s, host_peaks *out) {
  char xml[2048];
  mjModel *m = NULL;
  mjData *d = NULL;
  mrc_mra **dev = NULL;
  const int count = s->with_mra ? s->model->mra_count : 0;
  int i, rc = 1;
  memset(out, 0, sizeof *out);
  if (model_xml(xml, sizeof xml, s) != 0) {
    fprintf(stderr, "mujoco_crash: the model text does not fit its buffer\n");
    return 1;
  }
  m = load_model(xml);
  d = m ? mj_makeData(m) : NULL;
  dev = calloc((size_t)(count > 0 ? count : 1), sizeof *dev);
  if (d != NULL && dev != NULL) {
    rc = 0;
    for (i = 0; i < count && rc == 0; i++)
      rc = device_open(s->model, &dev[i]) != MRC_OK;
    if (rc == 0)
      rc = cosimulate(s, m, d, dev, count, out);
  } else if (m != NULL) {
    fprintf(stderr, "mujoco_crash: out of memory\n");
  }
  for (i = 0; dev != NULL && i < count; i++)
    mrc_mra_free(dev[i]);
  free(dev);
  if (d)
    mj_deleteData(d);
  if (m)
    mj_deleteModel(m);
  return rc;
}

const char *host_version(void) { return mj_versionString(); }
