/* mrcrash.h -- the whole public interface of mrcrash, an embeddable C99 library that simulates
 * vehicle frontal crashes with lumped-parameter mass-spring-damper networks fitted with
 * magneto-rheological absorbers (MRAs, Spencer's modified Bouc-Wen model). It is grouped by stage:
 * versions and status codes; the MRA device; networks of primitive elements; generic ODE
 * integrators; crash runs and their results; the paper's eight vehicle models; the weighted
 * product method. Units are SI throughout (m, s, kg, N, V, J). Positions are measured along the
 * crash direction, positive toward the barrier. An element joins node `a` (vehicle side) to node
 * `b` (barrier side); its compression is d = x_a - x_b and its force f is positive in compression,
 * acting as -f on `a` and +f on `b`. Every function returns an int status (MRC_OK = 0, failures
 * negative) unless it is a free function or a name lookup; results come back through out-pointers
 * and no struct crosses the boundary by value. Independent handles may be used from different
 * threads at the same time; one handle must not be used by two threads at once. */
#ifndef MRCRASH_H
#define MRCRASH_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ------------------------------------------------------------------------------------------------
 * Export macro, versions
 * ----------------------------------------------------------------------------------------------*/
#if defined(_WIN32) && defined(MRC_SHARED_BUILD)
#  define MRC_API __declspec(dllexport)
#elif defined(_WIN32) && defined(MRC_SHARED)
#  define MRC_API __declspec(dllimport)
#elif defined(__GNUC__) && defined(MRC_SHARED_BUILD)
#  define MRC_API __attribute__((visibility("default")))
#else
#  define MRC_API
#endif

/* The project version (read by the build: one source of truth) and the ABI major, which is the
 * shared library's SOVERSION. The ABI major moves only on an incompatible interface change. */
#define MRC_VERSION_MAJOR 1
#define MRC_VERSION_MINOR 2
#define MRC_VERSION_PATCH 0
#define MRC_ABI_VERSION 1
#define MRC_VERSION_NUMBER (MRC_VERSION_MAJOR * 10000 + MRC_VERSION_MINOR * 100 + MRC_VERSION_PATCH)

/*! mrc_version_string() : "MAJOR.MINOR.PATCH" of the library actually linked (static text). */
MRC_API const char *mrc_version_string(void);
/*! mrc_version_number() : MAJOR*10000 + MINOR*100 + PATCH of the library actually linked. */
MRC_API int mrc_version_number(void);
/*! mrc_abi_version() : ABI major of the library actually linked (equals its SOVERSION). */
MRC_API int mrc_abi_version(void);

/* ------------------------------------------------------------------------------------------------
 * Status codes. Values are pinned: never renumbered, never reused; new ones are appended.
 * ----------------------------------------------------------------------------------------------*/
#define MRC_STATUS_MAP(X)                                                                          \
  X(MRC_OK, 0, "success")                                                                          \
  X(MRC_ERR_NULL, -1, "a required pointer argument is NULL")                                       \
  X(MRC_ERR_NOMEM, -2, "memory allocation failed")                                                 \
  X(MRC_ERR_KEY, -3, "unknown parameter, state or quantity key")                                   \
  X(MRC_ERR_VALUE, -4, "value not finite or outside its physical range")                           \
  X(MRC_ERR_ARG, -5, "invalid argument")                                                           \
  X(MRC_ERR_STATE, -6, "call not valid in the object's current state")                             \
  X(MRC_ERR_NODE, -7, "unknown node")                                                              \
  X(MRC_ERR_SELF_LOOP, -8, "element joins a node to itself")                                       \
  X(MRC_ERR_MASS, -9, "mass must be positive and finite")                                          \
  X(MRC_ERR_COEF, -10, "element coefficient negative or not finite")                               \
  X(MRC_ERR_FLOATING, -11, "massless node has no damping path to a mass or fixed node")            \
  X(MRC_ERR_NO_MASS, -12, "network has no mass node")                                              \
  X(MRC_ERR_METHOD, -13, "unknown integration method")                                             \
  X(MRC_ERR_NONFINITE, -14, "integration produced a non-finite state")                             \
  X(MRC_ERR_STEP_UNDERFLOW, -15, "step size fell below the minimum")                               \
  X(MRC_ERR_MAX_STEPS, -16, "maximum number of steps reached")                                     \
  X(MRC_ERR_CALLBACK, -17, "a user callback aborted the run")                                      \
  X(MRC_ERR_RANGE, -18, "index or size out of range")                                              \
  X(MRC_ERR_ELEMENT, -19, "unknown element, or element of the wrong kind")                         \
  X(MRC_ERR_SINGULAR, -20, "singular linear system")                                               \
  X(MRC_ERR_SIZE, -21, "options struct size not recognised")                                       \
  X(MRC_ERR_MODEL, -22, "unknown model or model role")                                             \
  X(MRC_ERR_CONVERGENCE, -23, "iterative solve did not converge")                                 \
  X(MRC_ERR_SAMPLING, -24, "sampling not uniform, or too coarse for the filter")                   \
  X(MRC_ERR_NOT_ATTAINED, -25, "the metric's defining condition is not met within the record")

typedef enum mrc_status {
#define MRC_STATUS_ENUM_(name, value, text) name = value,
  MRC_STATUS_MAP(MRC_STATUS_ENUM_)
#undef MRC_STATUS_ENUM_
  MRC_STATUS_END_ = -26 /* one past the last code; not a status */
} mrc_status;

/*! mrc_strerror() : static English text of a status code; "unknown status code" otherwise. */
MRC_API const char *mrc_strerror(int code);
/*! mrc_status_name() : the code's symbol as text ("MRC_ERR_VALUE"); NULL if unknown. */
MRC_API const char *mrc_status_name(int code);

/* ------------------------------------------------------------------------------------------------
 * Memory. Every create function takes an optional allocator (NULL = malloc/free). It is copied;
 * ctx must outlive the handle. Nothing allocates after creation/finalisation on hot paths. An
 * allocator with both alloc and free NULL also means malloc/free (a zeroed struct is the default);
 * one with only one of them is refused with MRC_ERR_ARG by every function taking an allocator
 * (mrc_mra_create, mrc_mra_clone, mrc_net_create, mrc_ode_create, mrc_model_build), which then
 * creates nothing: blocks from one heap must never reach another's free.
 * ----------------------------------------------------------------------------------------------*/
typedef struct mrc_allocator {
  void *(*alloc)(void *ctx, size_t size); /* NULL on failure; memory suitably aligned for double */
  void (*free)(void *ctx, void *ptr);     /* must accept NULL */
  void *ctx;
} mrc_allocator;

/* ------------------------------------------------------------------------------------------------
 * The MRA device: Spencer's modified Bouc-Wen model (paper eqs 1-7).
 *   F    = c1*ydot + k1*(x - x0)                                                 (1)
 *   ydot = (alpha*z + c0*xdot + k0*(x - y)) / (c0 + c1)                           (2)
 *   zdot = -gamma*|xdot-ydot|*z*|z|^(n-1) - beta*(xdot-ydot)*|z|^n + A*(xdot-ydot) (3)
 *   alpha = alpha_a + alpha_b*u,  c0 = c0a + c0b*u,  c1 = c1a + c1b*u            (4-6)
 *   udot = -eta*(u - v)                                                          (7)
 * x is the stroke (compression d of the element), y the internal piston coordinate, z the
 * hysteretic variable, u the filtered voltage and v the commanded voltage. Eliminating ydot, the
 * force is affine in the stroke rate:
 *   F = f0 + c*xdot,  f0 = c1/(c0+c1)*(alpha*z + k0*(x - y)) + k1*(x - x0),  c = c0*c1/(c0+c1).
 * ----------------------------------------------------------------------------------------------*/
typedef struct mrc_mra mrc_mra;

/* Parameter keys (pinned). Defaults are the paper's Table 2 (Spencer 1997, SI units). */
typedef enum mrc_mra_param {
  MRC_MRA_C0A = 0,     /* N s/m,      default 2100    ; >= 0 */
  MRC_MRA_C0B = 1,     /* N s/(m V),  default 350     ; >= 0 */
  MRC_MRA_C1A = 2,     /* N s/m,      default 28300   ; >= 0 */
  MRC_MRA_C1B = 3,     /* N s/(m V),  default 295     ; >= 0 */
  MRC_MRA_ALPHA_A = 4, /* N/m,        default 14000   ; >= 0 */
  MRC_MRA_ALPHA_B = 5, /* N/(m V),    default 69500   ; >= 0 */
  MRC_MRA_K0 = 6,      /* N/m,        default 4690    ; >= 0 */
  MRC_MRA_K1 = 7,      /* N/m,        default 500     ; >= 0 */
  MRC_MRA_X0 = 8,      /* m,          default 0.143   ; any finite (accumulator offset) */
  MRC_MRA_GAMMA = 9,   /* 1/m^2,      default 3.63e6  ; >= 0 */
  MRC_MRA_BETA = 10,   /* 1/m^2,      default 3.63e6  ; >= 0 */
  MRC_MRA_A = 11,      /* -,          default 301     ; >= 0 */
  MRC_MRA_N = 12,      /* -,          default 2       ; >= 1 */
  MRC_MRA_ETA = 13,    /* 1/s,        default 190     ; > 0 */
  MRC_MRA_PARAM_COUNT = 14
} mrc_mra_param;

/* Internal state keys (pinned), the order of every state array of the device. */
typedef enum mrc_mra_state {
  MRC_MRA_STATE_Y = 0, /* m, internal piston coordinate */
  MRC_MRA_STATE_Z = 1, /* m, hysteretic variable */
  MRC_MRA_STATE_U = 2, /* V, filtered voltage */
  MRC_MRA_STATE_COUNT = 3
} mrc_mra_state;

/* How `mrc_mra_advance` moves the stroke across a host step (pinned). */
typedef enum mrc_mra_interp {
  MRC_INTERP_HERMITE = 0, /* cubic Hermite through (d, ddot) at both step ends (default) */
  MRC_INTERP_LINEAR = 1   /* d linear between step ends, rate constant = (d1 - d0)/dt */
} mrc_mra_interp;

/*! mrc_mra_create() : a device with Table 2 parameters, commanded voltage 0 and reset state.
 *  Errors: MRC_ERR_NULL (out), MRC_ERR_NOMEM. *out is NULL on failure. */
MRC_API int mrc_mra_create(mrc_mra **out, const mrc_allocator *alloc);
/*! mrc_mra_clone() : a new device with the same parameters, voltage, state and history. */
MRC_API int mrc_mra_clone(const mrc_mra *m, mrc_mra **out, const mrc_allocator *alloc);
/*! mrc_mra_free() : releases the device; NULL is a no-op. */
MRC_API void mrc_mra_free(mrc_mra *m);
/*! mrc_mra_errmsg() : detailed text of the last failure on this handle ("" if none). */
MRC_API const char *mrc_mra_errmsg(const mrc_mra *m);

/*! mrc_mra_param_name() : short name of a key ("c0a", "alpha_b", "n", ...); NULL if unknown. */
MRC_API const char *mrc_mra_param_name(int key);
/*! mrc_mra_param_default() : Table 2 value of a key. Errors: MRC_ERR_KEY, MRC_ERR_NULL. */
MRC_API int mrc_mra_param_default(int key, double *value);
/*! mrc_mra_param_bounds() : closed physical range [lo, hi] of a key (hi = +inf; for eta the
 *  bound lo = 0 is exclusive; for x0 lo = -inf). Errors: MRC_ERR_KEY, MRC_ERR_NULL. */
