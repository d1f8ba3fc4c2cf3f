/* result.c -- the result of a crash run: stored samples (node and element series, MRA internals,
 * kinetic energy), located extrema of the built-in quantities and of the user monitors, the
 * monitors' zero crossings, the work-energy balance and the integrator's statistics, read through
 * accessors so that fields can be added freely. */
#include "sim_impl.h"

#include <string.h>

static double *node_series(const mrc_result *r, int s, int item) {
  return r->node + ((size_t)s * (size_t)r->nn + (size_t)item) * r->ns;
}
static double *elem_series(const mrc_result *r, int s, int item) {
  return r->elem + ((size_t)s * (size_t)r->ne + (size_t)item) * r->ns;
}

void mrc_result_free(mrc_result *r) {
  mrc_allocator a;
  if (r == NULL) return;
  a = r->alloc;
  mrc__free(&a, r->t);
  mrc__free(&a, r->node);
  mrc__free(&a, r->elem);
  mrc__free(&a, r->peak_v);
  mrc__free(&a, r->y_end);
  mrc__free(&a, r->mra);
  mrc__free(&a, r->cross);
  mrc__free(&a, r->ev);
  mrc__free(&a, r);
}

mrc_result *mrc__result_new(mrc_net *net, const mrc__net_view *view, size_t ns, size_t nm) {
  const mrc_allocator *al = mrc__net_allocator(net);
  mrc_result *r = (mrc_result *)mrc__calloc(al, 1, sizeof *r);
  const int nn = view->nn, ne = view->ne;
  const size_t nb = (size_t)(MRC__MON_NODE * nn + MRC__MON_ELEM * ne), s1 = ns ? ns : 1;
  int i;
  if (r == NULL) return NULL;
  r->alloc = *al;
  r->nn = nn;
  r->ne = ne;
  r->ns = ns;
  r->nm = nm;
  r->n_state = view->n_state;
  r->t = (double *)mrc__calloc(&r->alloc, 2 * s1, sizeof(double)); /* times, then kinetic energy */
  r->node = (double *)mrc__calloc(&r->alloc, MRC__NODE_SERIES * (size_t)nn * s1, sizeof(double));
  r->elem = (double *)mrc__calloc(&r->alloc, MRC__ELEM_SERIES * ((size_t)ne + 1) * s1, sizeof(double));
  r->peak_v = (double *)mrc__calloc(&r->alloc, 2 * nb + 4 * nm, sizeof(double));
  r->y_end = (double *)mrc__calloc(&r->alloc, view->n_state, sizeof(double));
  r->mra = (int *)mrc__calloc(&r->alloc, (size_t)ne + 1, sizeof(int));
  if (r->t == NULL || r->node == NULL || r->elem == NULL || r->peak_v == NULL || r->y_end == NULL ||
      r->mra == NULL) {
    mrc_result_free(r);
    return NULL;
  }
  /* 1 for an MRA, 2 for a crush element: whose internal series are stored */
  for (i = 0; i < ne; i++)
    r->mra[i] = view->elem_kind[i] == MRC_ELEMENT_MRA ? 1 : view->elem_kind[i] == MRC_ELEMENT_CRUSH ? 2 : 0;
  r->ke = r->t + s1;
  r->peak_t = r->peak_v + nb;
  r->mon_v = r->peak_t + nb;
  r->mon_t = r->mon_v + 2 * nm;
  return r;
}

double mrc__view_kinetic_energy(const mrc__net_view *view) {
  double ke = 0.0;
  int i;
  for (i = 0; i < view->nn; i++) ke += 0.5 * view->mass[i] * view->v[i] * view->v[i];
  return ke;
}

void mrc__result_store(mrc_result *r, const mrc__net_view *w, size_t j, double t, const double *y) {
  int i;
  r->t[j] = t;
  r->ke[j] = mrc__view_kinetic_energy(w);
  for (i = 0; i < w->nn; i++) {
    node_series(r, 0, i)[j] = w->x[i];
    node_series(r, 1, i)[j] = w->v[i];
    node_series(r, 2, i)[j] = w->a[i];
  }
  for (i = 0; i < w->ne; i++) {
    const size_t is = w->is[i];
    elem_series(r, 0, i)[j] = w->d[i];
    elem_series(r, 1, i)[j] = w->ddot[i];
    elem_series(r, 2, i)[j] = w->f[i];
    elem_series(r, 3, i)[j] = y[w->ie[i]];
    if (is != MRC__NO_STATE) {
      elem_series(r, 4, i)[j] = y[is + MRC_MRA_STATE_Y];
      elem_series(r, 5, i)[j] = y[is + MRC_MRA_STATE_Z];
      elem_series(r, 6, i)[j] = y[is + MRC_MRA_STATE_U];
      elem_series(r, 7, i)[j] = w->volts[i];
    }
  }
}

