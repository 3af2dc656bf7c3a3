/* Continuation of the roots of D(λ) = det M(λ) along lines of parameter points, with a
 * root-count certificate per point (runtime/continuation.py builds and calls this file).
 *
 * Generic: M, dM/dλ and the fields' phase rates come from the generated CasADi functions
 * `characteristic` (λ, p) -> (M, B, C, G, rates, dM) — Newton — and `characteristic_value`
 * (λ, p) -> (M, rates) — the certificate's sign walk, which needs no derivative — handed over
 * as function pointers with their sizes; the cold root finder of the generated library is the
 * fallback. Nothing here knows a configuration.
 *
 * Per point: seeds = the previous points' roots, extrapolated (quadratically) along the line; Newton
 * on D/D' from each; then the certificate — the sign changes of D on the phase-rule grid
 * (no field's phase advances more than pi/8 per step, geometric 0.25 λ near 0; a node between
 * every two continued roots and one just past the k-th) from lam_min, with the trough probe of
 * the cold walk for a pair hidden between two nodes — must number exactly k, one bracket around
 * each continued root. Where Newton fails, two seeds land on one root, or the count differs,
 * the point is tried once more from the previous roots themselves, then solved by the cold
 * walk (status 1). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef long long int cint;
typedef int (*cfun)(const double** arg, double** res, cint* iw, double* w, int mem);
typedef int (*coldfun)(const double* p, int k, double lam_min, double lam_max, double step,
                       double tol, double* roots);

typedef struct {
  cfun f, fv;                      /* characteristic, characteristic_value */
  int n, nb, nc, ng, nf;           /* M is n x n; B, C, G, rates sizes */
  double *M, *B, *C, *G, *rates, *dM, *work, *w;
  cint* iw;
  int* piv;
  double* col;
} model_t;

#define PHASE_STEP 0.39269908169872414   /* pi / 8 */
#define GEOMETRIC 0.25

/* LU with partial pivoting in place (column-major); returns det, pivots in piv. */
static inline __attribute__((always_inline)) double lu_n(double* restrict a, const int n,
                                                          int* restrict piv) {
  double d = 1.0;
  for (int k = 0; k < n; ++k) {
    int p = k;
    double big = fabs(a[k + k * n]);
    for (int i = k + 1; i < n; ++i)
      if (fabs(a[i + k * n]) > big) { big = fabs(a[i + k * n]); p = i; }
    piv[k] = p;
    if (big == 0.0) return 0.0;
    if (p != k) {
      for (int j = 0; j < n; ++j) {
        double t = a[k + j * n]; a[k + j * n] = a[p + j * n]; a[p + j * n] = t;
      }
      d = -d;
    }
    double pk = a[k + k * n];
    d *= pk;
    for (int i = k + 1; i < n; ++i) a[i + k * n] /= pk;   /* independent: pipelined */
    for (int j = k + 1; j < n; ++j) {                     /* column by column: contiguous */
      double akj = a[k + j * n];
      for (int i = k + 1; i < n; ++i) a[i + j * n] -= a[i + k * n] * akj;
    }
  }
  return d;
}

/* lu() with the size a compile-time constant up to 12 (the compiler unrolls and schedules
 * the short loops: 4 % of the continuation's time on a 6 x 6 boundary matrix). */
#define LU_CASE(N) case N: return lu_n(a, N, piv);
static double lu(double* restrict a, int n, int* restrict piv) {
  switch (n) {
    LU_CASE(2) LU_CASE(3) LU_CASE(4) LU_CASE(5) LU_CASE(6) LU_CASE(7)
    LU_CASE(8) LU_CASE(9) LU_CASE(10) LU_CASE(11) LU_CASE(12)
    default: return lu_n(a, n, piv);
  }
}
#undef LU_CASE

/* tr(M⁻¹ B) from the LU of M (lu()), B overwritten: the row swaps, then forward and back
 * substitution for all n columns at once — the columns are independent chains, so the
 * substitutions pipeline instead of waiting on one column's dependencies — and the back
 * substitution of column c stops at row c, all the trace needs. */
