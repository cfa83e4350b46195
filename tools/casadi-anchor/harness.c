/* The testbed's xdot timed in one harness: CasADi's C of Fathom's DAG (export.py), and
 * Fathom's generated Rust (fathomlib), separate and fused. Every contender is called through
 * a function pointer the compiler cannot see through (one real call per evaluation, as the
 * model bench's `opaque`), on inputs that change every call. 31 rounds, each one batch of
 * 200,000 calls of every contender in rotating order; medians per contender and the median
 * of the per-round ratios. First, the contenders must agree at a few states. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "cas_xdot.h"

void fathom_xdot(const double *x, const double *n, double *out);
void fathom_xdot_fma(const double *x, const double *n, double *out);

static void casadi(const double *x, const double *n, double *out) {
  const double *arg[2] = {x, n};
  double *res[1] = {out};
  cas_xdot(arg, res, 0, 0, 0);
}

typedef void (*xdot_fn)(const double *, const double *, double *);

static double now(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

/* ns per call of a batch of `iters` calls. */
static double batch(xdot_fn volatile *f, int iters, double *sink) {
  double x[6] = {0.1, 2.0, 0.05, 1.0, 0.2, 0.03}, n[3] = {20.0, 10.0, -8.0}, out[6];
  double t0 = now();
  for (int i = 0; i < iters; i++) {
    x[3] = 1.0 + 1e-9 * (i & 1023);
    n[1] = 10.0 + 1e-6 * (i & 511);
    xdot_fn g = *f;
    g(x, n, out);
    *sink += out[3];
  }
  return (now() - t0) / iters * 1e9;
}

static int by_value(const void *a, const void *b) {
  double d = *(const double *)a - *(const double *)b;
  return (d > 0) - (d < 0);
}

#define ROUNDS 31
#define CALLS 200000

int main(void) {
  int fma = __builtin_cpu_supports("fma");
  xdot_fn fs[3] = {casadi, fathom_xdot, fathom_xdot_fma};
  const char *names[3] = {"CasADi C, gcc -O3 -march=native", "Fathom baked (separate)",
                          "Fathom baked, fused (fma)"};
  int m = fma ? 3 : 2;
  /* Agreement at a few states (n = V_a = 0 at the vertical thrusters included). */
  double states[3][9] = {{0.1, 2.0, 0.05, 1.0, 0.2, 0.03, 20.0, 10.0, -8.0},
                         {0.0, 1.0, -0.3, 0.5, -0.1, 0.2, 30.0, 0.0, 0.0},
                         {-2.0, 5.0, 0.4, -0.2, 0.3, -0.1, -15.0, 25.0, 40.0}};
  for (int s = 0; s < 3; s++) {
    double ref[6];
    casadi(states[s], states[s] + 6, ref);
    for (int k = 1; k < m; k++) {
      double o[6];
      fs[k](states[s], states[s] + 6, o);
      for (int i = 0; i < 6; i++) {
        double err = fabs(o[i] - ref[i]), tol = 1e-12 * (1.0 + fabs(ref[i]));
        if (!(err <= tol)) {
          fprintf(stderr, "%s disagrees with CasADi at state %d, entry %d: %.17g vs %.17g\n",
                  names[k], s, i, o[i], ref[i]);
          return 1;
        }
      }
    }
  }
  double sink = 0, t[3][ROUNDS], ratio[3][ROUNDS];
  xdot_fn volatile slot[3] = {fs[0], fs[1], fs[2]};
  for (int k = 0; k < m; k++) batch(&slot[k], CALLS, &sink);
  for (int r = 0; r < ROUNDS; r++) {
    for (int j = 0; j < m; j++) {
      int k = (r + j) % m;
      t[k][r] = batch(&slot[k], CALLS, &sink);
    }
    for (int k = 0; k < m; k++) ratio[k][r] = t[k][r] / t[0][r];
  }
  printf("testbed xdot, ns per call (%d rounds of %d calls; the contenders agree to 1e-12)\n",
         ROUNDS, CALLS);
  for (int k = 0; k < m; k++) {
    qsort(t[k], ROUNDS, sizeof(double), by_value);
    qsort(ratio[k], ROUNDS, sizeof(double), by_value);
    printf("  %-34s median %6.1f ns (%.1f-%.1f)   / CasADi %.3f (%.3f-%.3f)\n", names[k],
           t[k][ROUNDS / 2], t[k][0], t[k][ROUNDS - 1], ratio[k][ROUNDS / 2], ratio[k][0],
           ratio[k][ROUNDS - 1]);
  }
  if (!fma) printf("  (this CPU has no FMA: the fused contender is not timed)\n");
  printf("  (checksum of the outputs: %g)\n", sink);
  return 0;
}