MRC_API int mrc_mra_param_bounds(int key, double *lo, double *hi);
/*! mrc_mra_set() : sets a parameter. A value that is not finite or outside its bounds returns
 *  MRC_ERR_VALUE and leaves the device unchanged. Errors: MRC_ERR_NULL, MRC_ERR_KEY, MRC_ERR_VALUE. */
MRC_API int mrc_mra_set(mrc_mra *m, int key, double value);
/*! mrc_mra_get() : reads a parameter. Errors: MRC_ERR_NULL, MRC_ERR_KEY. */
MRC_API int mrc_mra_get(const mrc_mra *m, int key, double *value);

/*! mrc_mra_set_voltage() : commanded voltage v in V (finite, >= 0). The filtered voltage u follows
 *  it through eq 7; u itself is a state. Errors: MRC_ERR_NULL, MRC_ERR_VALUE. */
MRC_API int mrc_mra_set_voltage(mrc_mra *m, double volts);
MRC_API int mrc_mra_get_voltage(const mrc_mra *m, double *volts);

/*! mrc_mra_get_state() : copies (y, z, u) into state[3]. Errors: MRC_ERR_NULL. */
MRC_API int mrc_mra_get_state(const mrc_mra *m, double *state);
/*! mrc_mra_set_state() : sets (y, z, u) from state[3] (finite). Errors: MRC_ERR_NULL, MRC_ERR_VALUE. */
MRC_API int mrc_mra_set_state(mrc_mra *m, const double *state);
/*! mrc_mra_reset() : y = 0, z = 0, u = commanded voltage; time, stroke, stroke rate and absorbed
 *  energy to 0. Parameters and voltage are kept. Errors: MRC_ERR_NULL. */
MRC_API int mrc_mra_reset(mrc_mra *m);

/* Model exchange: pure evaluations for a host that integrates (y, z, u) in its own solver.
 * `state` is a (y, z, u) array, or NULL to use the device's own state. Nothing is modified. */
/* Each of the three returns MRC_ERR_VALUE, leaving its outputs untouched, when an input is not
 * finite (d, ddot, the state) or when finite inputs overflow (a parameter near DBL_MAX): a result
 * is always finite. So mrc_mra_force can refuse a stroke rate that mrc_mra_affine, which does not
 * take ddot, cannot see: finite f0 and c with f0 + c*ddot beyond DBL_MAX (ddot near DBL_MAX). */
/*! mrc_mra_affine() : f0 and c of F = f0 + c*ddot at stroke d (N, N s/m). */
MRC_API int mrc_mra_affine(const mrc_mra *m, const double *state, double d, double *f0, double *c);
/*! mrc_mra_force() : F (N) at stroke d (m) and stroke rate ddot (m/s), eq 1 with eq 2. */
MRC_API int mrc_mra_force(const mrc_mra *m, const double *state, double d, double ddot, double *force);
/*! mrc_mra_derivs() : dstate[3] = (ydot, zdot, udot) by eqs 2, 3, 7 at (d, ddot) and the
 *  commanded voltage. Errors: MRC_ERR_NULL, MRC_ERR_VALUE (d or ddot not finite, or overflow). */
MRC_API int mrc_mra_derivs(const mrc_mra *m, const double *state, double d, double ddot, double *dstate);

/* Co-simulation: the device keeps its own time, state, stroke and absorbed energy. */
/*! mrc_mra_set_interp() : stroke interpolation across host steps (mrc_mra_interp).
 *  Errors: MRC_ERR_NULL, MRC_ERR_KEY (not an mrc_mra_interp value). */
MRC_API int mrc_mra_set_interp(mrc_mra *m, int interp);
/*! mrc_mra_get_interp() : the stroke interpolation in use (mrc_mra_interp). Errors: MRC_ERR_NULL. */
MRC_API int mrc_mra_get_interp(const mrc_mra *m, int *interp);
/*! mrc_mra_set_stroke() : stroke d (m) and rate ddot (m/s) at the device's current time, the start
 *  of the next host step (after reset both are 0). Errors: MRC_ERR_NULL, MRC_ERR_VALUE. */
MRC_API int mrc_mra_set_stroke(mrc_mra *m, double d, double ddot);
/*! mrc_mra_advance() : advances the device over a host step dt (s, > 0, finite) during which the
 *  stroke moves from its value at the current time to (d, ddot) at the step's end. The stiff
 *  Bouc-Wen law is integrated inside with error control, accurately and stably for any dt. On
 *  success *force is F at the end of the step (may be NULL) and the absorbed energy has grown by
 *  the integral of F d(stroke) over the step. With MRC_INTERP_LINEAR the step uses the constant
 *  rate (d - d_start)/dt, also for *force; ddot is only stored. On failure the device is unchanged.
 *  Method: adaptive L-stable Rosenbrock RODAS 4(3), analytic Jacobian (docs/mra.md). The filtered
 *  voltage u of the new state is >= 0 (eq 7 keeps it between its start and the commanded voltage;
 *  the integration's last ulps are clamped), so the state read back can always be set again.
 *  Errors: MRC_ERR_NULL, MRC_ERR_ARG (dt not finite, dt < 1e-15 s, or so small that the device
 *  time t + dt rounds to t), MRC_ERR_VALUE (d or ddot not finite; the force at the step's start or
 *  end overflows), MRC_ERR_CONVERGENCE (the internal integration failed, or needs more than 20,000
 *  internal step attempts: a host step of up to 1 s along strokes of up to 10 m/s takes at most
 *  about 2,300, so a step that needs more is far too long for its stroke and fails within about
 *  0.02 s of processor time; split it). */
MRC_API int mrc_mra_advance(mrc_mra *m, double dt, double d, double ddot, double *force);
/*! mrc_mra_time(), mrc_mra_energy() : device time (s) and absorbed energy (J) since reset. */
MRC_API int mrc_mra_time(const mrc_mra *m, double *t);
MRC_API int mrc_mra_energy(const mrc_mra *m, double *joules);
/*! mrc_mra_get_stroke() : stroke d (m) and rate ddot (m/s) at the device's current time. */
MRC_API int mrc_mra_get_stroke(const mrc_mra *m, double *d, double *ddot);
/*! mrc_mra_stat() : counters of the integrator inside mrc_mra_advance since creation, by mrc_stat
 *  key (MRC_STAT_STEPS, _ACCEPTED, _REJECTED, _RHS_CALLS, _JACOBIANS, _LU; defined with the
 *  integrators below), including the work of calls that failed; reset does not clear them. Errors:
 *  MRC_ERR_NULL, MRC_ERR_KEY. */
MRC_API int mrc_mra_stat(const mrc_mra *m, int key, int64_t *value);

/* ------------------------------------------------------------------------------------------------
 * Networks of primitive elements. Nodes: fixed (prescribed position), mass (m, x, v) and
 * massless (x only; its velocity follows from the force balance, which is linear in the unknown
 * velocities because every element force is affine in its compression rate). Elements: spring,
 * dashpot, MRA. Node and element ids are consecutive from 0 in order of creation. After
 * mrc_net_finalize() the topology is frozen and nothing allocates; initial conditions, element
 * coefficients and voltages may still be changed. While one of the network's own callbacks runs (a
 * voltage controller), every call that evaluates or changes the network (add, finalise, set,
 * rhs, eval, a run) returns MRC_ERR_STATE with the call named in the errmsg, so that the
 * evaluation in progress is left intact; reads (counts, kinds, getters) still work. Freeing the
 * network from inside its own callback is not allowed.
 *
 * Flat state vector of a finalised network (see mrc_net_state_index): for each mass node in id
 * order x then v; then x of each massless node; then the internal states of each element in id
 * order (MRA: y, z, u); then one absorbed-energy integral per element, E = int f * ddot dt (eq 17).
 * ----------------------------------------------------------------------------------------------*/
typedef struct mrc_net mrc_net;

typedef enum mrc_node_kind { MRC_NODE_FIXED = 0, MRC_NODE_MASS = 1, MRC_NODE_MASSLESS = 2 } mrc_node_kind;
typedef enum mrc_element_kind {
  MRC_ELEMENT_SPRING = 0,
  MRC_ELEMENT_DASHPOT = 1,
  MRC_ELEMENT_MRA = 2,
  MRC_ELEMENT_CONTACT = 3, /* unilateral contact (mrc_net_add_contact) */
  MRC_ELEMENT_CRUSH = 4    /* plastic crush element (mrc_net_add_crush) */
} mrc_element_kind;

MRC_API int mrc_net_create(mrc_net **out, const mrc_allocator *alloc);
MRC_API void mrc_net_free(mrc_net *net);
/*! mrc_net_errmsg() : detailed text of the last failure on this network, naming the node or
 *  element at fault ("" if none). Run failures are reported here too. */
MRC_API const char *mrc_net_errmsg(const mrc_net *net);

/*! mrc_net_add_fixed() : node at prescribed position x (m). *id may be NULL. */
MRC_API int mrc_net_add_fixed(mrc_net *net, double x, int *id);
/*! mrc_net_add_mass() : node of mass m (kg, > 0) starting at x0 (m) with velocity v0 (m/s).
 *  Errors: MRC_ERR_MASS, MRC_ERR_VALUE. */
MRC_API int mrc_net_add_mass(mrc_net *net, double m, double x0, double v0, int *id);
/*! mrc_net_add_massless() : massless node starting at x0 (m). */
MRC_API int mrc_net_add_massless(mrc_net *net, double x0, int *id);
/*! mrc_net_add_spring() : f = k*(d - d0), k in N/m (>= 0), d0 in m the compression at zero force.
 *  Errors: MRC_ERR_NODE, MRC_ERR_SELF_LOOP, MRC_ERR_COEF. */
MRC_API int mrc_net_add_spring(mrc_net *net, int a, int b, double k, double d0, int *id);
/*! mrc_net_add_dashpot() : f = c*ddot, c in N s/m (>= 0). */
MRC_API int mrc_net_add_dashpot(mrc_net *net, int a, int b, double c, int *id);
/*! mrc_net_add_mra() : `count` (>= 1) identical devices in parallel, each with the parameters,
 *  commanded voltage and current state (y, z, u) of `device` (copied; the device is not retained).
 *  The element's force and energy are the totals over its devices. */
MRC_API int mrc_net_add_mra(mrc_net *net, int a, int b, const mrc_mra *device, int count, int *id);

/*! mrc_net_add_contact() : unilateral contact (Modelica's ElastoGap; Hunt-Crossley). With the
 *  penetration delta = d - gap, while closed
 *      exponent == 1:  f = k*delta + c*ddot                     (spring and dashpot in parallel)
 *      exponent != 1:  f = k*delta^p + c*delta^p*ddot,  p = exponent   (Hunt-Crossley)
 *  and 0 while open. The contact is closed exactly while delta > 0 and that force is > 0: it
 *  closes when delta becomes positive (or, delta > 0, the force would become positive) and opens
 *  when the force would become negative (no tension, no sticking), both events of a crash run
 *  located on the dense output with a restart (mrc_result_element_events). Outside a run
 *  (mrc_net_rhs, mrc_net_eval) the contact is taken closed while delta > 0.
 *  k in N/m (linear) or N/m^p (> 0), c in N s/m or N s/m^(p+1) (>= 0), gap in m (finite; any sign,
 *  a negative gap is an initial preload), exponent in [1, 4]. A contact gives a massless node no
 *  damping path (it may open). Errors naming the element: MRC_ERR_COEF (k, c), MRC_ERR_VALUE (gap,
 *  exponent), MRC_ERR_NODE, MRC_ERR_SELF_LOOP. */