int mrc__result_add_crossing(mrc_result *r, size_t k, double t, int dir) {
  if (r->n_cross == r->cap_cross) {
    const size_t cap = r->cap_cross ? 2 * r->cap_cross : 64;
    mrc__crossing *p = (mrc__crossing *)mrc__calloc(&r->alloc, cap, sizeof *p);
    if (p == NULL) return MRC_ERR_NOMEM;
    if (r->n_cross > 0) memcpy(p, r->cross, r->n_cross * sizeof *p);
    mrc__free(&r->alloc, r->cross);
    r->cross = p;
    r->cap_cross = cap;
  }
  r->cross[r->n_cross].t = t;
  r->cross[r->n_cross].k = k;
  r->cross[r->n_cross].dir = dir;
  r->n_cross++;
  return MRC_OK;
}

int mrc__result_add_event(mrc_result *r, int elem, int kind, double t, double rate) {
  if (r->n_ev == r->cap_ev) {
    const size_t cap = r->cap_ev ? 2 * r->cap_ev : 16;
    mrc__elem_event *p = (mrc__elem_event *)mrc__calloc(&r->alloc, cap, sizeof *p);
    if (p == NULL) return MRC_ERR_NOMEM;
    if (r->n_ev > 0) memcpy(p, r->ev, r->n_ev * sizeof *p);
    mrc__free(&r->alloc, r->ev);
    r->ev = p;
    r->cap_ev = cap;
  }
  r->ev[r->n_ev].t = t;
  r->ev[r->n_ev].rate = rate;
  r->ev[r->n_ev].elem = elem;
  r->ev[r->n_ev].kind = kind;
  r->n_ev++;
  return MRC_OK;
}

/* ---- accessors ----------------------------------------------------------------------------- */

int mrc_result_element_events(const mrc_result *r, int elem, double *times, int *kinds, double *rates, size_t cap,
                              size_t *count) {
  size_t i, n = 0;
  if (r == NULL || count == NULL) return MRC_ERR_NULL;
  if (elem < 0 || elem >= r->ne) return MRC_ERR_ELEMENT;
  for (i = 0; i < r->n_ev; i++) {
    const mrc__elem_event *e = &r->ev[i];
    if (e->elem != elem) continue;
    if (n < cap) {
      if (times != NULL) times[n] = e->t;
      if (kinds != NULL) kinds[n] = e->kind;
      if (rates != NULL) rates[n] = e->rate;
    }
    n++;
  }
  *count = n;
  return MRC_OK;
}

int mrc_result_sample_count(const mrc_result *r, size_t *n) {
  if (r == NULL || n == NULL) return MRC_ERR_NULL;
  *n = r->ns;
  return MRC_OK;
}

int mrc_result_node_count(const mrc_result *r, int *n) {
  if (r == NULL || n == NULL) return MRC_ERR_NULL;
  *n = r->nn;
  return MRC_OK;
}

int mrc_result_element_count(const mrc_result *r, int *n) {
  if (r == NULL || n == NULL) return MRC_ERR_NULL;
  *n = r->ne;
  return MRC_OK;
}

int mrc_result_stat(const mrc_result *r, int key, int64_t *value) {
  if (r == NULL || value == NULL) return MRC_ERR_NULL;
  if (key < 0 || key >= MRC_STAT_COUNT) return MRC_ERR_KEY;
  *value = r->stats[key];
  return MRC_OK;
}

int mrc_result_state_size(const mrc_result *r, size_t *n) {
  if (r == NULL || n == NULL) return MRC_ERR_NULL;
  *n = r->n_state;
  return MRC_OK;
}

