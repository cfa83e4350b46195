/* The testbed's model functions timed in one harness: CasADi's C of Fathom's DAG and of
 * CasADi's own Jacobians of it (export.py), and Fathom's generated Rust (fathomlib), separate
 * and fused. Every contender is called through a function pointer the compiler cannot see
 * through (one real call per evaluation, as the model bench's `opaque`), on inputs that
 * change every call. Per function, 31 rounds, each one batch of every contender in rotating
 * order; medians per contender and the median of the per-round ratios to CasADi. First, the
 * contenders must agree at three states. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "cas_model.h"

typedef void (*model_fn)(const double *x, const double *n, double *out);

#define FATHOM(name) void name(const double *, const double *, double *);
FATHOM(fathom_xdot) FATHOM(fathom_dfdx) FATHOM(fathom_dfdn) FATHOM(fathom_all)
FATHOM(fathom_xdot_fma) FATHOM(fathom_dfdx_fma) FATHOM(fathom_dfdn_fma) FATHOM(fathom_all_fma)

/* A CasADi function as a model_fn: its outputs are the blocks of `out` (f at 0, ∂f/∂x at 6,
 * ∂f/∂n at 42; a one-output function writes only the first). */
#define CASADI(wrapper, casadi_function)                                  \
  static void wrapper(const double *x, const double *n, double *out) {   \
    const double *arg[2] = {x, n};                                        \
    double *res[3] = {out, out + 6, out + 42};                            \
    casadi_function(arg, res, 0, 0, 0);                                   \
  }
CASADI(cas_f, cas_xdot)
CASADI(cas_jx, cas_dfdx)
CASADI(cas_jn, cas_dfdn)
CASADI(cas_f_jx_jn, cas_all)

/* One function of the model: its outputs as (rows, columns) blocks, and the contenders. */
typedef struct {
  const char *name;
  int blocks, rows[3], cols[3];
  model_fn f[3]; /* CasADi (column-major blocks), Fathom, Fathom fused (row-major) */
} group;

static const group groups[4] = {
    {"xdot", 1, {6}, {1}, {cas_f, fathom_xdot, fathom_xdot_fma}},
    {"dfdx", 1, {6}, {6}, {cas_jx, fathom_dfdx, fathom_dfdx_fma}},
    {"dfdn", 1, {6}, {3}, {cas_jn, fathom_dfdn, fathom_dfdn_fma}},
    {"xdot + dfdx + dfdn", 3, {6, 6, 6}, {1, 6, 3}, {cas_f_jx_jn, fathom_all, fathom_all_fma}},
};

static double now(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

/* ns per call of a batch of `iters` calls. */
static double batch(model_fn volatile *f, int iters, double *sink) {
  double x[6] = {0.1, 2.0, 0.05, 1.0, 0.2, 0.03}, n[3] = {20.0, 10.0, -8.0}, out[60];
  double t0 = now();
  for (int i = 0; i < iters; i++) {
    x[3] = 1.0 + 1e-9 * (i & 1023);
    n[1] = 10.0 + 1e-6 * (i & 511);
    model_fn g = *f;
    g(x, n, out);
    *sink += out[3];
  }
  return (now() - t0) / iters * 1e9;
}

static int by_value(const void *a, const void *b) {
  double d = *(const double *)a - *(const double *)b;
  return (d > 0) - (d < 0);
}

/* Largest |Fathom − CasADi| of a group at one state, relative to 1 + the block's largest
 * |entry| (CasADi's blocks column-major, Fathom's row-major). */
static double disagreement(const group *g, model_fn fathom, const double *x, const double *n) {
  double c[60], o[60], worst = 0;
  g->f[0](x, n, c);
  fathom(x, n, o);
  for (int b = 0, off = 0; b < g->blocks; off += g->rows[b] * g->cols[b], b++) {
    double scale = 1;
    for (int e = 0; e < g->rows[b] * g->cols[b]; e++) scale = fmax(scale, 1 + fabs(c[off + e]));
    for (int i = 0; i < g->rows[b]; i++)
      for (int j = 0; j < g->cols[b]; j++) {
        double d = fabs(o[off + i * g->cols[b] + j] - c[off + j * g->rows[b] + i]) / scale;
        worst = d > worst || d != d ? d : worst;
      }
  }
  return worst;
}

#define ROUNDS 31
#define CALLS 200000

int main(void) {
  int fma = __builtin_cpu_supports("fma");
  int m = fma ? 3 : 2;
  const char *names[3] = {"CasADi C, gcc -O3 -march=native", "Fathom baked (separate)",
                          "Fathom baked, fused (fma)"};
  double states[3][9] = {{0.1, 2.0, 0.05, 1.0, 0.2, 0.03, 20.0, 10.0, -8.0},
                         {0.0, 1.0, -0.3, 0.5, -0.1, 0.2, 30.0, 0.0, 0.0},
                         {-2.0, 5.0, 0.4, -0.2, 0.3, -0.1, -15.0, 25.0, 40.0}};
  double sink = 0;
  for (int gi = 0; gi < 4; gi++) {
    const group *g = &groups[gi];
    double worst = 0;
    for (int s = 0; s < 3; s++)
      for (int k = 1; k < m; k++) {
        double d = disagreement(g, g->f[k], states[s], states[s] + 6);
        worst = d > worst || d != d ? d : worst;
      }
    if (!(worst <= 1e-12)) {
      fprintf(stderr, "%s: Fathom and CasADi disagree by %.3g (relative)\n", g->name, worst);
      return 1;
    }
    double t[3][ROUNDS], ratio[3][ROUNDS];
    model_fn volatile slot[3] = {g->f[0], g->f[1], g->f[2]};
    for (int k = 0; k < m; k++) batch(&slot[k], CALLS / 4, &sink);
    for (int r = 0; r < ROUNDS; r++) {
      for (int j = 0; j < m; j++) {
        int k = (r + j) % m;
        t[k][r] = batch(&slot[k], CALLS, &sink);
      }
      for (int k = 0; k < m; k++) ratio[k][r] = t[k][r] / t[0][r];
    }
    printf("%s: ns per call (%d rounds of %d calls; Fathom and CasADi agree to %.1e)\n",
           g->name, ROUNDS, CALLS, worst);
    for (int k = 0; k < m; k++) {
      qsort(t[k], ROUNDS, sizeof(double), by_value);
      qsort(ratio[k], ROUNDS, sizeof(double), by_value);
      printf("  %-34s median %7.1f ns (%.1f-%.1f)   / CasADi %.3f (%.3f-%.3f)\n", names[k],
             t[k][ROUNDS / 2], t[k][0], t[k][ROUNDS - 1], ratio[k][ROUNDS / 2], ratio[k][0],
             ratio[k][ROUNDS - 1]);
    }
  }
  if (!fma) printf("(this CPU has no FMA: the fused contenders are not timed)\n");
  printf("(checksum of the outputs: %g)\n", sink);
  return 0;
}