static double trace_solve(const double* restrict a, int n, const int* restrict piv,
                          double* restrict b) {
  for (int k = 0; k < n; ++k)          /* every row swap first: lu() swapped whole rows */
    if (piv[k] != k)
      for (int c = 0; c < n; ++c) {
        double t = b[k + c * n]; b[k + c * n] = b[piv[k] + c * n]; b[piv[k] + c * n] = t;
      }
  for (int k = 0; k < n; ++k)
    for (int i = k + 1; i < n; ++i) {
      double l = a[i + k * n];
      for (int c = 0; c < n; ++c) b[i + c * n] -= l * b[k + c * n];
    }
  double tr = 0.0;
  for (int k = n - 1; k >= 0; --k) {
    double inv = 1.0 / a[k + k * n];
    for (int c = 0; c <= k; ++c) {
      double s = b[k + c * n];
      for (int j = k + 1; j < n; ++j) s -= a[k + j * n] * b[j + c * n];
      b[k + c * n] = s * inv;
    }
    tr += b[k + k * n];
  }
  return tr;
}

/* D, (dD when not NULL) D' and the largest phase rate at λ; 1 on failure. */
static int eval(model_t* m, double lam, const double* p, double* D, double* dD, double* rate) {
  const double* arg[2] = {&lam, p};
  double* res[6] = {m->M, m->B, m->C, m->G, m->rates, m->dM};
  double* res_v[2] = {m->M, m->rates};
  int n = m->n;
  if (dD ? m->f(arg, res, m->iw, m->w, 0) : m->fv(arg, res_v, m->iw, m->w, 0)) return 1;
  *rate = 0.0;
  for (int i = 0; i < m->nf; ++i)
    if (fabs(m->rates[i]) > *rate) *rate = fabs(m->rates[i]);
  if (!dD) {                          /* M is not needed after its determinant */
    *D = lu(m->M, n, m->piv);
    return !isfinite(*D);
  }
  memcpy(m->work, m->M, sizeof(double) * n * n);
  /* Jacobi's formula D' = D tr(M⁻¹ M'), with the LU of M (one factorization, n solves)
   * instead of n determinants; a singular pivot falls back to the row-replacement sum */
  *D = lu(m->work, n, m->piv);
  if (*D != 0.0 && isfinite(*D)) {
    memcpy(m->col, m->dM, sizeof(double) * n * n);
    *dD = *D * trace_solve(m->work, n, m->piv, m->col);
  } else {
    double s = 0.0;
    for (int r = 0; r < n; ++r) {
      memcpy(m->work, m->M, sizeof(double) * n * n);
      for (int j = 0; j < n; ++j) m->work[r + j * n] = m->dM[r + j * n];
      s += lu(m->work, n, m->piv);
    }
    *dD = s;
  }
  return !isfinite(*D) || !isfinite(*dD);
}

/* D'/D at λ for Newton, from one LU of M: near a simple root the last pivot u_nn → 0 carries
 * it — d ln D/dλ = tr(U⁻¹L⁻¹PM') whose (n, n) term, (L⁻¹PM'U⁻¹)_nn = vᵀ(PM')w with
 * Lᵀv = e_n and U w = e_n, is O(1/u_nn) while the others stay O(1): their neglect changes the
 * step by a relative O(u_nn) = O(λ − λ*), so the iteration stays quadratic (Kublanovskaya's
 * argument, with LU for QR). Used while |u_nn| is the smallest pivot and below 1e-3 of the
 * largest; the whole trace from the same LU otherwise. 1 on failure (D = 0 or not finite:
 * Newton gives up and the point goes to the cold walk). */
