/* test_net_eval.c -- the network's compiled evaluator (src/net_eval.c) against an evaluation
 * written here from the element laws of include/mrcrash.h: positions from the state, massless
 * velocities from the force balance assembled node by node and solved by dense Gaussian
 * elimination, element forces, node accelerations and every derivative. Checked on random states
 * of a network that mixes every element kind (springs, dashpots, MRAs with constant, scheduled and
 * controlled voltages, linear and Hunt-Crossley contacts, a crush element) with mass, fixed and
 * massless nodes, massless nodes solved alone and a cluster of them solved together; through
 * mrc_net_rhs and mrc_net_eval (modes from the state) and through a run's formulation, plain and
 * hysteresis-exact (modes and the closed-form z from the formulation's per-step data, z by the
 * closed form of eq 3 for n = 2 written here); after parameters change on the finalised network;
 * a massless node between a spring and a dashpot solved exactly (v = k (d - d0) / c); and no
 * allocation in any evaluation (a counting allocator). Linked to the static library: the
 * formulations are private (src/net_run.h). */
#include "mrc_test.h"

#include "net_run.h"

#include <stdlib.h>
#include <string.h>

/* ---- the test network -------------------------------------------------------------------- */

enum { NN = 7, NE = 17, MAXS = 96 };
enum { WALL = 0, M1 = 1, M2 = 2, S1 = 3, C1 = 4, C2 = 5, S2 = 6 };

/* What the test knows of each element, as it was added (or set later). */
typedef struct elem_law {
  int kind, a, b;
  double k, d0, c;                /* spring, dashpot, contact */
  double gap, expo;               /* contact */
  double cd[3], cf[3], ku;        /* crush, 3 curve points */
  int ncurve;
  double p[MRC_MRA_PARAM_COUNT];  /* MRA */
  int count;
  int vmode;                      /* 0 constant, 1 schedule, 2 controller */
  double volts;
  double st[2], sv[2];            /* schedule, 2 points */
} elem_law;

typedef struct fixture {
  mrc_net *net;
  elem_law law[NE];
  int ne;
  int node_kind[NN];
  double mass[NN], x0[NN];
  size_t n, ix[NN], iv[NN], is[NE], ie[NE];
} fixture;

/* The controller: 0.5 V + 0.02 V s/m * |v of M2|. */
static int controller(double t, size_t n, const double *x, const double *v, double *volts, void *user) {
  (void)t;
  (void)n;
  (void)x;
  (void)user;
  *volts = 0.5 + 0.02 * fabs(v[M2]);
  return 0;
}

static void add_law(fixture *F, const elem_law *L) { F->law[F->ne++] = *L; }

static void add_spring(fixture *F, int a, int b, double k, double d0) {
  elem_law L;
  memset(&L, 0, sizeof L);
  L.kind = MRC_ELEMENT_SPRING, L.a = a, L.b = b, L.k = k, L.d0 = d0;
  assert_ok(mrc_net_add_spring(F->net, a, b, k, d0, NULL));
  add_law(F, &L);
}

static void add_dashpot(fixture *F, int a, int b, double c) {
  elem_law L;
  memset(&L, 0, sizeof L);
  L.kind = MRC_ELEMENT_DASHPOT, L.a = a, L.b = b, L.c = c;
  assert_ok(mrc_net_add_dashpot(F->net, a, b, c, NULL));
  add_law(F, &L);
}

static void add_contact(fixture *F, int a, int b, double k, double c, double gap, double expo) {
  elem_law L;
  memset(&L, 0, sizeof L);
  L.kind = MRC_ELEMENT_CONTACT, L.a = a, L.b = b, L.k = k, L.c = c, L.gap = gap, L.expo = expo;
  assert_ok(mrc_net_add_contact(F->net, a, b, k, c, gap, expo, NULL));
  add_law(F, &L);
}

static void add_mra(fixture *F, int a, int b, int count, int vmode) {
  elem_law L;
  mrc_mra *dev = NULL;
  const double s0[3] = {0.0, 0.0, 0.0};
  int id, key;
  memset(&L, 0, sizeof L);
  L.kind = MRC_ELEMENT_MRA, L.a = a, L.b = b, L.count = count, L.vmode = vmode, L.volts = 1.75;
  assert_ok(mrc_mra_create(&dev, NULL));
  assert_ok(mrc_mra_set_voltage(dev, L.volts));
  assert_ok(mrc_mra_set_state(dev, s0));
  assert_ok(mrc_net_add_mra(F->net, a, b, dev, count, &id));
  mrc_mra_free(dev);
  for (key = 0; key < MRC_MRA_PARAM_COUNT; key++) assert_ok(mrc_net_get_mra_param(F->net, id, key, &L.p[key]));
  if (vmode == 1) {
    L.st[0] = 0.0, L.st[1] = 0.02, L.sv[0] = 0.25, L.sv[1] = 2.5;
    assert_ok(mrc_net_set_voltage_schedule(F->net, id, L.st, L.sv, 2));
  } else if (vmode == 2) {
    assert_ok(mrc_net_set_voltage_controller(F->net, id, controller, NULL));
  }
  add_law(F, &L);
}