MRC_API int mrc_net_add_contact(mrc_net *net, int a, int b, double k, double c, double gap, double exponent,
                                int *id);
/*! mrc_net_add_crush() : plastic crush element with memory (LS-DYNA's inelastic discrete spring).
 *  Loading curve F(d) piecewise linear through the n >= 1 points (d[i], F[i]): d[0] = 0, d
 *  strictly increasing, F >= 0, all finite; F is held at F[n-1] beyond the last point. With h the
 *  largest compression reached (a state, MRC_VAR_CRUSH_MAX, 0 at the start):
 *      loading   (d = h, ddot > 0):  f = F(d)
 *      unloading/reloading (d < h):  f = F(h) - k_u*(h - d), while f > 0 and d > 0
 *      free      otherwise:          f = 0   (permanent set h - F(h)/k_u; no tension)
 *  Every switch (loading to unloading at ddot = 0, reloading onto the curve at d = h, the force
 *  reaching 0, the contact again, each point of the curve passed while loading) is an event of a
 *  crash run. The absorbed energy splits into dissipated and stored (recoverable along k_u) states,
 *  MRC_VAR_CRUSH_DISSIPATED / _STORED. k_u in N/m must be finite and at least every segment's
 *  slope. Copied. Errors naming the element: MRC_ERR_VALUE (curve points), MRC_ERR_COEF (k_u),
 *  MRC_ERR_RANGE (n = 0), MRC_ERR_NULL, MRC_ERR_NODE, MRC_ERR_SELF_LOOP. */
MRC_API int mrc_net_add_crush(mrc_net *net, int a, int b, const double *d, const double *F, size_t n,
                              double k_unload, int *id);

/*! mrc_net_finalize() : validates the whole network and sizes every work array. Errors naming the
 *  offender: MRC_ERR_NO_MASS, MRC_ERR_FLOATING (massless node without a path of elements with
 *  c > 0 to a mass or fixed node), MRC_ERR_STATE (already finalised). */
MRC_API int mrc_net_finalize(mrc_net *net);

MRC_API int mrc_net_node_count(const mrc_net *net, int *count);
MRC_API int mrc_net_element_count(const mrc_net *net, int *count);
MRC_API int mrc_net_node_kind(const mrc_net *net, int node, int *kind);
MRC_API int mrc_net_element_kind(const mrc_net *net, int elem, int *kind);
/*! mrc_net_element_nodes() : the element's nodes a (vehicle side) and b (barrier side). */
MRC_API int mrc_net_element_nodes(const mrc_net *net, int elem, int *a, int *b);
/*! mrc_net_mra_count() : number of devices of an MRA element. */
MRC_API int mrc_net_mra_count(const mrc_net *net, int elem, int *count);

/*! mrc_net_set_initial() : initial x0 (m) and v0 (m/s) of a mass node, or x0 of a massless or
 *  fixed node (v0 must then be 0). Allowed before and after finalisation. */
MRC_API int mrc_net_set_initial(mrc_net *net, int node, double x0, double v0);
/*! mrc_net_set_mass() : mass (kg, > 0) of a mass node. */
MRC_API int mrc_net_set_mass(mrc_net *net, int node, double m);
/*! mrc_net_set_coef() : k of a spring (N/m) or c of a dashpot (N s/m), >= 0. */
MRC_API int mrc_net_set_coef(mrc_net *net, int elem, double value);
/*! mrc_net_set_mra_param() / get : a parameter of every device of an MRA element. */
MRC_API int mrc_net_set_mra_param(mrc_net *net, int elem, int key, double value);
MRC_API int mrc_net_get_mra_param(const mrc_net *net, int elem, int key, double *value);
/*! mrc_net_set_mra_state() : initial (y, z, u) of an MRA element's devices, state[3]. */
MRC_API int mrc_net_set_mra_state(mrc_net *net, int elem, const double *state);

/* Voltage of an MRA element: constant (default, the device's), a piecewise-linear schedule, or a
 * controller. The commanded voltage enters only through the filter, eq 7. */
MRC_API int mrc_net_set_voltage(mrc_net *net, int elem, double volts);
/*! mrc_net_set_voltage_schedule() : v(t) piecewise linear through n >= 1 points (t strictly
 *  increasing, v >= 0, all finite), held constant before the first and after the last. Copied. */
MRC_API int mrc_net_set_voltage_schedule(mrc_net *net, int elem, const double *t, const double *v, size_t n);
/*! Controller callback: given time t (s) and, for every node in id order, position x[i] (m) and
 *  velocity v[i] (m/s; massless nodes' from the force balance, fixed nodes' 0), writes the
 *  commanded voltage (V, finite, >= 0). Returns 0 ok, > 0 reject the step and retry smaller (adaptive
 *  methods), < 0 abort the run with MRC_ERR_CALLBACK. */
typedef int (*mrc_voltage_fn)(double t, size_t n_nodes, const double *x, const double *v,
                              double *volts, void *user);
MRC_API int mrc_net_set_voltage_controller(mrc_net *net, int elem, mrc_voltage_fn fn, void *user);

/*! mrc_net_state_size() : length of the flat state vector (finalised network). */
MRC_API int mrc_net_state_size(const mrc_net *net, size_t *n);
/* What a state index holds (pinned), for mrc_net_state_index. */
typedef enum mrc_state_var {
  MRC_VAR_NODE_X = 0,    /* item = node (mass or massless) */
  MRC_VAR_NODE_V = 1,    /* item = mass node */
  MRC_VAR_MRA_Y = 2,     /* item = MRA element */
  MRC_VAR_MRA_Z = 3,
  MRC_VAR_MRA_U = 4,
  MRC_VAR_ENERGY = 5,    /* item = element */
  MRC_VAR_CRUSH_MAX = 6,          /* item = crush element: largest compression reached (m) */
  MRC_VAR_CRUSH_DISSIPATED = 7,   /* item = crush element: plastic energy dissipated (J) */
  MRC_VAR_CRUSH_STORED = 8        /* item = crush element: recoverable energy stored (J) */
} mrc_state_var;
/*! mrc_net_state_index() : position of a variable in the flat state vector. */
MRC_API int mrc_net_state_index(const mrc_net *net, int var, int item, size_t *index);
/*! mrc_net_initial_state() : fills y[n] with the initial state (n = state size). */
MRC_API int mrc_net_initial_state(const mrc_net *net, double *y, size_t n);
/*! mrc_net_rhs() : dydt = f(t, y) of the finalised network. Returns 0; a controller's positive
 *  return (reject the step) as it is; MRC_ERR_CALLBACK when a controller aborts or commands a
 *  voltage that is not finite or negative (the errmsg says which and when); MRC_ERR_VALUE when an
 *  entry of dydt is not finite: an entry of y is not (the errmsg names its index and what it holds;
 *  the absorbed energies, which no derivative depends on, are not read), or finite values overflow
 *  (the errmsg names the derivative). dydt is then undefined. MRC_ERR_SINGULAR; MRC_ERR_STATE (not finalised, or
 *  called from inside a callback of this network); MRC_ERR_NULL. Allocates nothing. Not safe to
 *  call on one network from two threads at once (it uses the network's work arrays). The cost
 *  grows linearly with the network for chains and trees of massless nodes (their velocity system
 *  is factorised sparsely, in an order chosen at finalisation). */
MRC_API int mrc_net_rhs(mrc_net *net, double t, const double *y, double *dydt);
/*! mrc_net_rhs_callback() : the same evaluation as an mrc_rhs_fn with user = the network, for the
 *  integrators, which screen states and derivatives themselves: it does not check y and dydt for
 *  non-finite entries (a non-finite derivative makes an adaptive integrator retry a smaller step).
 *  Its other statuses are mrc_net_rhs's. */
MRC_API int mrc_net_rhs_callback(double t, const double *y, double *dydt, void *net);
/*! mrc_net_eval() : from a state y, every node's position, velocity and acceleration (arrays of
 *  n_nodes, may be NULL) and every element's compression, rate and force (arrays of n_elems,
 *  may be NULL). Errors as mrc_net_rhs (MRC_ERR_VALUE: y not finite, or a computed quantity
 *  overflows; the outputs are then untouched). Controllers are not called. */
MRC_API int mrc_net_eval(mrc_net *net, double t, const double *y, double *x, double *v, double *a,
                         double *d, double *ddot, double *f);

/* Reading back what was set, before or after finalisation (also from inside one of the network's
 * callbacks, where calls that evaluate or change the network return MRC_ERR_STATE). Errors of
 * every getter: MRC_ERR_NULL (net or an output required), MRC_ERR_NODE / MRC_ERR_ELEMENT (no such
 * id, or one of the wrong kind; the errmsg names it). */
/*! mrc_net_get_mass() : mass (kg) of a mass node (MRC_ERR_NODE for a fixed or massless node). */
MRC_API int mrc_net_get_mass(const mrc_net *net, int node, double *m);
/*! mrc_net_get_initial() : initial position x0 (m) and velocity v0 (m/s) of any node (a fixed
 *  node: its prescribed position and 0; a massless node: v0 = 0). Either output may be NULL. */
MRC_API int mrc_net_get_initial(const mrc_net *net, int node, double *x0, double *v0);
/*! mrc_net_get_coef() : k of a spring (N/m) or c of a dashpot (N s/m), as mrc_net_set_coef sets
 *  them. MRC_ERR_ELEMENT for an MRA element (its coefficients: mrc_net_get_mra_param). */
MRC_API int mrc_net_get_coef(const mrc_net *net, int elem, double *value);
/*! mrc_net_set_d0() : zero-force compression d0 (m, finite) of a spring, f = k*(d - d0); allowed
 *  before and after finalisation. Errors: MRC_ERR_NULL, MRC_ERR_ELEMENT (no such element, or not
 *  a spring), MRC_ERR_COEF (d0 not finite; the spring is unchanged), MRC_ERR_STATE (called from
 *  inside a callback of this network). */
MRC_API int mrc_net_set_d0(mrc_net *net, int elem, double d0);
/*! mrc_net_get_d0() : zero-force compression d0 (m) of a spring. */
MRC_API int mrc_net_get_d0(const mrc_net *net, int elem, double *d0);
/* How an MRA element's commanded voltage is given (pinned). */
typedef enum mrc_voltage_mode {
  MRC_VOLTAGE_CONSTANT = 0,  /* mrc_net_set_voltage (the default: the device's voltage) */
  MRC_VOLTAGE_SCHEDULE = 1,  /* mrc_net_set_voltage_schedule */
  MRC_VOLTAGE_CONTROLLER = 2 /* mrc_net_set_voltage_controller */
} mrc_voltage_mode;
/*! mrc_net_voltage_mode() : the mrc_voltage_mode of an MRA element into *mode. */
MRC_API int mrc_net_voltage_mode(const mrc_net *net, int elem, int *mode);
/*! mrc_net_get_voltage() : the constant commanded voltage (V) of an MRA element. MRC_ERR_STATE
 *  when its voltage is a schedule or a controller (see mrc_net_voltage_mode). */
MRC_API int mrc_net_get_voltage(const mrc_net *net, int elem, double *volts);
/*! mrc_net_get_voltage_schedule() : the points of an MRA element's voltage schedule. *n gets the
 *  number of points; with cap >= *n they are copied into t[0..*n-1] (s) and v[0..*n-1] (V). cap = 0
 *  asks for the count alone (t and v may then be NULL). Errors: MRC_ERR_NULL, MRC_ERR_ELEMENT,
 *  MRC_ERR_STATE (the voltage is not a schedule), MRC_ERR_RANGE (0 < cap < *n; nothing copied). */