static int log_derivative(model_t* m, double lam, const double* p, double* ratio) {
  double D;
  const double* arg[2] = {&lam, p};
  double* res[6] = {m->M, m->B, m->C, m->G, m->rates, m->dM};
  int n = m->n;
  if (m->f(arg, res, m->iw, m->w, 0)) return 1;
  memcpy(m->work, m->M, sizeof(double) * n * n);
  D = lu(m->work, n, m->piv);
  const double* a = m->work;
  double unn = fabs(a[(n - 1) + (n - 1) * n]), big = 0.0, small = INFINITY;
  for (int i = 0; i < n; ++i) {
    double u = fabs(a[i + i * n]);
    if (u > big) big = u;
    if (i < n - 1 && u < small) small = u;
  }
  if (D == 0.0 || !isfinite(D)) return 1;        /* on a root or overflow: the cold walk */
  if (!(unn < small) || !(unn <= 1e-3 * big)) {   /* the whole trace, from the same LU */
    memcpy(m->col, m->dM, sizeof(double) * n * n);
    *ratio = trace_solve(m->work, n, m->piv, m->col);
    return !isfinite(*ratio);
  }
  double* v = m->col;                  /* Lᵀ v = e_n (L unit lower) */
  double* w = m->col + n;              /* U w = e_n */
  for (int i = n - 1; i >= 0; --i) {
    double sv = (i == n - 1) ? 1.0 : 0.0, sw = sv;
    for (int j = i + 1; j < n; ++j) {
      sv -= a[j + i * n] * v[j];
      sw -= a[i + j * n] * w[j];
    }
    v[i] = sv;
    w[i] = sw / a[i + i * n];
  }
  double* pm = m->col + 2 * n;         /* P M' w: M' w, then the rows swapped as lu() did */
  for (int i = 0; i < n; ++i) {
    double sum = 0.0;
    for (int j = 0; j < n; ++j) sum += m->dM[i + j * n] * w[j];
    pm[i] = sum;
  }
  for (int k = 0; k < n; ++k)
    if (m->piv[k] != k) { double t = pm[k]; pm[k] = pm[m->piv[k]]; pm[m->piv[k]] = t; }
  double term = 0.0;
  for (int i = 0; i < n; ++i) term += v[i] * pm[i];
  *ratio = term;
  return !isfinite(term);
}

static double next_step(double a, double rate) {
  double h = rate > 0 ? PHASE_STEP / rate : PHASE_STEP;
  if (h > PHASE_STEP) h = PHASE_STEP;
  if (h > GEOMETRIC * a) h = GEOMETRIC * a;
  return h;
}

/* Newton from x; 0 and the root in *out once a step is below sqrt(tol)·max(1, x): Newton
 * converges quadratically, so the error after that step is ~ |D''/2D'| step² ≲ tol·x. */
static int newton(model_t* m, const double* p, double x, double tol, double* out) {
  double ratio, accept = sqrt(tol) * 0.1;
  for (int it = 0; it < 30; ++it) {
    if (log_derivative(m, x, p, &ratio) || ratio == 0.0) return 1;
    double dx = 1.0 / ratio;
    x -= dx;
    if (!(x > 0)) return 1;
    if (fabs(dx) <= accept * (x > 1.0 ? x : 1.0)) { *out = x; return 0; }
  }
  return 1;
}

/* Extremum of D in [a, b] by bisection on the sign of D' (as the cold walk). */
static double extremum(model_t* m, const double* p, double a, double b) {
  double D, da, dm, rate;
  eval(m, a, p, &D, &da, &rate);
  for (int it = 0; it < 60; ++it) {
    double c = 0.5 * (a + b);
    eval(m, c, p, &D, &dm, &rate);
    if ((dm > 0) == (da > 0)) { a = c; da = dm; } else b = c;
  }
  return 0.5 * (a + b);
}

/* The certificate: exactly k sign changes (or probed pairs) of D on the phase-rule grid up
 * to the interval holding x[k-1], the i-th bracket holding x[i]. 0 when certified. */
static int certify(model_t* m, const double* p, int k, const double* x, double lam_min) {
  double a = lam_min, Da, Db, rate, prev = NAN, Dprev = NAN;
  double top = x[k - 1] * (1.0 + 1e-7);   /* just past the k-th root: the last node */
  int count = 0, next = 0;                /* next: the first root not yet passed by a node */
  if (eval(m, a, p, &Da, NULL, &rate)) return 1;
  while (a < top) {
    double b = a + next_step(a, rate);
    /* nodes between consecutive roots are mandatory: each root has its own interval */
    while (next < k && x[next] <= a) ++next;
    if (next + 1 < k && b > x[next + 1]) b = 0.5 * (x[next] + x[next + 1]);
    if (b > top) b = top;
    if (eval(m, b, p, &Db, NULL, &rate)) return 1;
    if (Da == 0.0 || ((Da < 0) != (Db < 0) && Db != 0.0)) {
      if (count >= k || x[count] < a || x[count] > b) return 1;
      ++count;
    } else if (!isnan(Dprev) && (Dprev < 0) == (Da < 0) && (Da < 0) == (Db < 0) &&
               fabs(Da) < fabs(Dprev) && fabs(Da) < fabs(Db)) {
      double c = extremum(m, p, prev, b), Dc, r2;
      eval(m, c, p, &Dc, NULL, &r2);
      if (Dc == 0.0 || (Dc < 0) != (Da < 0)) {
        if (count + 2 > k || x[count] < prev || x[count] > c || x[count + 1] < c ||
            x[count + 1] > b) return 1;
        count += 2;
      }
    }
    prev = a; Dprev = Da;
    a = b; Da = Db;
  }
  return count != k;
}