static void add_crush(fixture *F, int a, int b) {
  elem_law L;
  memset(&L, 0, sizeof L);
  L.kind = MRC_ELEMENT_CRUSH, L.a = a, L.b = b, L.ncurve = 3, L.ku = 4.0e6;
  L.cd[0] = 0.0, L.cd[1] = 0.05, L.cd[2] = 0.2;
  L.cf[0] = 1.0e4, L.cf[1] = 6.0e4, L.cf[2] = 8.0e4;
  assert_ok(mrc_net_add_crush(F->net, a, b, L.cd, L.cf, 3, L.ku, NULL));
  add_law(F, &L);
}

/* Wall (x = 0.01 m) and masses M1, M2; S1 a massless node alone (M1 -[MRA]- S1 -[k | c]- wall);
 * C1, C2 a cluster (M2 -[c]- C1 -[c]- C2 -[k | c]- wall, and M1 -[k]- C1); S2 alone next to it
 * (C2 -[k]- S2 -[MRA, scheduled]- wall: a spring joins no cluster); between the masses a spring,
 * a dashpot, a controlled MRA, a linear contact; M2 -[Hunt-Crossley contact]- wall and
 * M1 -[crush]- wall. */
/* The test network; with `massive`, nodes S1 .. S2 are masses instead of massless nodes, so the
 * network is evaluated in one pass (no massless balance) with the same elements in the same
 * order. */
static void build_net(fixture *F, const mrc_allocator *alloc, int massive) {
  int i, id;
  memset(F, 0, sizeof *F);
  assert_ok(mrc_net_create(&F->net, alloc));
  assert_ok(mrc_net_add_fixed(F->net, 0.01, &id));
  assert_ok(mrc_net_add_mass(F->net, 900.0, 0.3, 8.0, &id));
  assert_ok(mrc_net_add_mass(F->net, 350.0, 0.5, 9.0, &id));
  for (i = S1; i <= S2; i++) {
    if (massive)
      assert_ok(mrc_net_add_mass(F->net, 20.0 + 5.0 * i, 0.1, 3.0, &id));
    else
      assert_ok(mrc_net_add_massless(F->net, 0.1, &id));
  }
  add_mra(F, M1, S1, 2, 0);
  add_spring(F, S1, WALL, 3.0e5, 0.02);
  add_dashpot(F, S1, WALL, 2.5e3);
  add_dashpot(F, M2, C1, 1.2e3);
  add_dashpot(F, C1, C2, 3.0e3);
  add_spring(F, C2, WALL, 2.0e5, -0.01);
  add_dashpot(F, C2, WALL, 1.5e3);
  add_spring(F, M1, C1, 1.0e5, 0.0);
  add_spring(F, C2, S2, 7.0e4, 0.03);
  add_mra(F, S2, WALL, 1, 1);
  add_spring(F, M1, M2, 5.0e4, 0.1);
  add_dashpot(F, M2, M1, 800.0);
  add_mra(F, M2, M1, 1, 2);
  add_contact(F, M2, M1, 2.0e5, 600.0, 0.05, 1.0);
  add_contact(F, M2, WALL, 1.0e7, 2.0e4, 0.2, 1.5);
  add_crush(F, M1, WALL);
  add_spring(F, S2, M2, 0.0, 0.0); /* k = 0: a spring that carries nothing still sums */
  assert_int_equal(F->ne, NE);
  assert_ok(mrc_net_finalize(F->net));
  assert_ok(mrc_net_state_size(F->net, &F->n));
  assert_true(F->n <= MAXS);
  for (i = 0; i < NN; i++) {
    double v0;
    assert_ok(mrc_net_node_kind(F->net, i, &F->node_kind[i]));
    assert_ok(mrc_net_get_initial(F->net, i, &F->x0[i], &v0));
    F->ix[i] = F->iv[i] = (size_t)-1;
    if (F->node_kind[i] == MRC_NODE_MASS) assert_ok(mrc_net_get_mass(F->net, i, &F->mass[i]));
    if (F->node_kind[i] != MRC_NODE_FIXED) assert_ok(mrc_net_state_index(F->net, MRC_VAR_NODE_X, i, &F->ix[i]));
    if (F->node_kind[i] == MRC_NODE_MASS) assert_ok(mrc_net_state_index(F->net, MRC_VAR_NODE_V, i, &F->iv[i]));
  }
  for (i = 0; i < NE; i++) {
    F->is[i] = (size_t)-1;
    if (F->law[i].kind == MRC_ELEMENT_MRA) assert_ok(mrc_net_state_index(F->net, MRC_VAR_MRA_Y, i, &F->is[i]));
    if (F->law[i].kind == MRC_ELEMENT_CRUSH) assert_ok(mrc_net_state_index(F->net, MRC_VAR_CRUSH_MAX, i, &F->is[i]));
    assert_ok(mrc_net_state_index(F->net, MRC_VAR_ENERGY, i, &F->ie[i]));
  }
}

static void build(fixture *F, const mrc_allocator *alloc) { build_net(F, alloc, 0); }

/* ---- random states ------------------------------------------------------------------------ */

static double unit(uint64_t *s) {
  *s = *s * 6364136223846793005ull + 1442695040888963407ull;
  return (double)(*s >> 11) * (1.0 / 9007199254740992.0);
}

static double uniform(uint64_t *s, double lo, double hi) { return lo + (hi - lo) * unit(s); }