MRC_API int mrc_net_get_voltage_schedule(const mrc_net *net, int elem, double *t, double *v, size_t cap,
                                         size_t *n);
/*! mrc_net_get_mra_state() : initial (y, z, u) of an MRA element's devices into state[3], as
 *  mrc_net_set_mra_state sets it (m, m, V). */
MRC_API int mrc_net_get_mra_state(const mrc_net *net, int elem, double *state);

/* ------------------------------------------------------------------------------------------------
 * Generic ODE integrators over any right-hand side y' = f(t, y).
 * ----------------------------------------------------------------------------------------------*/
/*! RHS callback: writes dydt[n]. Returns 0 ok, > 0 the step is rejected and retried smaller
 *  (adaptive methods; a fixed-step method fails with MRC_ERR_CALLBACK), < 0 abort. */
typedef int (*mrc_rhs_fn)(double t, const double *y, double *dydt, void *user);

/* Integration methods (pinned ids; new methods are appended). */
typedef enum mrc_method {
  MRC_METHOD_RK4 = 1,  /* classical Runge-Kutta, fixed step h, 4 RHS calls per step, cubic Hermite dense output */
  MRC_METHOD_RK45 = 2, /* Dormand-Prince 5(4), FSAL, PI control, 4th-order continuous extension */
  /* Crash runs only (mrc_sim_run), kept for compatibility: RK45 with the run formulation
   * MRC_FORMULATION_HYSTERESIS (see mrc_formulation), which is the way to ask for it now.
   * mrc_ode_create rejects it (MRC_ERR_METHOD). */
  MRC_METHOD_RK45_HYST = 3,
  /* Hairer-Wanner RODAS: 6-stage Rosenbrock method of order 4 with an embedded order-3 error
   * estimate, stiffly accurate and L-stable, order-3 continuous extension; each step solves with
   * one LU factorisation of W = I - h*gamma*J (gamma = 1/4). For stiff systems: its step follows
   * the accuracy asked for, not the fastest decaying mode. J = df/dy from the callback set by
   * mrc_ode_set_jacobian, else by central differences (2 (n + 1) RHS calls per Jacobian, df/dt
   * included). Same tolerances, step control, limits and statuses as RK45; a singular W is
   * retried with a smaller step, then fails with MRC_ERR_SINGULAR. Any system size; the work per
   * step grows as n^3. See docs/numerics.md. */
  MRC_METHOD_RODAS = 4,
  /* Stiffness switching (the LSODA idea): Dormand-Prince (RK45) while the problem is non-stiff,
   * RODAS in stiff phases. The explicit method tests for stiffness as Hairer's dopri5 does
   * (h*|lambda| estimated from its last two stages, above 3.0 on 15 accepted steps); the
   * implicit one switches back when h*rho(J) (rho: a power-iteration estimate of the spectral
   * radius of its Jacobian) stays below 1.6 on 5 accepted steps, i.e. when the explicit method
   * could take the same step stably. Same tolerances, options, statuses and dense output as the
   * two methods (each step's dense output is that of the method that took it); mrc_ode_init starts
   * explicit, except at a time inside the last accepted step (a restart at an event), where the
   * phase continues. MRC_STAT_JACOBIANS and MRC_STAT_LU count the stiff steps' work,
   * MRC_STAT_METHOD_SWITCHES the switches. The Jacobian is the callback of mrc_ode_set_jacobian,
   * else central differences; crash runs pass the network's analytic one (unless a voltage
   * controller is set). See docs/numerics.md ("Stiffness switching"). */
  MRC_METHOD_AUTO = 5 /* appended in 1.2 */
} mrc_method;

typedef struct mrc_ode_options {
  size_t size;       /* sizeof(mrc_ode_options), set by mrc_ode_options_init */
  int method;        /* mrc_method, default MRC_METHOD_RK45 */
  double rtol;       /* relative tolerance, default 1e-6 (adaptive methods), in [0, 1) */
  double atol;       /* absolute tolerance, default 1e-9, applied to every component */
  double h;          /* RK4: the fixed step (required, > 0); adaptive: first step (0 = automatic) */
  double hmin;       /* smallest allowed step, default 0 (= 1e-14 of |t| or of t_stop - t) */
  double hmax;       /* largest allowed step, default 0 (= unlimited) */
  int64_t max_steps; /* step attempts per run (counted from mrc_ode_init), default 10,000,000 */
} mrc_ode_options;

/*! mrc_ode_options_init() : defaults into *o; size = sizeof *o as the caller compiled it. */
MRC_API int mrc_ode_options_init(mrc_ode_options *o, size_t size);

typedef struct mrc_ode mrc_ode;
/*! mrc_ode_create() : integrator for n >= 1 components; opt NULL = the defaults. Errors:
 *  MRC_ERR_NULL, MRC_ERR_ARG (n = 0), MRC_ERR_SIZE, MRC_ERR_METHOD, MRC_ERR_VALUE (bad tolerance: not
 *  finite, negative, rtol >= 1 (an error as large as the solution; 1 % is 0.01), or both 0 for an
 *  adaptive method; bad step), MRC_ERR_NOMEM. */
MRC_API int mrc_ode_create(mrc_ode **out, size_t n, const mrc_ode_options *opt, const mrc_allocator *alloc);
/*! mrc_ode_free() : cannot fail; called from inside one of the integrator's own callbacks it does
 *  nothing (the step in progress uses the memory): free it after that call has returned. */
MRC_API void mrc_ode_free(mrc_ode *ode);
MRC_API const char *mrc_ode_errmsg(const mrc_ode *ode);
/*! mrc_ode_init() : (re)starts at (t0, y0[n]) with the callback; statistics are zeroed. Evaluates
 *  f(t0, y0) (one RHS call) and, for RK45 and RODAS with h = 0, one more for the starting step.
 *  A Jacobian set with mrc_ode_set_jacobian is kept.
 *  Errors: MRC_ERR_NULL, MRC_ERR_VALUE (t0 or y0 not finite), MRC_ERR_CALLBACK, MRC_ERR_NONFINITE,
 *  MRC_ERR_STATE (called from inside one of this integrator's own callbacks; nothing changes). */
MRC_API int mrc_ode_init(mrc_ode *ode, mrc_rhs_fn f, void *user, double t0, const double *y0);
/*! mrc_ode_step() : takes one accepted step, never beyond t_stop (> current time; +inf = no
 *  limit). On failure the time, state and dense output stay at the last accepted step: the time at
 *  which the failure happened. A failure that persists at the step floor (hmin, and never below
 *  1e-14 max(|t|, t_stop - t), so also near t = 0 for a finite t_stop) ends the step at once: MRC_ERR_NONFINITE (a non-finite value), MRC_ERR_SINGULAR (RODAS),
 *  MRC_ERR_STEP_UNDERFLOW (the error test, or a callback asking for a smaller step). RK4 cannot
 *  shrink its step: any failed attempt ends at once (a callback's request: MRC_ERR_CALLBACK).
 *  Errors also: MRC_ERR_MAX_STEPS, MRC_ERR_CALLBACK, MRC_ERR_ARG (t_stop), MRC_ERR_STATE (not
 *  initialised, or called from inside one of this integrator's own callbacks). */
MRC_API int mrc_ode_step(mrc_ode *ode, double t_stop);
/*! mrc_ode_evolve() : steps until the time reaches t_out exactly; y (may be NULL) gets y(t_out).
 *  Errors: those of mrc_ode_step; MRC_ERR_ARG (t_out not finite or before the current time). */
MRC_API int mrc_ode_evolve(mrc_ode *ode, double t_out, double *y);
/*! mrc_ode_dense() : y(t) from the continuous extension of the last accepted step,
 *  t in [t_prev, t] (a few ulps outside are clamped); at t_prev and t exactly the states there.
 *  Always finite: where the interpolant's
 *  coefficients overflow (states and h*f near DBL_MAX) it is the chord between the step's ends.
 *  Errors: MRC_ERR_STATE (no step yet), MRC_ERR_RANGE. */
MRC_API int mrc_ode_dense(const mrc_ode *ode, double t, double *y);
/*! mrc_ode_time(), mrc_ode_state() : current time and state (n values). */
MRC_API int mrc_ode_time(const mrc_ode *ode, double *t);
MRC_API int mrc_ode_state(const mrc_ode *ode, double *y);
/*! mrc_ode_last_step() : bounds of the last accepted step [t_prev, t] and the next step size
 *  (t_prev = t before the first step); each output may be NULL. */
MRC_API int mrc_ode_last_step(const mrc_ode *ode, double *t_prev, double *t, double *h_next);

/*! Jacobian callback (MRC_METHOD_RODAS): at time t and state y[n], with f[n] = f(t, y) already
 *  evaluated, writes dfdy[i*n + j] = d f_i / d y_j (row-major n x n) and dfdt[i] = d f_i / d t
 *  (leave it for an autonomous system). Both arrays are zeroed before the call, so only the
 *  nonzero entries need writing. Returns 0 ok, > 0 the step is rejected and retried smaller,
 *  < 0 abort (MRC_ERR_CALLBACK); a non-finite entry is treated like a non-finite derivative. */
typedef int (*mrc_jac_fn)(double t, const double *y, const double *f, double *dfdy, double *dfdt, void *user);
/*! mrc_ode_set_jacobian() : the Jacobian callback and its user pointer, used by MRC_METHOD_RODAS
 *  from the next Jacobian on (the explicit methods never call it); jac = NULL returns to finite
 *  differences. Kept across mrc_ode_init. Errors: MRC_ERR_NULL (ode), MRC_ERR_STATE (called from
 *  inside one of this integrator's own callbacks). */
MRC_API int mrc_ode_set_jacobian(mrc_ode *ode, mrc_jac_fn jac, void *user);

/* Statistics keys (pinned). */
typedef enum mrc_stat {
  MRC_STAT_STEPS = 0,     /* steps attempted */
  MRC_STAT_ACCEPTED = 1,  /* steps accepted */
  MRC_STAT_REJECTED = 2,  /* steps not accepted (error test, callback > 0, non-finite, singular,
                             failure) */
  MRC_STAT_RHS_CALLS = 3, /* right-hand side evaluations (with those of difference Jacobians) */
  MRC_STAT_JACOBIANS = 4, /* Jacobian evaluations (RODAS: callback or differences; else 0) */
  MRC_STAT_LU = 5,        /* LU factorisations of the stage matrix (RODAS; else 0) */
  MRC_STAT_METHOD_SWITCHES = 6, /* switches between the explicit and the implicit method (AUTO;
                                   else 0; appended in 1.2) */
  /* Number of keys in this version of the header: a loop bound and array size for code compiled
   * against it; it grows when keys are appended, so never store or exchange it. A library older
   * than the header answers a key it does not know with MRC_ERR_KEY. */
  MRC_STAT_COUNT = 7
} mrc_stat;
MRC_API int mrc_ode_stat(const mrc_ode *ode, int key, int64_t *value);

/* ------------------------------------------------------------------------------------------------
 * Crash runs and results.
 * ----------------------------------------------------------------------------------------------*/
/* How the network's state is evaluated during a run (pinned). Independent of the integration
 * method: every method of mrc_method runs either formulation. */
