/* mujoco_host.h -- the paper's 1-DoF integrated model run inside MuJoCo: the vehicle is a body on a
 * slide joint whose own stiffness and damping are the structure (k2, c2), and the MRA pair is a
 * force that mrcrash computes, coupled by co-simulation (mrc_mra_advance over each MuJoCo step,
 * the force applied through qfrc_applied). What a user copies to put the MRA into a MuJoCo model
 * of their own; docs/hosts.md states the coupling scheme and its order. */
#ifndef MRC_MUJOCO_HOST_H
#define MRC_MUJOCO_HOST_H

#include "mrcrash.h"

/* How the MRA force is held across a MuJoCo step, which sees one constant applied force. */
enum host_coupling {
  HOST_HOLD = 0,       /* the force at the step's start (zero-order hold): first order in dt */
  HOST_EXTRAPOLATE = 1 /* the forces at the last two step ends extrapolated to the step's middle
                          (the default): second order in dt for a smooth force, first order with a
                          small constant through the force's microsecond rise (docs/hosts.md) */
};

typedef struct host_setup {
  const mrc_model_options *model; /* speed, voltage, u0, x0, mra_count, m, k2, c2 of the model */
  int with_mra;                   /* 0: the structure alone (the 1-DoF base model) */
  double dt;                      /* MuJoCo timestep, s */
  double t_end;                   /* end of the run, s */
  int coupling;                   /* enum host_coupling */
} host_setup;

typedef struct host_peaks {
  double max_crush;      /* m: max of the joint position (the vehicle's crush) */
  double max_decel;      /* m/s^2: max |qacc| */
  double mra_energy;     /* J, per device: max over time of the device's absorbed energy */
  int64_t steps;         /* MuJoCo steps taken */
} host_peaks;

/* Runs the crash in MuJoCo (RK4 at the fixed timestep) and returns its peaks, each refined by a
 * parabola through the three step ends around the largest sample. Prints what failed to stderr
 * and returns non-zero on error. */
int host_run(const host_setup *s, host_peaks *out);

/* MuJoCo's version as it reports it ("2.2.2"). */
const char *host_version(void);

#endif /* MRC_MUJOCO_HOST_H */