/* Crash-sized: positions in [0, 0.4] m (contacts open and closed, the crush element loading and
 * unloading), mass velocities in [-12, 12] m/s, MRA y in [-0.1, 0.4] m, z inside the Bouc-Wen
 * bounds, u in [0, 2.5] V, crush largest compression in [0, 0.25] m, energies in [0, 1e4] J. */
static void random_state(const fixture *F, uint64_t *seed, double *y) {
  int i;
  for (i = 0; i < NN; i++) {
    if (F->ix[i] != (size_t)-1) y[F->ix[i]] = uniform(seed, 0.0, 0.4);
    if (F->iv[i] != (size_t)-1) y[F->iv[i]] = uniform(seed, -12.0, 12.0);
  }
  for (i = 0; i < NE; i++) {
    if (F->law[i].kind == MRC_ELEMENT_MRA) {
      y[F->is[i]] = uniform(seed, -0.1, 0.4);
      y[F->is[i] + 1] = uniform(seed, -6.0e-3, 6.0e-3);
      y[F->is[i] + 2] = uniform(seed, 0.0, 2.5);
    } else if (F->law[i].kind == MRC_ELEMENT_CRUSH) {
      y[F->is[i]] = uniform(seed, 0.0, 0.25);
      y[F->is[i] + 1] = uniform(seed, 0.0, 1e3);
      y[F->is[i] + 2] = uniform(seed, 0.0, 1e3);
    }
    y[F->ie[i]] = uniform(seed, 0.0, 1e4);
  }
}

/* ---- the evaluation from the element laws ------------------------------------------------- */

/* The crush loading curve on segment s (extended linearly; the last point's is flat), its slope. */
static double curve_on(const elem_law *L, int s, double d, double *slope) {
  *slope = s + 1 < L->ncurve ? (L->cf[s + 1] - L->cf[s]) / (L->cd[s + 1] - L->cd[s]) : 0.0;
  return L->cf[s] + *slope * (d - L->cd[s]);
}

/* The segment holding d: the last point at or below it (0 below the curve). */
static int segment_of(const elem_law *L, double d) {
  int s = 0;
  while (s + 1 < L->ncurve && L->cd[s + 1] <= d) s++;
  return s;
}

/* The crush element's mode (0 free, 1 unloading or reloading, 2 loading), force and curve slope at
 * compression d, largest compression h: from the state, or from the formulation's data md
 * (loading: the segment; otherwise the force at h). */
static int crush_law(const elem_law *L, double d, double h, const double *md, double *f, double *slope) {
  int mode, seg = 0;
  double fh;
  *slope = 0.0;
  if (md != NULL) {
    mode = (int)md[0];
    fh = md[1];
    if (mode == 2) seg = (int)md[1];
  } else {
    fh = h > 0.0 ? curve_on(L, segment_of(L, h), h, slope) : 0.0;
    mode = d > 0.0 && d >= h ? 2 : (d > 0.0 && fh - L->ku * (h - d) > 0.0 ? 1 : 0);
    if (mode == 2) seg = segment_of(L, d);
  }
  *f = mode == 2 ? curve_on(L, seg, d, slope) : mode == 1 ? fh - L->ku * (h - d) : 0.0;
  return mode;
}

/* The index among the elements with modes (contact, crush) of element i, as the data lists them. */
static int modal_index(const fixture *F, int i) {
  int j, n = 0;
  for (j = 0; j < i; j++) n += F->law[j].kind == MRC_ELEMENT_CONTACT || F->law[j].kind == MRC_ELEMENT_CRUSH;
  return n;
}

/* Bouc-Wen z along a stretch of direction s from the turning point (w_r, theta_r), n = 2:
 * p = s z obeys dp/dxi = A - (gamma + beta) p^2 (p >= 0) or A + (gamma - beta) p^2 (p < 0) in
 * xi = s (w - w_r), and theta is the phase with dp/dtheta = that rate, theta(0) = 0. */
static double closed_z(const double *p, const double *ref, double w) {
  const double s = ref[0], theta = ref[2] + s * (w - ref[1]);
  const double A = p[MRC_MRA_A], a = p[MRC_MRA_GAMMA] + p[MRC_MRA_BETA], b = p[MRC_MRA_GAMMA] - p[MRC_MRA_BETA];
  double pz;
  if (theta >= 0.0)
    pz = a > 0.0 ? sqrt(A / a) * tanh(sqrt(A * a) * theta) : A * theta;
  else if (b > 0.0)
    pz = sqrt(A / b) * tan(sqrt(A * b) * theta);
  else if (b < 0.0)
    pz = sqrt(A / -b) * tanh(sqrt(-A * b) * theta);
  else
    pz = A * theta;
  return s * pz;
}

/* What the evaluation must give. */
typedef struct reference {
  double x[NN], v[NN], a[NN];
  double d[NE], dd[NE], f[NE], volts[NE];
  double dydt[MAXS];
} reference;

/* Modes (when not NULL: 2 doubles per contact and crush element, in element order, the
 * formulation's data) and MRA references (when not NULL: 3 per MRA, (s, w_r, theta_r)). */
typedef struct run_data {
  const double *modes, *refs;
} run_data;