typedef enum mrc_formulation {
  /* every state as it is: the MRA's Bouc-Wen variable z is integrated by eq 3 (stiff at speed) */
  MRC_FORMULATION_PLAIN = 0,
  /* z of every MRA element in closed form along its relative stroke w = d - y (the law is
   * rate-independent; needs n = 2, A > 0, gamma + beta >= 0), which removes the MRA's stiffness;
   * each reversal of an element's relative stroke rate is an event located on the dense output,
   * where the integration restarts. The state's z is carried along (its rate is eq 3 at the
   * closed-form z) and set to the closed form's value at every event. See docs/numerics.md. */
  MRC_FORMULATION_HYSTERESIS = 1
} mrc_formulation;

/*! User monitor of a crash run (the counterpart of CVODE's root functions): at time t (s) and
 *  the flat state y, given every node's position x, velocity v and acceleration a (arrays of
 *  n_nodes) and every element's compression d, rate ddot and force f (arrays of n_elems), writes
 *  g[n_monitors]. The run locates the maximum, the minimum and every zero crossing of each g_k on
 *  the integrator's dense output, as it locates the built-in peaks. Called at the start, at every
 *  accepted step end and sample, and at the trial points of each refinement. Returns 0 ok;
 *  anything else stops the run with MRC_ERR_CALLBACK (there is no step to retry: the values
 *  locate, they do not steer). A non-finite g_k stops the run with MRC_ERR_CALLBACK too. While it
 *  runs, the network is busy: calls on it return MRC_ERR_STATE. */
typedef int (*mrc_monitor_fn)(double t, const double *y, const double *x, const double *v, const double *a,
                              const double *d, const double *ddot, const double *f, double *g, void *user);

typedef struct mrc_sim_options {
  size_t size;         /* sizeof(mrc_sim_options), set by mrc_sim_options_init */
  mrc_ode_options ode; /* method, tolerances and step limits (ode.size is set by init too) */
  double t_end;        /* end of the run, s (> 0), default 1.0 */
  double sample_dt;    /* interval of the stored series, s; 0 = store no series (peaks only),
                          default 1e-3. The last sample is at t_end. */
  int64_t peaks;       /* which extrema to locate: bit (1 << p) for each mrc_peak p, default
                          MRC_PEAKS_ALL. Locating fewer saves their refinement (a design sweep
                          that needs two peaks runs a third faster or more). */
  /* ---- appended after 1.0 (a 1.0-sized struct gets the defaults of what follows) ---- */
  int formulation;     /* mrc_formulation, default MRC_FORMULATION_PLAIN; ode.method =
                          MRC_METHOD_RK45_HYST means RK45 with MRC_FORMULATION_HYSTERESIS */
  size_t n_monitors;   /* number of user monitor values g[n_monitors], default 0 */
  mrc_monitor_fn monitor; /* the monitor (required when n_monitors > 0), default NULL */
  void *monitor_user;  /* passed to the monitor, default NULL */
} mrc_sim_options;

/* Every extremum kind, present and future (all bits set). */
#define MRC_PEAKS_ALL ((int64_t)-1)

MRC_API int mrc_sim_options_init(mrc_sim_options *o, size_t size);

typedef struct mrc_result mrc_result;
/*! mrc_sim_run() : integrates the finalised network from its initial state to t_end and returns a
 *  new result. Errors: those of mrc_ode_create/step, MRC_ERR_STATE (not finalised, or called from
 *  inside a callback of this network), MRC_ERR_VALUE (formulation unknown, or a state the
 *  hysteresis formulation cannot start from), MRC_ERR_METHOD (an MRA without the hysteresis
 *  formulation's closed form), MRC_ERR_NULL (n_monitors > 0 without a monitor), MRC_ERR_RANGE
 *  (more than 2^24 monitor values, or t_end / sample_dt above 1e8 samples),
 *  MRC_ERR_CALLBACK (a controller or monitor failed); the network's errmsg tells what and when.
 *  *out is NULL on failure. The network's work arrays are used, so one network runs in one
 *  thread at a time. The cost per step is proportional to the network's size whatever is
 *  located. */
MRC_API int mrc_sim_run(mrc_net *net, const mrc_sim_options *o, mrc_result **out);
MRC_API void mrc_result_free(mrc_result *r);

/*! mrc_result_sample_count() : number of stored samples (0 when sample_dt was 0). */
MRC_API int mrc_result_sample_count(const mrc_result *r, size_t *n);
/*! mrc_result_node_count() / element_count() : sizes of the network that was run. */
MRC_API int mrc_result_node_count(const mrc_result *r, int *n);
MRC_API int mrc_result_element_count(const mrc_result *r, int *n);
/*! mrc_result_state_size() : length of the flat state of the network that was run. */
MRC_API int mrc_result_state_size(const mrc_result *r, size_t *n);
/*! mrc_result_stat() : integrator statistics of the run (mrc_stat keys). */
MRC_API int mrc_result_stat(const mrc_result *r, int key, int64_t *value);

/* Series (pinned ids). Node series take a node id, element series an element id, time none. */
typedef enum mrc_series {
  MRC_SERIES_TIME = 0,        /* s */
  MRC_SERIES_NODE_X = 1,      /* m */
  MRC_SERIES_NODE_V = 2,      /* m/s */
  MRC_SERIES_NODE_A = 3,      /* m/s^2 (0 for fixed and massless nodes) */
  MRC_SERIES_ELEM_D = 4,      /* compression, m */
  MRC_SERIES_ELEM_DDOT = 5,   /* compression rate, m/s */
  MRC_SERIES_ELEM_FORCE = 6,  /* N, total over the element's devices */
  MRC_SERIES_ELEM_ENERGY = 7, /* absorbed energy int f ddot dt, J, total */
  MRC_SERIES_MRA_Y = 8,       /* MRA internal coordinate, m */
  MRC_SERIES_MRA_Z = 9,       /* MRA hysteretic variable, m */
  MRC_SERIES_MRA_U = 10,      /* MRA filtered voltage, V */
  MRC_SERIES_MRA_VOLTAGE = 11, /* MRA commanded voltage, V */
  MRC_SERIES_KINETIC_ENERGY = 12, /* total kinetic energy of the network, sum of m v^2 / 2, J (item
                                    ignored, as for TIME) */
  MRC_SERIES_CRUSH_MAX = 13,        /* crush element: largest compression reached, m */
  MRC_SERIES_CRUSH_DISSIPATED = 14, /* crush element: dissipated energy, J */
  MRC_SERIES_CRUSH_STORED = 15      /* crush element: stored (recoverable) energy, J */
} mrc_series;
/*! mrc_result_series() : copies the n stored samples of a series into out[n]; n must equal the
 *  sample count (out may be NULL when n is 0). MRA series need an MRA element.
 *  Errors: MRC_ERR_NULL, MRC_ERR_KEY, MRC_ERR_NODE, MRC_ERR_ELEMENT, MRC_ERR_RANGE. */
MRC_API int mrc_result_series(const mrc_result *r, int series, int item, double *out, size_t n);

/* Extrema over [0, t_end] (pinned ids), located on the integrator's continuous extension (not read
 * off samples) to the accuracy of the integration. Node peaks take a node, element peaks an element. */
typedef enum mrc_peak {
  MRC_PEAK_NODE_MAX_X = 0,       /* max x: crush of a vehicle node, m */
  MRC_PEAK_NODE_MAX_ABS_A = 1,   /* max |a| (deceleration), m/s^2; mass nodes */
  MRC_PEAK_NODE_MAX_ABS_V = 2,   /* max |v|, m/s */
  MRC_PEAK_ELEM_MAX_ABS_F = 3,   /* max |f|, N, total */
  MRC_PEAK_ELEM_MAX_ABS_D = 4,   /* max |d|, the stroke, m */
  MRC_PEAK_ELEM_MAX_ENERGY = 5,  /* max of the running absorbed energy, J, total */
  MRC_PEAK_ELEM_MAX_FD = 6,      /* max of f*d (force times compression), J, total */
  MRC_PEAK_COUNT = 7
} mrc_peak;
/*! mrc_result_peak() : value of an extremum and the time it happens (either may be NULL).
 *  Errors: MRC_ERR_KEY, MRC_ERR_NODE, MRC_ERR_ELEMENT, MRC_ERR_STATE (the run's options.peaks did
 *  not ask for this kind). */
MRC_API int mrc_result_peak(const mrc_result *r, int peak, int item, double *value, double *time);
/*! mrc_result_final_state() : the flat state at t_end into y[n] (n = the network's state size). */
MRC_API int mrc_result_final_state(const mrc_result *r, double *y, size_t n);

/* Which extremum of a user monitor (pinned). */
typedef enum mrc_monitor_extremum { MRC_MONITOR_MAX = 0, MRC_MONITOR_MIN = 1 } mrc_monitor_extremum;
/*! mrc_result_monitor_count() : the run's n_monitors. Errors: MRC_ERR_NULL. */
MRC_API int mrc_result_monitor_count(const mrc_result *r, size_t *n);
/*! mrc_result_monitor() : the maximum or minimum (which: mrc_monitor_extremum) of monitor value
 *  g_k over [0, t_end] and the time it happens (either output may be NULL), located on the dense
 *  output to the accuracy of the integration; never beyond a value at a step end or a sample.
 *  Errors: MRC_ERR_NULL, MRC_ERR_RANGE (k >= n_monitors), MRC_ERR_KEY (which). */
MRC_API int mrc_result_monitor(const mrc_result *r, size_t k, int which, double *value, double *time);
/*! mrc_result_monitor_crossings() : the zero crossings of g_k in time order: where the sign of
 *  g_k differs between two consecutive step ends (a crossing and recrossing inside one step is
 *  not seen, as with CVODE's root functions), located on the dense output to about 1e-14 of the
 *  time. *count gets the number of crossings; the first min(count, cap) are written to times[]
 *  (s) and directions[] (+1 rising, -1 falling; directions may be NULL, times may be NULL when
 *  cap is 0). Errors: MRC_ERR_NULL, MRC_ERR_RANGE (k >= n_monitors). */
MRC_API int mrc_result_monitor_crossings(const mrc_result *r, size_t k, double *times, int *directions, size_t cap,
                                         size_t *count);
/*! mrc_result_work_energy() : the work-energy balance of the run. With KE the network's kinetic
 *  energy and E_e each element's absorbed energy int f ddot dt (its state), the residual
 *  R(t) = KE(0) - KE(t) - sum_e E_e(t) is 0 for the exact solution; it is checked at every
 *  accepted step end. *ke0 = KE(0) (J), *residual_max = max |R| over the step ends (J),
 *  *residual_end = R(t_end) (J); each may be NULL. A residual of the order of the run's
 *  tolerance times KE(0) says the integration kept the balance. Errors: MRC_ERR_NULL. */
MRC_API int mrc_result_work_energy(const mrc_result *r, double *ke0, double *residual_max, double *residual_end);
/* The mode switches of contact and crush elements recorded by a run (pinned values). */
typedef enum mrc_element_event {
  MRC_EVENT_CONTACT_CLOSE = 0, /* contact starts */
  MRC_EVENT_CONTACT_OPEN = 1,  /* contact ends (separation) */
  MRC_EVENT_CRUSH_UNLOAD = 2,  /* crush element leaves its loading curve (ddot = 0) */
  MRC_EVENT_CRUSH_RELOAD = 3,  /* crush element back on its loading curve (d = largest compression) */
  MRC_EVENT_CRUSH_FREE = 4,    /* crush element's force reaches 0 (separation at the permanent set) */
  MRC_EVENT_CRUSH_TOUCH = 5,   /* crush element carries force again after being free */
  MRC_EVENT_CRUSH_POINT = 6    /* a point of the loading curve passed while loading */
} mrc_element_event;
/*! mrc_result_element_events() : the mode switches of element `elem` in time order, each located
 *  on the dense output to about 1e-14 of the time (the integration restarts there). *count gets
 *  their number; the first min(count, cap) are written to times[] (s), kinds[]
 *  (mrc_element_event) and rates[] (the compression rate ddot at the event, m/s: at
 *  MRC_EVENT_CONTACT_OPEN or MRC_EVENT_CRUSH_FREE, minus the separation velocity). Any output
 *  array may be NULL. Elements without modes have no events. Errors: MRC_ERR_NULL,
 *  MRC_ERR_ELEMENT. */