static int cmp(const void* a, const void* b) {
  double u = *(const double*)a, v = *(const double*)b;
  return (u > v) - (u < v);
}

/* One point from seeds; 0 when continued and certified. */
static int advance(model_t* m, const double* p, int k, const double* seed, double lam_min,
                   double tol, double* out) {
  for (int i = 0; i < k; ++i)
    if (newton(m, p, seed[i], tol, &out[i])) return 1;
  qsort(out, k, sizeof(double), cmp);
  for (int i = 0; i + 1 < k; ++i)      /* two seeds on one root: the cold walk decides */
    if (out[i + 1] - out[i] <= 1e-8 * out[i + 1]) return 1;
  if (out[0] <= lam_min) return 1;
  return certify(m, p, k, out, lam_min);
}

/* Lines of n_line points each (P row-major, n_lines * n_line rows of n_params); roots
 * (rows, k); status per row: 0 continued + certified, 1 cold walk, -1 cold walk found < k. */
int flexsym_continue_lines(cfun f, cfun fv, coldfun cold, const int* sizes, int n_lines,
                           int n_line,
                           int n_params, const double* P, int k, double lam_min,
                           double lam_max, double step, double tol, double* roots,
                           int* status) {
  model_t m;
  m.f = f; m.fv = fv;
  m.n = sizes[0]; m.nb = sizes[1]; m.nc = sizes[2]; m.ng = sizes[3]; m.nf = sizes[4];
  int n = m.n;
  double* buf = malloc(sizeof(double) * (3 * n * n + m.nb + m.nc + m.ng + m.nf + sizes[6] + 1));
  cint* iw = malloc(sizeof(cint) * (sizes[5] + 1));
  double* seed = malloc(sizeof(double) * k);
  int* piv = malloc(sizeof(int) * (n + 1));
  double* col = malloc(sizeof(double) * (n * n + 3 * n + 1));
  if (!buf || !iw || !seed || !piv || !col) {
    free(buf); free(iw); free(seed); free(piv); free(col);
    return -1;
  }
  m.piv = piv; m.col = col;
  m.M = buf; m.dM = buf + n * n; m.work = buf + 2 * n * n; m.B = buf + 3 * n * n;
  m.C = m.B + m.nb; m.G = m.C + m.nc; m.rates = m.G + m.ng; m.w = m.rates + m.nf; m.iw = iw;
  for (int l = 0; l < n_lines; ++l) {
    for (int j = 0; j < n_line; ++j) {
      long row = (long)l * n_line + j;
      const double* p = P + row * n_params;
      double* r = roots + row * k;
      int ok1 = j >= 1 && status[row - 1] >= 0, ok2 = j >= 2 && status[row - 2] >= 0;
      int ok3 = ok2 && j >= 3 && status[row - 3] >= 0;
      if (ok1) {
        /* polynomial extrapolation through the last 1, 2 or 3 points (uniform in the index) */
        for (int i = 0; i < k; ++i)
          seed[i] = ok3 ? 3.0 * (r[i - k] - r[i - 2 * k]) + r[i - 3 * k]
                  : ok2 ? 2.0 * r[i - k] - r[i - 2 * k] : r[i - k];
        if (ok2) {             /* the extrapolation must keep the order */
          for (int i = 0; i + 1 < k; ++i)
            if (!(seed[i] < seed[i + 1]) || !(seed[i] > 0)) { ok2 = 0; break; }
          if (!ok2) for (int i = 0; i < k; ++i) seed[i] = r[i - k];
        }
        if (advance(&m, p, k, seed, lam_min, tol, r) == 0) { status[row] = 0; continue; }
        if (ok2) {             /* an extrapolation across a jump: the last roots as seeds */
          for (int i = 0; i < k; ++i) seed[i] = r[i - k];
          if (advance(&m, p, k, seed, lam_min, tol, r) == 0) { status[row] = 0; continue; }
        }
      }
      int found = cold(p, k, lam_min, lam_max, step, tol, r);
      status[row] = found >= k ? 1 : -1;
      for (int i = found > 0 ? found : 0; i < k; ++i) r[i] = NAN;
    }
  }
  free(buf); free(iw); free(seed); free(piv); free(col);
  return 0;
}