/* f0 and c of element i at compression d, state y. */
static void affine(const fixture *F, int i, const double *y, double d, const run_data *rd, double *f0, double *c,
                   double *zout) {
  const elem_law *L = &F->law[i];
  const int nmodal = modal_index(F, i);
  int j, nmra = 0;
  for (j = 0; j < i; j++) nmra += F->law[j].kind == MRC_ELEMENT_MRA;
  *f0 = 0.0;
  *c = 0.0;
  switch (L->kind) {
  case MRC_ELEMENT_SPRING:
    *f0 = L->k * (d - L->d0);
    return;
  case MRC_ELEMENT_DASHPOT:
    *c = L->c;
    return;
  case MRC_ELEMENT_CONTACT: {
    const double delta = d - L->gap;
    const int closed = rd->modes != NULL ? rd->modes[2 * nmodal] == 1.0 : delta > 0.0;
    if (!closed) return;
    if (L->expo == 1.0) {
      *f0 = L->k * delta;
      *c = L->c;
    } else {
      const double dp = delta > 0.0 ? pow(delta, L->expo) : 0.0;
      *f0 = L->k * dp;
      *c = L->c * dp;
    }
    return;
  }
  case MRC_ELEMENT_CRUSH: {
    double slope;
    (void)crush_law(L, d, y[F->is[i]], rd->modes != NULL ? rd->modes + 2 * nmodal : NULL, f0, &slope);
    return;
  }
  default: {
    const double *p = L->p, *st = y + F->is[i];
    const double z = rd->refs != NULL ? closed_z(p, rd->refs + 3 * nmra, d - st[0]) : st[1];
    const double u = st[2];
    const double alpha = p[MRC_MRA_ALPHA_A] + p[MRC_MRA_ALPHA_B] * u;
    const double c0 = p[MRC_MRA_C0A] + p[MRC_MRA_C0B] * u, c1 = p[MRC_MRA_C1A] + p[MRC_MRA_C1B] * u;
    /* F = c1 ydot + k1 (d - x0), ydot = (alpha z + c0 ddot + k0 (d - y)) / (c0 + c1) */
    *f0 = L->count * (c1 * (alpha * z + p[MRC_MRA_K0] * (d - st[0])) / (c0 + c1) + p[MRC_MRA_K1] * (d - p[MRC_MRA_X0]));
    *c = L->count * c0 * c1 / (c0 + c1);
    *zout = z;
    return;
  }
  }
}

static void evaluate(const fixture *F, double t, const double *y, const run_data *rd, reference *R) {
  double f0[NE], c[NE], z[NE], A[NN * NN], b[NN], fs[NN];
  int ml[NN], nml = 0, i;
  memset(R, 0, sizeof *R);
  for (i = 0; i < NN; i++) {
    R->x[i] = F->node_kind[i] == MRC_NODE_FIXED ? F->x0[i] : y[F->ix[i]];
    R->v[i] = F->node_kind[i] == MRC_NODE_MASS ? y[F->iv[i]] : 0.0;
    ml[i] = F->node_kind[i] == MRC_NODE_MASSLESS ? nml++ : -1;
  }
  for (i = 0; i < NE; i++) {
    R->d[i] = R->x[F->law[i].a] - R->x[F->law[i].b];
    affine(F, i, y, R->d[i], rd, &f0[i], &c[i], &z[i]);
  }
  /* force balance at every massless node j: sum over its elements of sigma (f0 + c (v_a - v_b))
   * = 0, sigma = -1 where j is the element's a side, +1 where it is b */
  memset(A, 0, sizeof A);
  memset(b, 0, sizeof b);
  for (i = 0; i < NE; i++) {
    const int ends[2] = {F->law[i].a, F->law[i].b};
    int s;
    for (s = 0; s < 2; s++) {
      const int row = ml[ends[s]];
      const double sigma = s == 0 ? -1.0 : 1.0;
      int q;
      if (row < 0) continue;
      b[row] -= sigma * f0[i];
      for (q = 0; q < 2; q++) {
        const double sv = q == 0 ? 1.0 : -1.0; /* v_a - v_b */
        if (ml[ends[q]] >= 0)
          A[row * nml + ml[ends[q]]] += sigma * c[i] * sv;
        else
          b[row] -= sigma * c[i] * sv * R->v[ends[q]];
      }
    }
  }
  mrc_test_dense_solve(A, b, nml);
  for (i = 0; i < NN; i++)
    if (ml[i] >= 0) R->v[i] = b[ml[i]];
  memset(fs, 0, sizeof fs);
  for (i = 0; i < NE; i++) {
    const elem_law *L = &F->law[i];
    R->dd[i] = R->v[L->a] - R->v[L->b];
    R->f[i] = f0[i] + c[i] * R->dd[i];
    fs[L->a] -= R->f[i];
    fs[L->b] += R->f[i];
    R->dydt[F->ie[i]] = R->f[i] * R->dd[i];
  }
  for (i = 0; i < NN; i++) {
    if (F->node_kind[i] == MRC_NODE_MASS) {
      R->a[i] = fs[i] / F->mass[i];
      R->dydt[F->iv[i]] = R->a[i];
    }
    if (F->node_kind[i] != MRC_NODE_FIXED) R->dydt[F->ix[i]] = R->v[i];
  }
  for (i = 0; i < NE; i++) {
    const elem_law *L = &F->law[i];
    const double *st = y + (F->is[i] != (size_t)-1 ? F->is[i] : 0);
    if (L->kind == MRC_ELEMENT_MRA) {
      const double *p = L->p, u = st[2], d = R->d[i], dd = R->dd[i];
      const double zz = rd->refs != NULL ? z[i] : st[1];
      const double alpha = p[MRC_MRA_ALPHA_A] + p[MRC_MRA_ALPHA_B] * u;
      const double c0 = p[MRC_MRA_C0A] + p[MRC_MRA_C0B] * u, c1 = p[MRC_MRA_C1A] + p[MRC_MRA_C1B] * u;
      const double ydot = (alpha * zz + c0 * dd + p[MRC_MRA_K0] * (d - st[0])) / (c0 + c1), w = dd - ydot;
      double volts = L->volts;
      if (L->vmode == 1)
        volts = t <= L->st[0] ? L->sv[0] : t >= L->st[1] ? L->sv[1] : L->sv[0] + (L->sv[1] - L->sv[0]) * (t - L->st[0]) / (L->st[1] - L->st[0]);
      else if (L->vmode == 2)
        volts = 0.5 + 0.02 * fabs(R->v[M2]);
      R->volts[i] = volts;
      R->dydt[F->is[i]] = ydot;
      /* eq 3, n = 2 */
      R->dydt[F->is[i] + 1] = -p[MRC_MRA_GAMMA] * fabs(w) * zz * fabs(zz) - p[MRC_MRA_BETA] * w * zz * zz + p[MRC_MRA_A] * w;
      R->dydt[F->is[i] + 2] = -p[MRC_MRA_ETA] * (u - volts);
    } else if (L->kind == MRC_ELEMENT_CRUSH) {
      /* loading: h follows d, the stored energy follows the curve's recoverable part; unloading
       * and reloading: all of f ddot is stored; free: nothing */
      const double d = R->d[i], dd = R->dd[i], f = R->f[i];
      double sl, fc, stored = 0.0;
      const int m = modal_index(F, i);
      const int mode = crush_law(L, d, st[0], rd->modes != NULL ? rd->modes + 2 * m : NULL, &fc, &sl);
      R->dydt[F->is[i]] = mode == 2 ? dd : 0.0;
      if (mode == 2) {
        if (d > 0.0) stored = (f <= L->ku * d ? f * sl / L->ku : sl * d + f - L->ku * d) * dd;
      } else if (mode == 1) {
        stored = f * dd;
      }
      R->dydt[F->is[i] + 2] = stored;
      R->dydt[F->is[i] + 1] = f * dd - stored;
    }
  }
}