MRC_API int mrc_result_element_events(const mrc_result *r, int elem, double *times, int *kinds, double *rates,
                                      size_t cap, size_t *count);

/*! Scalar function for mrc_maximize: writes g(t) into *value. Returns 0, or nonzero to stop the
 *  search (mrc_maximize then returns MRC_ERR_CALLBACK). */
typedef int (*mrc_scalar_fn)(double t, double *value, void *user);
/*! mrc_maximize() : the maximum of g on [a, b] by Brent's method (golden section with parabolic
 *  steps) from a starting point x0 in [a, b], to a tolerance tol (> 0) in t; the ends a and b are
 *  candidates too, so a maximum on the boundary is found as such. For a g unimodal on [a, b], such
 *  as a quantity on an integrator's dense output over a few steps (what crash runs use it for).
 *  g is only ever called at points of [a, b], at most 203 times. *t_max and *g_max (either may be
 *  NULL) get the maximiser and the maximum.
 *  Errors: MRC_ERR_NULL (g), MRC_ERR_VALUE (non-finite input, a > b, x0 outside, tol <= 0),
 *  MRC_ERR_CALLBACK (g returned nonzero), MRC_ERR_NONFINITE (g gave a NaN or an infinity: the
 *  search stops at that point, an infinite maximum being no answer). Outputs are untouched on
 *  failure. */
MRC_API int mrc_maximize(mrc_scalar_fn g, void *user, double a, double b, double x0, double tol, double *t_max,
                         double *g_max);

/* ------------------------------------------------------------------------------------------------
 * The paper's eight models, built from primitive elements through the network API (pinned ids).
 * ----------------------------------------------------------------------------------------------*/
typedef enum mrc_model {
  MRC_MODEL_1DOF_BASE = 0,         /* M -[k2 | c2]- barrier */
  MRC_MODEL_1DOF_INTEGRATED = 1,   /* M -[k2 | c2 | N x MRA]- barrier */
  MRC_MODEL_1DOF_EXTENDED = 2,     /* M -[N x MRA]- s -[k2 | c2]- barrier */
  MRC_MODEL_2DOF_BASE = 3,         /* M2 -[k4 | c4]- M1 -[k3 | c3]- barrier */
  MRC_MODEL_2DOF_INTEGRATED_M1 = 4,/* M2 -[k4 | c4]- M1 -[k3 | c3 | N x MRA]- barrier */
  MRC_MODEL_2DOF_EXTENDED_M1 = 5,  /* M2 -[k4 | c4]- M1 -[N x MRA]- s1 -[k3 | c3]- barrier */
  MRC_MODEL_2DOF_INTEGRATED_M2 = 6,/* M2 -[k4 | c4 | N x MRA]- M1 -[k3 | c3]- barrier */
  MRC_MODEL_2DOF_EXTENDED_M2 = 7,  /* M2 -[N x MRA]- s2 -[k4 | c4]- M1 -[k3 | c3]- barrier */
  MRC_MODEL_COUNT = 8
} mrc_model;

typedef struct mrc_model_options {
  size_t size;        /* sizeof(mrc_model_options), set by mrc_model_options_init */
  double speed;       /* impact speed v0, m/s (> 0), default 35 km/h = 9.7222 m/s */
  double voltage;     /* commanded MRA voltage, V, default 2.25 */
  int mra_count;      /* devices per MRA element, default 2 */
  double u0;          /* initial filtered voltage u(0), V, default 0 (switched on at impact) */
  double x0;          /* accumulator offset of eq 1, m, default 0.143 */
  const mrc_mra *mra; /* other MRA parameters, or NULL for Table 2 (its x0 is replaced by x0) */
  double m;           /* 1-DoF mass M, kg, default 873 */
  double k2, c2;      /* 1-DoF structure, N/m and N s/m, default 344150 and 2427 */
  double m1, m2;      /* 2-DoF front and cabin masses, kg, default 582 and 291 */
  double k3, c3;      /* barrier-M1 structure, default 74681 N/m and 18176 N s/m */
  double k4, c4;      /* M1-M2 structure, default 45821 N/m and 11196 N s/m */
  /* Appended in 1.1 (a caller with the 1.0 struct gets the defaults: both options off, so the
   * models are exactly the paper's). */
  int occupant;          /* 1: an occupant mass belted to the cabin (M or M2) by a contact element
                            (a = occupant, b = cabin) with the belt's slack as its gap; default 0 */
  double occupant_mass;  /* kg (> 0), default 75 */
  double belt_slack;     /* m (>= 0), default 0.02 */
  double belt_k, belt_c; /* belt stiffness N/m (> 0) and damping N s/m (>= 0), default 1e5 and 2e3 */
  int barrier_contact;   /* 1: the barrier-side structure (k2|c2, k3|c3) acts through a contact with
                            the barrier (no tension: the vehicle separates and flies off); default 0 */
} mrc_model_options;

/*! mrc_model_options_init() : the defaults above into *o; size = sizeof *o as the caller compiled
 *  it (a later, larger struct is cleared and its known fields filled). Errors: MRC_ERR_NULL,
 *  MRC_ERR_SIZE (smaller than this first version). */
MRC_API int mrc_model_options_init(mrc_model_options *o, size_t size);
/*! mrc_model_name() : "1dof_base", ..., "2dof_extended_m2"; NULL if unknown. */
MRC_API const char *mrc_model_name(int model);
/*! mrc_model_build() : a new finalised network of the model (o = NULL: the defaults). Every node
 *  starts at x = 0, every mass with v = speed toward the barrier; the MRA element holds mra_count
 *  devices with the parameters of o->mra (or Table 2), x0 = o->x0, commanded voltage o->voltage and
 *  state (y, z, u) = (0, 0, u0). Ids in creation order (what mrc_model_role_id returns):
 *    1-DoF nodes   0 barrier, 1 M, 2 s (extended);        elements 0 k2, 1 c2, 2 MRA;
 *    2-DoF nodes   0 barrier, 1 M1, 2 M2, 3 s1 or s2;     elements 0 k3, 1 c3, 2 k4, 3 c4, 4 MRA;
 *  where the series node s (s1, s2) replaces the vehicle-side end of the structure it is in series
 *  with. With o->occupant, one more mass node (the belted occupant, at x = 0 with v = speed) and one
 *  more element (the belt: contact from the occupant to the cabin, gap belt_slack, stiffness belt_k,
 *  damping belt_c, exponent 1) come last. With o->barrier_contact the barrier-side structure's
 *  spring is a contact (same k, gap 0, exponent 1) that also carries the structure's c, and its
 *  dashpot carries 0; when the structure ends at a massless series node (extended M1 models) the
 *  dashpot keeps c (the node's damping path) and the contact carries k alone. Both off: exactly
 *  the networks above. All fields of *o are checked whichever model is built: speed and masses finite and > 0,
 *  voltage, u0 and the structure's k and c finite and >= 0, x0 finite, mra_count >= 1.
 *  Errors: MRC_ERR_NULL (out), MRC_ERR_MODEL, MRC_ERR_SIZE (o->size below the first version's),
 *  MRC_ERR_VALUE (a bad option), MRC_ERR_FLOATING (a series node without damping), MRC_ERR_NOMEM.
 *  *out is NULL on failure; mrc_model_check says why. */
MRC_API int mrc_model_build(int model, const mrc_model_options *o, const mrc_allocator *alloc, mrc_net **out);

/* Roles of a model's nodes and elements (pinned). */
typedef enum mrc_model_role {
  MRC_ROLE_OCCUPANT = 0, /* node: M (1-DoF) or M2, the occupant cabin */
  MRC_ROLE_FRONT = 1,    /* node: M (1-DoF) or M1, the front mass */
  MRC_ROLE_BARRIER = 2,  /* node: the fixed barrier */
  MRC_ROLE_MRA = 3,      /* element: the MRA element (MRC_ERR_MODEL for base models) */
  MRC_ROLE_SERIES = 4,   /* node: the massless series node of extended models */
  MRC_ROLE_BELTED = 5,   /* node: the belted occupant (with mrc_model_options.occupant; the last node) */
  MRC_ROLE_BELT = 6      /* element: the belt, a contact (with mrc_model_options.occupant; the last element) */
} mrc_model_role;
/*! mrc_model_role_id() : the node or element id that plays a role in a model (see
 *  mrc_model_build). Errors: MRC_ERR_NULL, MRC_ERR_MODEL (unknown model or role, or a role the
 *  model does not have). */
MRC_API int mrc_model_role_id(int model, int role, int *id);

/*! mrc_model_check() : the status mrc_model_build(model, o) returns (o = NULL: the defaults), and
 *  its reason in msg (cap bytes, NUL-terminated and truncated to fit; msg may be NULL or cap 0):
 *  the options field at fault ("mrc_model_options.speed = -1 m/s must be finite and > 0"), or the
 *  network's own message when the model cannot be assembled (e.g. a series node left without
 *  damping: MRC_ERR_FLOATING naming the node and its elements). mrc_model_build has no handle to
 *  carry a message when it fails; call this to learn why. "" on success. It builds the model
 *  (with malloc/free) and frees it. */
MRC_API int mrc_model_check(int model, const mrc_model_options *o, char *msg, size_t cap);

/* ------------------------------------------------------------------------------------------------
 * Weighted product method (paper eq 16): m alternatives scored on n criteria.
 *   r_ij = min_i x_ij / x_ij (criterion minimised) or x_ij / max_i x_ij (maximised),
 *   w_ij = r_ij ^ weight_j (the cells of the paper's Tables 8 and 10),  score_i = prod_j w_ij.
 * ----------------------------------------------------------------------------------------------*/
typedef enum mrc_wpm_sense { MRC_WPM_MINIMIZE = 0, MRC_WPM_MAXIMIZE = 1 } mrc_wpm_sense;
/*! mrc_wpm() : x is m*n row-major (alternative i, criterion j), every value finite and > 0;
 *  weights[n] finite and >= 0; sense[n] of mrc_wpm_sense, or NULL for all minimised. Outputs
 *  normalized (r, m*n), weighted (w, m*n) and scores[m]; each may be NULL.
 *  Errors: MRC_ERR_NULL, MRC_ERR_RANGE (m or n is 0), MRC_ERR_VALUE, MRC_ERR_KEY (sense). */
MRC_API int mrc_wpm(size_t m, size_t n, const double *x, const double *weights, const int *sense,
                    double *normalized, double *weighted, double *scores);

/* ------------------------------------------------------------------------------------------------
 * Crash severity: the standard metrics of a vehicle pulse and the SAE J211-1 / ISO 6487 channel
 * filter. A pulse is an acceleration history a(t) along the direction of travel (negative while
 * the vehicle slows) of a vehicle that moves at v0 > 0 at the first time t0; its velocity is
 * v(t) = v0 + int_t0^t a and its displacement since t0 is x(t) = int_t0^t v. A pulse set from
 * samples is the piecewise-linear interpolant of them: every metric is computed exactly on that
 * interpolant (its integrals in closed form, its extrema and crossings located on it to rounding),
 * so the metrics of samples converge to those of the sampled signal as the samples get denser.
 * g = 9.81 m/s^2 throughout. Each metric comes with the time(s) it is attained. A metric whose
 * condition the record never meets returns MRC_ERR_NOT_ATTAINED, one that needs a longer record
 * MRC_ERR_RANGE; either way the pulse's errmsg says what was reached, and the pulse stays usable.
 * ----------------------------------------------------------------------------------------------*/