int mrc_result_series(const mrc_result *r, int series, int item, double *out, size_t n) {
  const double *src;
  if (r == NULL || (out == NULL && n > 0)) return MRC_ERR_NULL;
  if (n != r->ns) return MRC_ERR_RANGE;
  if (series == MRC_SERIES_TIME) {
    src = r->t;
  } else if (series == MRC_SERIES_KINETIC_ENERGY) {
    src = r->ke;
  } else if (series >= MRC_SERIES_NODE_X && series <= MRC_SERIES_NODE_A) {
    if (item < 0 || item >= r->nn) return MRC_ERR_NODE;
    src = node_series(r, series - MRC_SERIES_NODE_X, item);
  } else if (series >= MRC_SERIES_ELEM_D && series <= MRC_SERIES_MRA_VOLTAGE) {
    if (item < 0 || item >= r->ne) return MRC_ERR_ELEMENT;
    if (series >= MRC_SERIES_MRA_Y && r->mra[item] != 1) return MRC_ERR_ELEMENT;
    src = elem_series(r, series - MRC_SERIES_ELEM_D, item);
  } else if (series >= MRC_SERIES_CRUSH_MAX && series <= MRC_SERIES_CRUSH_STORED) {
    /* a crush element's three states are stored where an MRA's (y, z, u) are */
    if (item < 0 || item >= r->ne) return MRC_ERR_ELEMENT;
    if (r->mra[item] != 2) return MRC_ERR_ELEMENT;
    src = elem_series(r, series - MRC_SERIES_CRUSH_MAX + (MRC_SERIES_MRA_Y - MRC_SERIES_ELEM_D), item);
  } else {
    return MRC_ERR_KEY;
  }
  if (n > 0) memcpy(out, src, n * sizeof(double));
  return MRC_OK;
}

int mrc_result_peak(const mrc_result *r, int peak, int item, double *value, double *time) {
  size_t k;
  if (r == NULL) return MRC_ERR_NULL;
  if (peak >= MRC_PEAK_NODE_MAX_X && peak <= MRC_PEAK_NODE_MAX_ABS_V) {
    if (item < 0 || item >= r->nn) return MRC_ERR_NODE;
    k = (size_t)(MRC__MON_NODE * item + (peak - MRC_PEAK_NODE_MAX_X));
  } else if (peak >= MRC_PEAK_ELEM_MAX_ABS_F && peak <= MRC_PEAK_ELEM_MAX_FD) {
    if (item < 0 || item >= r->ne) return MRC_ERR_ELEMENT;
    k = (size_t)(MRC__MON_NODE * r->nn + MRC__MON_ELEM * item + (peak - MRC_PEAK_ELEM_MAX_ABS_F));
  } else {
    return MRC_ERR_KEY;
  }
  if (!((r->peaks >> peak) & 1)) return MRC_ERR_STATE;
  if (value != NULL) *value = r->peak_v[k];
  if (time != NULL) *time = r->peak_t[k];
  return MRC_OK;
}

int mrc_result_final_state(const mrc_result *r, double *y, size_t n) {
  if (r == NULL || y == NULL) return MRC_ERR_NULL;
  if (n != r->n_state) return MRC_ERR_RANGE;
  memcpy(y, r->y_end, n * sizeof(double));
  return MRC_OK;
}

int mrc_result_monitor_count(const mrc_result *r, size_t *n) {
  if (r == NULL || n == NULL) return MRC_ERR_NULL;
  *n = r->nm;
  return MRC_OK;
}

int mrc_result_monitor(const mrc_result *r, size_t k, int which, double *value, double *time) {
  if (r == NULL) return MRC_ERR_NULL;
  if (k >= r->nm) return MRC_ERR_RANGE;
  if (which != MRC_MONITOR_MAX && which != MRC_MONITOR_MIN) return MRC_ERR_KEY;
  if (value != NULL) *value = r->mon_v[2 * k + (size_t)which];
  if (time != NULL) *time = r->mon_t[2 * k + (size_t)which];
  return MRC_OK;
}

int mrc_result_monitor_crossings(const mrc_result *r, size_t k, double *times, int *directions, size_t cap,
                                 size_t *count) {
  size_t i, c = 0;
  if (r == NULL || count == NULL || (times == NULL && cap > 0)) return MRC_ERR_NULL;
  if (k >= r->nm) return MRC_ERR_RANGE;
  for (i = 0; i < r->n_cross; i++) {
    if (r->cross[i].k != k) continue;
    if (c < cap) {
      times[c] = r->cross[i].t;
      if (directions != NULL) directions[c] = r->cross[i].dir;
    }
    c++;
  }
  *count = c;
  return MRC_OK;
}

int mrc_result_work_energy(const mrc_result *r, double *ke0, double *residual_max, double *residual_end) {
  if (r == NULL) return MRC_ERR_NULL;
  if (ke0 != NULL) *ke0 = r->ke0;
  if (residual_max != NULL) *residual_max = r->res_max;
  if (residual_end != NULL) *residual_end = r->res_end;
  return MRC_OK;
}