/* Agreement to rounding: the two evaluations sum and solve in different orders. */
#define RTOL 1e-10
#define ATOL 1e-8

static void check_dydt(const fixture *F, const double *dydt, const reference *R) {
  size_t k;
  for (k = 0; k < F->n; k++) {
    if (!(fabs(dydt[k] - R->dydt[k]) <= ATOL + RTOL * fabs(R->dydt[k])))
      print_error("dydt[%zu] differs\n", k);
    assert_close(dydt[k], R->dydt[k], RTOL, ATOL);
  }
}

static void check_outputs(const double *x, const double *v, const double *a, const double *d, const double *dd,
                          const double *f, const reference *R) {
  int i;
  for (i = 0; i < NN; i++) {
    assert_close(x[i], R->x[i], RTOL, ATOL);
    assert_close(v[i], R->v[i], RTOL, ATOL);
    assert_close(a[i], R->a[i], RTOL, ATOL);
  }
  for (i = 0; i < NE; i++) {
    assert_close(d[i], R->d[i], RTOL, ATOL);
    assert_close(dd[i], R->dd[i], RTOL, ATOL);
    assert_close(f[i], R->f[i], RTOL, ATOL);
  }
}

/* ---- tests -------------------------------------------------------------------------------- */

/* mrc_net_rhs and mrc_net_eval on random states, modes from the state. */
static void check_public_evaluations(int massive) {
  fixture F;
  uint64_t seed = 0x9e3779b97f4a7c15ull;
  double y[MAXS], dydt[MAXS], x[NN], v[NN], a[NN], d[NE], dd[NE], f[NE];
  reference R;
  run_data rd = {NULL, NULL};
  int k, open = 0, closed = 0;
  build_net(&F, NULL, massive);
  for (k = 0; k < 300; k++) {
    const double t = 0.025 * unit(&seed);
    random_state(&F, &seed, y);
    evaluate(&F, t, y, &rd, &R);
    assert_ok(mrc_net_rhs(F.net, t, y, dydt));
    check_dydt(&F, dydt, &R);
    assert_ok(mrc_net_eval(F.net, t, y, x, v, a, d, dd, f));
    check_outputs(x, v, a, d, dd, f, &R);
    if (R.d[13] > F.law[13].gap) closed++; else open++;
  }
  /* both modes of the contact were visited */
  assert_int_not_equal(open, 0);
  assert_int_not_equal(closed, 0);
  mrc_net_free(F.net);
}

static void test_public_evaluations(void **state) {
  (void)state;
  check_public_evaluations(0);
}

/* A run's formulations: plain (every state integrated) and hysteresis-exact (z in closed form),
 * with the modes and turning references of their per-step data, through mrc__form_rhs and the
 * view a run reads. */