#define MRC_G 9.81 /* m/s^2, the g of every severity output */

typedef struct mrc_pulse mrc_pulse;

/* Channels of a pulse (pinned): the longitudinal one is set by mrc_pulse_set, the others (for the
 * ASI only) by mrc_pulse_set_axis. */
typedef enum mrc_axis {
  MRC_AXIS_X = 0, /* longitudinal, along the direction of travel */
  MRC_AXIS_Y = 1, /* lateral */
  MRC_AXIS_Z = 2  /* vertical */
} mrc_axis;

/*! mrc_pulse_create() : an empty pulse (set it before computing metrics), reusable for any number
 *  of pulses: it keeps the storage of the longest one. Errors: MRC_ERR_NULL, MRC_ERR_ARG (half an
 *  allocator), MRC_ERR_NOMEM. *out is NULL on failure. */
MRC_API int mrc_pulse_create(mrc_pulse **out, const mrc_allocator *alloc);
/*! mrc_pulse_free() : releases the pulse; NULL is a no-op. */
MRC_API void mrc_pulse_free(mrc_pulse *p);
/*! mrc_pulse_errmsg() : detailed text of the last failure on this pulse ("" if none). */
MRC_API const char *mrc_pulse_errmsg(const mrc_pulse *p);
/*! mrc_pulse_set() : the pulse from n >= 2 samples: times t[n] (s, finite, strictly increasing),
 *  longitudinal accelerations a[n] (m/s^2, finite) and the speed v0 (m/s, finite, > 0) at t[0].
 *  The data are copied; lateral and vertical channels are cleared. On failure the pulse is empty.
 *  Errors: MRC_ERR_NULL, MRC_ERR_RANGE (n < 2), MRC_ERR_VALUE (the errmsg names the sample; also
 *  finite data whose velocity, displacement or span overflows), MRC_ERR_NOMEM. */
MRC_API int mrc_pulse_set(mrc_pulse *p, const double *t, const double *a, size_t n, double v0);
/*! mrc_pulse_set_axis() : a lateral (MRC_AXIS_Y) or vertical (MRC_AXIS_Z) channel a[n] (m/s^2,
 *  finite) at the times of the pulse, used by mrc_pulse_asi; a = NULL removes it. n must be the
 *  pulse's sample count. Errors: MRC_ERR_NULL (p), MRC_ERR_STATE (no pulse set), MRC_ERR_KEY
 *  (axis), MRC_ERR_RANGE (n), MRC_ERR_VALUE. */
MRC_API int mrc_pulse_set_axis(mrc_pulse *p, int axis, const double *a, size_t n);
/*! mrc_pulse_size() : the pulse's sample count (its knots for a pulse of mrc_pulse_run; 0 when no
 *  pulse is set). Errors: MRC_ERR_NULL. */
MRC_API int mrc_pulse_size(const mrc_pulse *p, size_t *n);
/*! mrc_pulse_channel() : copies channel `axis` (mrc_axis) of the pulse, as set or filtered, into
 *  a[n] (m/s^2); n must be the pulse's sample count. Errors: MRC_ERR_NULL, MRC_ERR_STATE (no pulse
 *  set, or that channel not set), MRC_ERR_KEY (axis), MRC_ERR_RANGE (n). */
MRC_API int mrc_pulse_channel(mrc_pulse *p, int axis, double *a, size_t n);
/*! mrc_pulse_filter() : filters every channel of the pulse in place by mrc_cfc_filter (class cfc).
 *  Errors: those of mrc_cfc_filter, MRC_ERR_STATE (no pulse set); the errmsg names the sample at
 *  fault. On failure the pulse is unchanged. */
MRC_API int mrc_pulse_filter(mrc_pulse *p, double cfc);

/*! mrc_pulse_run() : runs the crash (mrc_sim_run with options o, NULL = defaults) and makes the
 *  pulse that of mass node `node`, taken from the run itself, not from its samples: the node's
 *  exact state (x, v, a) at t = 0 and every accepted step end, joined by the quintic Hermite
 *  through position, velocity and acceleration at both ends, a continuous extension with error
 *  O(h^6) in x for a step h (on segments too short for its rounding, a few ns, the cubic Hermite
 *  of the velocity or a linear a); the sample times and refinement trial points in between are
 *  knots of the same curve. v0 is the node's initial velocity (it must be > 0 for the metrics that need
 *  it). The caller's monitor, if any, runs as usual (its values come first; one more, constant,
 *  is appended for the recorder). *out (may be NULL) gets the run's result. HIC's window ends run
 *  over the knots, so store samples (sample_dt 1e-4) for HIC to 10 kHz resolution; every other
 *  metric is located on the continuous pulse. The pulse has one channel: mrc_pulse_set_axis and
 *  mrc_pulse_filter return MRC_ERR_STATE on it. Errors: those of mrc_sim_run (the errmsg carries
 *  the network's), MRC_ERR_NULL, MRC_ERR_NODE (not a mass node), MRC_ERR_SIZE, MRC_ERR_NOMEM. On
 *  failure the pulse is empty. */
MRC_API int mrc_pulse_run(mrc_pulse *p, mrc_net *net, const mrc_sim_options *o, int node, mrc_result **out);

/* Every metric below: Errors MRC_ERR_NULL (p), MRC_ERR_STATE (no pulse set), and those named;
 * ASI, PHD and HIC also MRC_ERR_NONFINITE when the value overflows (HIC of a mean beyond about
 * 1e120 g). Each output pointer may be NULL. Outputs are untouched on failure. */

/*! mrc_pulse_asi() : Acceleration Severity Index (EN 1317-1):
 *    ASI = max over t of sqrt((ax_bar/(12 g))^2 + (ay_bar/(9 g))^2 + (az_bar/(10 g))^2),
 *  where a_bar(t) = (1/0.05 s) int_t^(t+0.05 s) a is the 50 ms moving average, over windows inside
 *  the record; channels not set count as 0. *time = the start t of the worst window (s).
 *  Errors: MRC_ERR_RANGE (record shorter than 50 ms). */
MRC_API int mrc_pulse_asi(mrc_pulse *p, double *asi, double *time);
/*! mrc_pulse_thiv() : Theoretical Head Impact Velocity (EN 1317-1, longitudinal): a free head keeps
 *  v0 while the vehicle slows; at the first time t* its displacement relative to the vehicle,
 *  int_t0^t (v0 - v), reaches 0.6 m, THIV = v0 - v(t*) converted to km/h. *time = t* (s).
 *  Errors: MRC_ERR_NOT_ATTAINED (the head never travels 0.6 m; the errmsg says how far it goes). */
MRC_API int mrc_pulse_thiv(mrc_pulse *p, double *thiv_kmh, double *time);
/*! mrc_pulse_phd() : Post-impact Head Deceleration (EN 1317-1): max over windows [t, t + 10 ms]
 *  inside [t*, end of record] (t* of mrc_pulse_thiv) of |10 ms mean of a|, in g. *time = the
 *  window's start (s). Errors: MRC_ERR_NOT_ATTAINED (as THIV), MRC_ERR_RANGE (the record ends less
 *  than 10 ms after t*). */
MRC_API int mrc_pulse_phd(mrc_pulse *p, double *phd_g, double *time);
/*! mrc_pulse_olc() : Occupant Load Criterion (Euro NCAP; Kuebler et al.): a virtual occupant moves
 *  freely at v0 until its displacement relative to the vehicle is 65 mm (time t1), then slows at
 *  a constant deceleration OLC so that at a time t2 its velocity equals the vehicle's and its
 *  relative displacement is exactly 300 mm. The two conditions leave one equation in t2,
 *    (v0 + v(t2)) (t2 - t1) / 2 - (x(t2) - x(t1)) = 0.235 m,
 *  whose first root after t1 is t2; OLC = (v0 - v(t2)) / (t2 - t1) / g. *t1, *t2 in s.
 *  Errors: MRC_ERR_NOT_ATTAINED (65 mm, or the 300 mm condition, never met in the record). */
MRC_API int mrc_pulse_olc(mrc_pulse *p, double *olc_g, double *t1, double *t2);
/*! mrc_pulse_hic() : Head Injury Criterion of the longitudinal channel over windows no longer than
 *  `window` (s, > 0; 0.015 for HIC15, 0.036 for HIC36):
 *    HIC = max over t1 < t2 <= t1 + window of (t2 - t1) * ((1/(t2 - t1)) int_t1^t2 |a| / g)^2.5.
 *  Window ends run over the samples and, for windows of the full length, over every sample as
 *  either end (the other end interpolated), so on a pulse sampled at step h the value is within
 *  O(h^2) of the interpolant's supremum. *t1, *t2: the window (s). Cost: every pair of samples
 *  less than `window` apart in the part of the record whose |a| could beat the best window found
 *  (the search starts at the peak |a| and skips the rest by a bound): 5 ms for HIC36 of a 0.3 s
 *  record at 10 kHz, 0.4 s at 100 kHz; a 1 MHz record is best decimated first.
 *  Errors: MRC_ERR_VALUE (window not finite or <= 0). */
MRC_API int mrc_pulse_hic(mrc_pulse *p, double window, double *hic, double *t1, double *t2);
/*! mrc_pulse_delta_v() : velocity change v0 - min over the record of v (m/s), and the time of that
 *  minimum (s): for a vehicle that rebounds it includes the rebound speed. */
MRC_API int mrc_pulse_delta_v(mrc_pulse *p, double *delta_v, double *time);
/*! mrc_pulse_max_decel() : maximum deceleration max over the record of -a, in g, and its time (s). */
MRC_API int mrc_pulse_max_decel(mrc_pulse *p, double *decel_g, double *time);
/*! mrc_pulse_crush() : dynamic crush, the largest displacement x(t) (m) over the record, and its
 *  time (s): a time where v falls to rest (within 1e-9 v0, the rounding of the integrated pulse).
 *  Errors: MRC_ERR_NOT_ATTAINED (the vehicle still moves forward at the end of the record, further
 *  than at any stop: the crush is still growing). */
MRC_API int mrc_pulse_crush(mrc_pulse *p, double *crush, double *time);
/*! mrc_pulse_rebound() : rebound velocity max(0, -min v) (m/s, speed away from the barrier) and the
 *  time of the minimum of v (s). 0 when the vehicle never moves backwards in the record. */
MRC_API int mrc_pulse_rebound(mrc_pulse *p, double *rebound, double *time);