static void check_formulation(int formulation, int massive) {
  fixture F;
  uint64_t seed = formulation == MRC_FORMULATION_PLAIN ? 0x2545f4914f6cdd1dull : 0x5851f42d4c957f2dull;
  double y0[MAXS], y[MAXS], dydt[MAXS], data[64];
  size_t nd, j;
  reference R;
  run_data rd;
  mrc__form *form = NULL;
  const mrc__net_view *view;
  int k, i;
  build_net(&F, NULL, massive);
  assert_ok(mrc_net_initial_state(F.net, y0, F.n));
  assert_ok(mrc__form_open(F.net, formulation, &form));
  view = mrc__form_view(form);
  for (k = 0; k < 100; k++) {
    const double t = 0.025 * unit(&seed);
    random_state(&F, &seed, y0);
    assert_ok(mrc__form_start(form, 0.0, y0));
    nd = mrc__form_data_size(form);
    assert_true(nd <= sizeof data / sizeof data[0]);
    mrc__form_save(form, data);
    /* 3 per MRA (hysteresis only), then 2 per contact and crush element */
    rd.refs = formulation == MRC_FORMULATION_HYSTERESIS ? data : NULL;
    rd.modes = formulation == MRC_FORMULATION_HYSTERESIS ? data + 9 : data;
    assert_int_equal(nd, formulation == MRC_FORMULATION_HYSTERESIS ? 15 : 6);
    /* a state away from the start, in the same modes and stretches */
    memcpy(y, y0, F.n * sizeof *y);
    for (j = 0; j < F.n; j++) y[j] += 1e-3 * (unit(&seed) - 0.5) * (fabs(y[j]) + 1e-3);
    evaluate(&F, t, y, &rd, &R);
    assert_ok(mrc__form_rhs(form, t, y, dydt));
    check_dydt(&F, dydt, &R);
    check_outputs(view->x, view->v, view->a, view->d, view->ddot, view->f, &R);
    for (i = 0; i < NE; i++)
      if (F.law[i].kind == MRC_ELEMENT_MRA) assert_close(view->volts[i], R.volts[i], RTOL, 0.0);
    assert_ok(mrc__form_eval(form, t, y));
    check_outputs(view->x, view->v, view->a, view->d, view->ddot, view->f, &R);
  }
  mrc__form_close(form);
  mrc_net_free(F.net);
}

static void test_plain_formulation(void **state) {
  (void)state;
  check_formulation(MRC_FORMULATION_PLAIN, 0);
}

static void test_hysteresis_formulation(void **state) {
  (void)state;
  check_formulation(MRC_FORMULATION_HYSTERESIS, 0);
}

/* Without massless nodes every element is evaluated in one pass (and the node sums with it):
 * the public evaluations and both formulations against the element laws. */
static void test_without_massless_nodes(void **state) {
  (void)state;
  check_public_evaluations(1);
  check_formulation(MRC_FORMULATION_PLAIN, 1);
  check_formulation(MRC_FORMULATION_HYSTERESIS, 1);
}

/* Parameters set on the finalised network reach the evaluation: masses, spring and dashpot
 * coefficients, a spring's d0, MRA parameters, voltages of every mode, the fixed node's place. */
static void test_setters_after_finalisation(void **state) {
  fixture F;
  uint64_t seed = 0x1234567ull;
  double y[MAXS], dydt[MAXS];
  reference R;
  run_data rd = {NULL, NULL};
  int k;
  (void)state;
  build(&F, NULL);
  assert_ok(mrc_net_set_mass(F.net, M1, 1100.0));
  F.mass[M1] = 1100.0;
  assert_ok(mrc_net_set_coef(F.net, 1, 4.0e5));
  F.law[1].k = 4.0e5;
  assert_ok(mrc_net_set_d0(F.net, 1, -0.03));
  F.law[1].d0 = -0.03;
  assert_ok(mrc_net_set_coef(F.net, 2, 3.3e3));
  F.law[2].c = 3.3e3;
  assert_ok(mrc_net_set_mra_param(F.net, 0, MRC_MRA_C0A, 1.5 * F.law[0].p[MRC_MRA_C0A]));
  F.law[0].p[MRC_MRA_C0A] *= 1.5;
  assert_ok(mrc_net_set_voltage(F.net, 0, 0.8));
  F.law[0].volts = 0.8;
  assert_ok(mrc_net_set_voltage(F.net, 9, 2.0)); /* scheduled before */
  F.law[9].vmode = 0;
  F.law[9].volts = 2.0;
  assert_ok(mrc_net_set_voltage_schedule(F.net, 12, F.law[9].st, F.law[9].sv, 2)); /* controlled before */
  F.law[12].vmode = 1;
  memcpy(F.law[12].st, F.law[9].st, sizeof F.law[12].st);
  memcpy(F.law[12].sv, F.law[9].sv, sizeof F.law[12].sv);
  assert_ok(mrc_net_set_initial(F.net, WALL, -0.02, 0.0));
  F.x0[WALL] = -0.02;
  /* a refused change leaves the evaluation as it was */
  assert_status(mrc_net_set_coef(F.net, 2, -1.0), MRC_ERR_COEF);
  for (k = 0; k < 50; k++) {
    const double t = 0.025 * unit(&seed);
    random_state(&F, &seed, y);
    evaluate(&F, t, y, &rd, &R);
    assert_ok(mrc_net_rhs(F.net, t, y, dydt));
    check_dydt(&F, dydt, &R);
  }
  mrc_net_free(F.net);
}

/* M -[k]- s -[c]- wall: the massless node's balance k (d - d0) = c v_s has one unknown, and its
 * velocity is that quotient exactly (one division, no factorisation rounding). */
static void test_massless_singleton_exact(void **state) {
  mrc_net *net = NULL;
  uint64_t seed = 0xabcdefull;
  const double k = 3.7e5, d0 = 0.013, c = 2.9e3;
  double y[16], dydt[16];
  size_t n, ixs, ixm, ivm;
  int wall, m, s, i;
  (void)state;
  assert_ok(mrc_net_create(&net, NULL));
  assert_ok(mrc_net_add_fixed(net, 0.0, &wall));
  assert_ok(mrc_net_add_mass(net, 800.0, 0.0, 10.0, &m));
  assert_ok(mrc_net_add_massless(net, 0.0, &s));
  assert_ok(mrc_net_add_spring(net, m, s, k, d0, NULL));
  assert_ok(mrc_net_add_dashpot(net, s, wall, c, NULL));
  assert_ok(mrc_net_finalize(net));
  assert_ok(mrc_net_state_size(net, &n));
  assert_ok(mrc_net_state_index(net, MRC_VAR_NODE_X, s, &ixs));
  assert_ok(mrc_net_state_index(net, MRC_VAR_NODE_X, m, &ixm));
  assert_ok(mrc_net_state_index(net, MRC_VAR_NODE_V, m, &ivm));
  for (i = 0; i < 100; i++) {
    size_t j;
    for (j = 0; j < n; j++) y[j] = uniform(&seed, -0.5, 0.5);
    assert_ok(mrc_net_rhs(net, 0.0, y, dydt));
    assert_close(dydt[ixs], k * (y[ixm] - y[ixs] - d0) / c, 0.0, 0.0);
    /* the mass feels the spring alone: -k (d - d0) / m */
    assert_close(dydt[ivm], -(k * (y[ixm] - y[ixs] - d0)) * (1.0 / 800.0), 1e-15, 0.0);
  }
  mrc_net_free(net);
}

/* ---- no allocation per evaluation ---------------------------------------------------------- */

typedef struct counter {
  long allocs;
} counter;

static void *count_alloc(void *ctx, size_t size) {
  ((counter *)ctx)->allocs++;
  return malloc(size);
}

static void count_free(void *ctx, void *ptr) {
  (void)ctx;
  free(ptr);
}

static void test_no_allocation(void **state) {
  fixture F;
  counter cnt = {0};
  mrc_allocator al;
  uint64_t seed = 77;
  double y[MAXS], dydt[MAXS], x[NN], v[NN], a[NN], d[NE], dd[NE], f[NE];
  mrc__form *form = NULL;
  long before;
  int k, which;
  (void)state;
  al.alloc = count_alloc;
  al.free = count_free;
  al.ctx = &cnt;
  build(&F, &al);
  assert_int_not_equal(cnt.allocs, 0); /* the allocator is the one in use */
  for (which = 0; which < 2; which++) {
    assert_ok(mrc__form_open(F.net, which == 0 ? MRC_FORMULATION_PLAIN : MRC_FORMULATION_HYSTERESIS, &form));
    random_state(&F, &seed, y);
    assert_ok(mrc__form_start(form, 0.0, y));
    before = cnt.allocs;
    for (k = 0; k < 200; k++) {
      random_state(&F, &seed, y);
      assert_ok(mrc__form_rhs(form, 0.01, y, dydt));
      assert_ok(mrc__form_eval(form, 0.01, y));
      assert_ok(mrc__form_rhs_callback(0.01, y, dydt, form));
    }
    assert_int_equal(cnt.allocs, before);
    mrc__form_close(form);
  }
  before = cnt.allocs;
  for (k = 0; k < 200; k++) {
    random_state(&F, &seed, y);
    assert_ok(mrc_net_rhs(F.net, 0.01, y, dydt));
    assert_ok(mrc_net_eval(F.net, 0.01, y, x, v, a, d, dd, f));
  }
  assert_int_equal(cnt.allocs, before);
  mrc_net_free(F.net);
}

/* sum_i |d q / d y_i| (atol + rtol |y_i|) over every state of the quantity q_j(y) (which = 0: the
 * switching function g_j, 1: the position along the stretch), by central differences, with the
 * formulation's stretches and modes held. */
static double resolution_by_differences(mrc__form *form, const fixture *F, size_t j, const double *y0, double rtol,
                                        double atol, int which) {
  double y[MAXS], g[32], q[2], sum = 0.0;
  size_t i;
  int side;
  assert_true(mrc__form_switch_count(form) <= sizeof g / sizeof g[0]);
  for (i = 0; i < F->n; i++) {
    const double dlt = 1e-7 * (fabs(y0[i]) + 1e-3);
    for (side = 0; side < 2; side++) {
      memcpy(y, y0, F->n * sizeof *y);
      y[i] += side == 0 ? dlt : -dlt;
      assert_ok(mrc__form_eval(form, 0.0, y));
      mrc__form_switches(form, y, g);
      q[side] = which == 0 ? g[j] : mrc__form_switch_position(form, j, y);
    }
    sum += fabs(q[0] - q[1]) / (2.0 * dlt) * (atol + rtol * fabs(y0[i]));
  }
  return sum;
}