/*! mrc_cfc_filter() : SAE J211-1 (ISO 6487) channel frequency class filter of x[n] sampled at times
 *  t[n] into y[n] (y may be x): the two-pole Butterworth low-pass of the standard,
 *    wd = 2 pi CFC 2.0775, wa = tan(wd T/2), D = 1 + sqrt(2) wa + wa^2,
 *    a0 = a2 = wa^2/D, a1 = 2 a0, b1 = -2 (wa^2 - 1)/D, b2 = (-1 + sqrt(2) wa - wa^2)/D,
 *    Y[i] = a0 X[i] + a1 X[i-1] + a2 X[i-2] + b1 Y[i-1] + b2 Y[i-2],
 *  run forward and then backward over the data: four poles, no phase shift, gain 1 at DC and
 *  -3 dB at about 5/3 CFC (Hz). Each pass starts as if the signal had held its first value
 *  forever, so a constant passes unchanged. CFC 60, 180, 600 and 1000 are the standard's classes;
 *  any cfc > 0 is accepted. T is the step of the uniform grid from t[0] to t[n-1]; every t[i] must
 *  lie within 1 % of T of its grid point. Errors: MRC_ERR_NULL, MRC_ERR_RANGE (n < 2),
 *  MRC_ERR_VALUE (cfc not finite or <= 0, a value not finite or beyond 1e300 in magnitude, t not
 *  increasing),
 *  MRC_ERR_SAMPLING (non-uniform sampling, or fewer than 10 samples per second per unit of CFC,
 *  i.e. 1/T < 10 CFC). y is untouched on failure. */
MRC_API int mrc_cfc_filter(const double *t, const double *x, size_t n, double cfc, double *y);

/* ------------------------------------------------------------------------------------------------
 * Batch runs: many crashes of one finalised network, one per row of a table of parameter values.
 * A batch is created over a network and run options; input columns say what each value of a row
 * sets (a pinned target with an item and a key), output columns what each value of an output row
 * holds. mrc_batch_run then, for every row: sets the row's values in column order, runs the crash
 * exactly as mrc_sim_run would with the batch's options (the outputs are those of mrc_sim_run on
 * the network so set, bit for bit), writes the output row and its status, and undoes the row's
 * settings in reverse order. So every row is the original network with that row's values, rows are
 * independent of each other and of their order, and the network is left as it was. The integrator,
 * the formulation, the working set and the result are allocated once per mrc_batch_run call and
 * reused by every row: nothing is allocated per row (except the store of user monitors' zero
 * crossings, which grows only past the most any earlier row needed). A failing row (a value its
 * setter refuses, a run that fails) gets its status and NaN outputs; the other rows are computed.
 * The library creates no threads: for parallel studies give each thread its own network and batch.
 * ----------------------------------------------------------------------------------------------*/
typedef struct mrc_batch mrc_batch;

/* What an input column sets (pinned). item is a node or element id; key as stated. */
typedef enum mrc_batch_input {
  MRC_BATCH_IN_MASS = 0,      /* kg (> 0), mass node item (mrc_net_set_mass); key unused */
  MRC_BATCH_IN_X0 = 1,        /* m, initial position of node item, v0 kept (mrc_net_set_initial) */
  MRC_BATCH_IN_V0 = 2,        /* m/s, initial velocity of mass node item, x0 kept */
  MRC_BATCH_IN_SPEED = 3,     /* m/s, initial velocity of every mass node (item unused): the impact
                                 speed of the paper's models */
  MRC_BATCH_IN_COEF = 4,      /* k (N/m) of spring item or c (N s/m) of dashpot item, >= 0 */
  MRC_BATCH_IN_D0 = 5,        /* m, zero-force compression of spring item (mrc_net_set_d0) */
  MRC_BATCH_IN_MRA_PARAM = 6, /* parameter key (mrc_mra_param) of MRA element item */
  MRC_BATCH_IN_VOLTAGE = 7,   /* V (>= 0), constant commanded voltage of MRA element item (whose
                                 voltage must be constant when the batch runs) */
  MRC_BATCH_IN_MRA_STATE = 8  /* initial state component key (mrc_mra_state) of MRA element item */
} mrc_batch_input;

/* What an output column holds (pinned). */
typedef enum mrc_batch_output {
  MRC_BATCH_OUT_PEAK = 0,         /* value of extremum key (mrc_peak) of node or element item, as
                                     mrc_result_peak (the kind must be in the options' peaks) */
  MRC_BATCH_OUT_PEAK_TIME = 1,    /* its time, s */
  MRC_BATCH_OUT_MONITOR = 2,      /* extremum key (mrc_monitor_extremum) of user monitor value
                                     item (0 <= item < n_monitors), as mrc_result_monitor */
  MRC_BATCH_OUT_MONITOR_TIME = 3, /* its time, s */
  MRC_BATCH_OUT_WORK_ENERGY = 4,  /* key mrc_batch_energy, J (mrc_result_work_energy); item unused */
  MRC_BATCH_OUT_STAT = 5,         /* integrator statistic key (mrc_stat) as a double; item unused */
  MRC_BATCH_OUT_FINAL_STATE = 6,  /* component item of the flat state at t_end; key unused */
  MRC_BATCH_OUT_METRIC = 7,       /* severity metric key (mrc_batch_metric) of the pulse of mass
                                     node item, as mrc_pulse_run and the metric's mrc_pulse_*
                                     function give it with the batch's options (appended in 1.2) */
  MRC_BATCH_OUT_METRIC_TIME = 8   /* the time that function gives with it, s (appended in 1.2) */
} mrc_batch_output;

/* The work-energy numbers of MRC_BATCH_OUT_WORK_ENERGY (pinned). */
typedef enum mrc_batch_energy {
  MRC_BATCH_KE0 = 0,          /* initial kinetic energy KE(0) */
  MRC_BATCH_RESIDUAL_MAX = 1, /* max |R| over the step ends */
  MRC_BATCH_RESIDUAL_END = 2  /* R(t_end) */
} mrc_batch_energy;

/*! mrc_batch_create() : a batch over the finalised network net (which must outlive it) with run
 *  options o (copied; read by the one options helper, so an older, smaller struct works), with no
 *  columns yet. Allocates with the network's allocator. Errors: MRC_ERR_NULL, MRC_ERR_STATE (net
 *  not finalised), MRC_ERR_SIZE, MRC_ERR_VALUE (t_end or sample_dt), MRC_ERR_NOMEM; the network's
 *  errmsg says why. *out is NULL on failure. */
MRC_API int mrc_batch_create(mrc_net *net, const mrc_sim_options *o, mrc_batch **out);
/*! mrc_batch_free() : releases the batch (not its network); NULL is a no-op. */
MRC_API void mrc_batch_free(mrc_batch *b);
/*! mrc_batch_errmsg() : detailed text of the last failure ("" if none): of a call on the batch, or
 *  after mrc_batch_run the first failing row's, naming the row and column ("row 3, input column 1
 *  (c0a of MRA element 4): ..."), or the row and the run's own message. */
MRC_API const char *mrc_batch_errmsg(const mrc_batch *b);
/*! mrc_batch_add_input() : appends an input column setting target (mrc_batch_input) of item, key;
 *  *column (may be NULL) gets its index. Checked against the network now. Errors (the errmsg names
 *  the column): MRC_ERR_NULL, MRC_ERR_KEY (unknown target, MRA parameter or state key),
 *  MRC_ERR_NODE / MRC_ERR_ELEMENT (no such item, or one of the wrong kind), MRC_ERR_NOMEM. */
MRC_API int mrc_batch_add_input(mrc_batch *b, int target, int item, int key, size_t *column);
/*! mrc_batch_add_output() : appends an output column (mrc_batch_output) of item, key; *column (may
 *  be NULL) gets its index. Errors: MRC_ERR_NULL, MRC_ERR_KEY (unknown output, peak, extremum,
 *  statistic or energy key), MRC_ERR_NODE / MRC_ERR_ELEMENT (item of the wrong kind for the peak),
 *  MRC_ERR_RANGE (monitor value or state component out of range), MRC_ERR_STATE (a peak kind the
 *  options' peaks do not locate), MRC_ERR_NOMEM. */
MRC_API int mrc_batch_add_output(mrc_batch *b, int output, int item, int key, size_t *column);
/*! mrc_batch_input_count(), mrc_batch_output_count() : numbers of columns. Errors: MRC_ERR_NULL. */
MRC_API int mrc_batch_input_count(const mrc_batch *b, size_t *n);
MRC_API int mrc_batch_output_count(const mrc_batch *b, size_t *n);
/*! mrc_batch_run() : runs `rows` cases. in is rows x in_width row-major (in_width = the number of
 *  input columns; in may be NULL when it is 0), out rows x out_width (out_width = the number of
 *  output columns), status[rows] gets each row's status (MRC_OK, or the setter's or the run's
 *  failure, that row's outputs then NaN). A non-finite input value fails its row with
 *  MRC_ERR_VALUE. *failed (may be NULL) gets the number of failed rows; the errmsg tells the first
 *  one's row, column and reason. Returns MRC_OK when every row was attempted, whatever their
 *  statuses. Errors of the call itself (no row run, outputs untouched): MRC_ERR_NULL,
 *  MRC_ERR_RANGE (in_width or out_width not the column count), MRC_ERR_STATE (called from inside a
 *  callback of the network; a voltage column on an element whose voltage is not constant), those
 *  of mrc_sim_run's set-up (options, MRC_ERR_NOMEM). Uses the network's work arrays: one
 *  network (and its batches) runs in one thread at a time. */
MRC_API int mrc_batch_run(mrc_batch *b, size_t rows, const double *in, size_t in_width, double *out,
                          size_t out_width, int *status, size_t *failed);

/* Severity metrics of MRC_BATCH_OUT_METRIC (pinned; appended in 1.2). A batch with metric columns
 * records the pulse of each node they name during every row's run, exactly as mrc_pulse_run does
 * (a monitor value of its own per node, after the options' user monitors, which keep their
 * indices), so a row's metrics are those of mrc_pulse_run on the network so set, bit for bit, and
 * its other outputs those of mrc_sim_run. A metric that a row's pulse does not attain, or needs a
 * longer record for (THIV's 0.6 m, OLC's 300 mm, ASI's 50 ms...), gives NaN in its column and the
 * metric's status (MRC_ERR_NOT_ATTAINED, MRC_ERR_RANGE) as the row's status, the row's other
 * columns still written; the errmsg names the row, the column and why. The pulse storage grows
 * only past the longest pulse any earlier row recorded. HIC windows end at the run's knots (step
 * ends and samples: store samples, sample_dt 1e-4, for HIC to 10 kHz resolution). The time of
 * each metric (MRC_BATCH_OUT_METRIC_TIME) is the one its function returns first: the window start
 * (ASI, PHD, HIC: t1), t* (THIV), t2 (OLC), the time of the minimum velocity (delta-v, rebound),
 * of the peak deceleration, of the maximum crush. */
typedef enum mrc_batch_metric {
  MRC_BATCH_METRIC_ASI = 0,       /* mrc_pulse_asi, dimensionless */
  MRC_BATCH_METRIC_THIV = 1,      /* mrc_pulse_thiv, km/h */
  MRC_BATCH_METRIC_PHD = 2,       /* mrc_pulse_phd, g */
  MRC_BATCH_METRIC_OLC = 3,       /* mrc_pulse_olc, g */
  MRC_BATCH_METRIC_HIC15 = 4,     /* mrc_pulse_hic over windows <= 0.015 s */
  MRC_BATCH_METRIC_HIC36 = 5,     /* mrc_pulse_hic over windows <= 0.036 s */
  MRC_BATCH_METRIC_DELTA_V = 6,   /* mrc_pulse_delta_v, m/s */
  MRC_BATCH_METRIC_MAX_DECEL = 7, /* mrc_pulse_max_decel, g */
  MRC_BATCH_METRIC_CRUSH = 8,     /* mrc_pulse_crush, m */
  MRC_BATCH_METRIC_REBOUND = 9,   /* mrc_pulse_rebound, m/s */
  MRC_BATCH_METRIC_COUNT = 10     /* number of metrics (grows when metrics are appended) */
} mrc_batch_metric;

#ifdef __cplusplus
}
#endif
#endif /* MRCRASH_H */