/* What the integration resolves of an MRA reversal (mrc__form_switch_resolution, which decides
 * whether a sign change of s wdot at a step end is an event): the resolution of the rate is the
 * first-order change of g = s wdot that state errors of the error test's scales make, and that of
 * the stroke the same for w; both against central differences over every state of the network
 * without massless nodes, at random states in both directions of each stretch. Contacts and crush
 * elements resolve everything (0). */
static void test_switch_resolution(void **state) {
  const double rtol = 1e-5, atol = 1e-8;
  fixture F;
  uint64_t seed = 0x9e3779b97f4a7c15ull;
  double y0[MAXS];
  mrc__form *form = NULL;
  size_t j, nsw, checked = 0;
  int k;
  (void)state;
  build_net(&F, NULL, 1);
  assert_ok(mrc__form_open(F.net, MRC_FORMULATION_HYSTERESIS, &form));
  nsw = mrc__form_switch_count(form);
  for (k = 0; k < 20; k++) {
    random_state(&F, &seed, y0);
    assert_ok(mrc__form_start(form, 0.0, y0));
    for (j = 0; j < nsw; j++) {
      double stroke, rate, fd_rate, fd_stroke;
      assert_ok(mrc__form_eval(form, 0.0, y0));
      rate = mrc__form_switch_resolution(form, j, y0, rtol, atol, &stroke);
      fd_rate = resolution_by_differences(form, &F, j, y0, rtol, atol, 0);
      fd_stroke = resolution_by_differences(form, &F, j, y0, rtol, atol, 1);
      if (rate == 0.0 && stroke == 0.0) {
        assert_close(mrc__form_switch_position(form, j, y0), 0.0, 0.0, 0.0); /* not an MRA */
        continue;
      }
      if (fabs(rate - fd_rate) > 1e-5 * fd_rate || fabs(stroke - fd_stroke) > 1e-7 * fd_stroke)
        fail_msg("state %d switch %zu: rate resolution %.10g against %.10g by differences, stroke %.10g "
                 "against %.10g",
                 k, j, rate, fd_rate, stroke, fd_stroke);
      checked++;
    }
  }
  assert_true(checked >= 20);
  mrc__form_close(form);
  mrc_net_free(F.net);
}

/* The decay rate of a reversing device's internal coordinate on its stretch
 * (mrc__form_switch_stiffness, which limits the first step after a reversal): |d(ydot)/dy| with z
 * in closed form, against a central difference of the switching function g = s wdot = s (ddot -
 * ydot) in the device's y, at random states (z set to the closed form) in both directions of each
 * stretch and for every MRA of the network without massless nodes; 0 for contacts and crush
 * elements. */
static void test_switch_stiffness(void **state) {
  fixture F;
  uint64_t seed = 0x2545f4914f6cdd1dull;
  double y0[MAXS], y[MAXS], g[32], gp;
  mrc__form *form = NULL;
  size_t j, nsw, checked = 0;
  int k, i;
  (void)state;
  build_net(&F, NULL, 1);
  assert_ok(mrc__form_open(F.net, MRC_FORMULATION_HYSTERESIS, &form));
  nsw = mrc__form_switch_count(form);
  assert_true(nsw <= sizeof g / sizeof g[0]);
  for (k = 0; k < 20; k++) {
    random_state(&F, &seed, y0);
    assert_ok(mrc__form_start(form, 0.0, y0));
    mrc__form_closed_form(form, y0);
    for (j = 0, i = 0; j < nsw; j++) {
      const double kw = mrc__form_switch_stiffness(form, j, y0);
      double dlt, fd;
      size_t iy;
      while (i < F.ne && F.law[i].kind != MRC_ELEMENT_MRA) i++;
      if (i == F.ne) {
        assert_close(kw, 0.0, 0.0, 0.0); /* a contact or crush element */
        continue;
      }
      iy = F.is[i++];
      dlt = 1e-7 * (fabs(y0[iy]) + 1e-3);
      memcpy(y, y0, F.n * sizeof *y);
      y[iy] = y0[iy] + dlt;
      assert_ok(mrc__form_eval(form, 0.0, y));
      mrc__form_switches(form, y, g);
      gp = g[j];
      y[iy] = y0[iy] - dlt;
      assert_ok(mrc__form_eval(form, 0.0, y));
      mrc__form_switches(form, y, g);
      fd = fabs(gp - g[j]) / (2.0 * dlt);
      if (!(fabs(kw - fd) <= 1e-5 * fd))
        fail_msg("state %d switch %zu: decay rate %.10g against %.10g by differences", k, j, kw, fd);
      checked++;
    }
  }
  assert_true(checked >= 20);
  mrc__form_close(form);
  mrc_net_free(F.net);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_public_evaluations),       cmocka_unit_test(test_plain_formulation),
      cmocka_unit_test(test_hysteresis_formulation),   cmocka_unit_test(test_setters_after_finalisation),
      cmocka_unit_test(test_massless_singleton_exact), cmocka_unit_test(test_no_allocation),
      cmocka_unit_test(test_without_massless_nodes),
      cmocka_unit_test(test_switch_resolution),        cmocka_unit_test(test_switch_stiffness),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
