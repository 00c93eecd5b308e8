/* sim_kernels.c: compiled vector and LAPACK kernels for the CVODE runs (see sim_kernels.h). */
#include "sim_kernels.h"

#include <cblas.h>
#include <lapacke.h>
#include <math.h>
#include <nvector/nvector_serial.h>
#include <stdlib.h>
#include <string.h>
#include <sunmatrix/sunmatrix_band.h>
#include <sunmatrix/sunmatrix_dense.h>

/* ---- serial N_Vector operations ---- */

#define VLEN(v)  ((size_t)NV_LENGTH_S(v))
#define VDATA(v) NV_DATA_S(v)

/* z = a x + b y for n elements; the in-place cases (z is x, the most common: CVODE's predictor
 * adds its history arrays in place) unrolled by four: these vectors are short (tens of
 * elements), so the loop overhead counts. */
static void lin_inplace(size_t n, double a, double *z, double b, const double *y)
{
    size_t i = 0;
    if (a == 1.0) {
        for (; i + 4 <= n; i += 4) {
            double y0 = y[i], y1 = y[i + 1], y2 = y[i + 2], y3 = y[i + 3];
            z[i] += b * y0;
            z[i + 1] += b * y1;
            z[i + 2] += b * y2;
            z[i + 3] += b * y3;
        }
        for (; i < n; i++)
            z[i] += b * y[i];
        return;
    }
    for (; i < n; i++)
        z[i] = a * z[i] + b * y[i];
}

static void k_linearsum(sunrealtype a, N_Vector x, sunrealtype b, N_Vector y, N_Vector z)
{
    size_t n = VLEN(x);
    const double *xd = VDATA(x), *yd = VDATA(y);
    double *zd = VDATA(z);
    if (zd == xd && zd != yd) {
        lin_inplace(n, a, zd, b, yd);
    } else if (zd == yd && zd != xd) {
        lin_inplace(n, b, zd, a, xd);
    } else if (a == 1.0 && b == 1.0) {
        for (size_t i = 0; i < n; i++)
            zd[i] = xd[i] + yd[i];
    } else if (a == 1.0 && b == -1.0) {
        for (size_t i = 0; i < n; i++)
            zd[i] = xd[i] - yd[i];
    } else {
        for (size_t i = 0; i < n; i++)
            zd[i] = a * xd[i] + b * yd[i];
    }
}

static void k_const(sunrealtype c, N_Vector z)
{
    size_t n = VLEN(z);
    double *zd = VDATA(z);
    for (size_t i = 0; i < n; i++)
        zd[i] = c;
}

static void k_prod(N_Vector x, N_Vector y, N_Vector z)
{
    size_t n = VLEN(x);
    const double *xd = VDATA(x), *yd = VDATA(y);
    double *zd = VDATA(z);
    for (size_t i = 0; i < n; i++)
        zd[i] = xd[i] * yd[i];
}

static void k_div(N_Vector x, N_Vector y, N_Vector z)
{
    size_t n = VLEN(x);
    const double *xd = VDATA(x), *yd = VDATA(y);
    double *zd = VDATA(z);
    for (size_t i = 0; i < n; i++)
        zd[i] = xd[i] / yd[i];
}

static void k_scale(sunrealtype c, N_Vector x, N_Vector z)
{
    size_t n = VLEN(x);
    const double *xd = VDATA(x);
    double *zd = VDATA(z);
    for (size_t i = 0; i < n; i++)
        zd[i] = c * xd[i];
}

static void k_abs(N_Vector x, N_Vector z)
{
    size_t n = VLEN(x);
    const double *xd = VDATA(x);
    double *zd = VDATA(z);
    for (size_t i = 0; i < n; i++)
        zd[i] = fabs(xd[i]);
}

static void k_inv(N_Vector x, N_Vector z)
{
    size_t n = VLEN(x);
    const double *xd = VDATA(x);
    double *zd = VDATA(z);
    for (size_t i = 0; i < n; i++)
        zd[i] = 1.0 / xd[i];
}

static void k_addconst(N_Vector x, sunrealtype b, N_Vector z)
{
    size_t n = VLEN(x);
    const double *xd = VDATA(x);
    double *zd = VDATA(z);
    for (size_t i = 0; i < n; i++)
        zd[i] = xd[i] + b;
}

static sunrealtype k_wsqrsum(N_Vector x, N_Vector w)
{
    size_t n = VLEN(x);
    const double *xd = VDATA(x), *wd = VDATA(w);
    double s = 0.0;
    for (size_t i = 0; i < n; i++) {
        double p = xd[i] * wd[i];
        s += p * p;
    }
    return s;
}

static sunrealtype k_wrmsnorm(N_Vector x, N_Vector w)
{
    return sqrt(k_wsqrsum(x, w) / (double)VLEN(x));
}

static sunrealtype k_maxnorm(N_Vector x)
{
    size_t n = VLEN(x);
    const double *xd = VDATA(x);
    double m = 0.0;
    for (size_t i = 0; i < n; i++)
        m = fmax(m, fabs(xd[i]));
    return m;
}

/* z = sum_k c[k] X[k] (z may be X[0]). */
static int k_linearcombination(int nv, sunrealtype *c, N_Vector *X, N_Vector z)
{
    size_t n = VLEN(z);
    double *zd = VDATA(z);
    const double *x0 = VDATA(X[0]);
    double c0 = c[0];
    for (size_t i = 0; i < n; i++)
        zd[i] = c0 * x0[i];
    for (int k = 1; k < nv; k++) {
        const double *xd = VDATA(X[k]);
        double ck = c[k];
        for (size_t i = 0; i < n; i++)
            zd[i] += ck * xd[i];
    }
    return 0;
}

/* Z[k] = a[k] x + Y[k]. */
static int k_scaleaddmulti(int nv, sunrealtype *a, N_Vector x, N_Vector *Y, N_Vector *Z)
{
    size_t n = VLEN(x);
    const double *xd = VDATA(x);
    for (int k = 0; k < nv; k++) {
        const double *yd = VDATA(Y[k]);
        double *zd = VDATA(Z[k]), ak = a[k];
        for (size_t i = 0; i < n; i++)
            zd[i] = ak * xd[i] + yd[i];
    }
    return 0;
}

void sim_kernels_nvector(N_Vector v)
{
    N_VEnableFusedOps_Serial(v, SUNTRUE);
    N_Vector_Ops o = v->ops;
    o->nvlinearsum = k_linearsum;
    o->nvconst = k_const;
    o->nvprod = k_prod;
    o->nvdiv = k_div;
    o->nvscale = k_scale;
    o->nvabs = k_abs;
    o->nvinv = k_inv;
    o->nvaddconst = k_addconst;
    o->nvwsqrsumlocal = k_wsqrsum;
    o->nvwrmsnorm = k_wrmsnorm;
    o->nvmaxnorm = k_maxnorm;
    o->nvlinearcombination = k_linearcombination;
    o->nvscaleaddmulti = k_scaleaddmulti;
}

/* ---- matrix operations ---- */

/* Band data of column j from row j - mu to j + ml (rows clipped to the matrix). */
static int km_copy(SUNMatrix A, SUNMatrix B)
{
    if (SUNMatGetID(A) == SUNMATRIX_DENSE) {
        memcpy(SM_DATA_D(B), SM_DATA_D(A), (size_t)SM_LDATA_D(A) * sizeof(double));
        return 0;
    }
    if (SM_UBAND_B(A) != SM_UBAND_B(B) || SM_LBAND_B(A) != SM_LBAND_B(B) ||
        SM_SUBAND_B(A) != SM_SUBAND_B(B))
        return SUNMAT_ILL_INPUT;
    memcpy(SM_DATA_B(B), SM_DATA_B(A), (size_t)SM_LDATA_B(A) * sizeof(double));
    return 0;
}

static int km_zero(SUNMatrix A)
{
    if (SUNMatGetID(A) == SUNMATRIX_DENSE)
        memset(SM_DATA_D(A), 0, (size_t)SM_LDATA_D(A) * sizeof(double));
    else
        memset(SM_DATA_B(A), 0, (size_t)SM_LDATA_B(A) * sizeof(double));
    return 0;
}

/* A = c A + I */
static int km_scaleaddi(sunrealtype c, SUNMatrix A)
{
    if (SUNMatGetID(A) == SUNMATRIX_DENSE) {
        size_t n = (size_t)SM_COLUMNS_D(A), m = (size_t)SM_ROWS_D(A);
        double *a = SM_DATA_D(A);
        for (size_t k = 0; k < n * m; k++)
            a[k] *= c;
        for (size_t j = 0; j < n && j < m; j++)
            a[j * m + j] += 1.0;
        return 0;
    }
    size_t n = (size_t)SM_COLUMNS_B(A), ld = (size_t)SM_LDIM_B(A);
    double *a = SM_DATA_B(A);
    for (size_t k = 0; k < n * ld; k++)
        a[k] *= c;
    for (size_t j = 0; j < n; j++)
        a[j * ld + (size_t)SM_SUBAND_B(A)] += 1.0;
    return 0;
}

void sim_kernels_matrix(SUNMatrix A)
{
    A->ops->copy = km_copy;
    A->ops->zero = km_zero;
    A->ops->scaleaddi = km_scaleaddi;
}

/* ---- LAPACK linear solvers ---- */

typedef struct {
    lapack_int *piv;
    double *inv; /* dense: the inverse, n x n column-major */
    double *work;
    size_t cap; /* n the buffers are sized for */
    int band;
    sunindextype last_flag;
} kls;

static SUNLinearSolver_Type kls_gettype(SUNLinearSolver S)
{
    (void)S;
    return SUNLINEARSOLVER_DIRECT;
}

static SUNLinearSolver_ID kls_getid(SUNLinearSolver S)
{
    kls *c = S->content;
    return c->band ? SUNLINEARSOLVER_LAPACKBAND : SUNLINEARSOLVER_LAPACKDENSE;
}

static int kls_reserve(kls *c, size_t n)
{
    if (n <= c->cap)
        return 0;
    free(c->piv);
    free(c->inv);
    c->piv = malloc(n * sizeof *c->piv);
    c->inv = c->band ? NULL : malloc(2 * n * n * sizeof *c->inv);
    c->work = c->inv ? c->inv + n * n : NULL;
    c->cap = n;
    if (!c->piv || (!c->band && !c->inv)) {
        c->cap = 0;
        return -1;
    }
    return 0;
}

static int kls_setup(SUNLinearSolver S, SUNMatrix A)
{
    kls *c = S->content;
    lapack_int info;
    if (c->band) {
        lapack_int n = (lapack_int)SM_COLUMNS_B(A);
        if (kls_reserve(c, (size_t)n))
            return SUNLS_MEM_FAIL;
        info = LAPACKE_dgbtrf_work(LAPACK_COL_MAJOR, n, n, (lapack_int)SM_LBAND_B(A),
                                   (lapack_int)SM_UBAND_B(A), SM_DATA_B(A),
                                   (lapack_int)SM_LDIM_B(A), c->piv);
    } else {
        lapack_int n = (lapack_int)SM_COLUMNS_D(A);
        if (kls_reserve(c, (size_t)n))
            return SUNLS_MEM_FAIL;
        size_t nn = (size_t)n * (size_t)n;
        memcpy(c->inv, SM_DATA_D(A), nn * sizeof(double));
        info = LAPACKE_dgetrf_work(LAPACK_COL_MAJOR, n, n, c->inv, n, c->piv);
        if (info == 0)
            info = LAPACKE_dgetri_work(LAPACK_COL_MAJOR, n, c->inv, n, c->piv, c->work,
                                       (lapack_int)nn);
    }
    c->last_flag = info;
    /* a zero pivot: CVODE retries with a smaller step */
    return info > 0 ? SUNLS_LUFACT_FAIL : info < 0 ? SUNLS_PACKAGE_FAIL_UNREC : SUNLS_SUCCESS;
}

static int kls_solve(SUNLinearSolver S, SUNMatrix A, N_Vector x, N_Vector b, sunrealtype tol)
{
    (void)tol;
    kls *c = S->content;
    double *xd = N_VGetArrayPointer(x);
    const double *bd = N_VGetArrayPointer(b);
    if (c->band) {
        lapack_int n = (lapack_int)SM_COLUMNS_B(A);
        if (xd != bd)
            memcpy(xd, bd, (size_t)n * sizeof(double));
        lapack_int info = LAPACKE_dgbtrs_work(LAPACK_COL_MAJOR, 'N', n, (lapack_int)SM_LBAND_B(A),
                                              (lapack_int)SM_UBAND_B(A), 1, SM_DATA_B(A),
                                              (lapack_int)SM_LDIM_B(A), c->piv, xd, n);
        return info ? SUNLS_PACKAGE_FAIL_UNREC : SUNLS_SUCCESS;
    }
    lapack_int n = (lapack_int)SM_COLUMNS_D(A);
    /* x = A^{-1} b; b may be x itself: keep a copy */
    memcpy(c->work, bd, (size_t)n * sizeof(double));
    cblas_dgemv(CblasColMajor, CblasNoTrans, n, n, 1.0, c->inv, n, c->work, 1, 0.0, xd, 1);
    return SUNLS_SUCCESS;
}

static sunindextype kls_lastflag(SUNLinearSolver S)
{
    return ((kls *)S->content)->last_flag;
}

static int kls_free(SUNLinearSolver S)
{
    kls *c = S->content;
    if (c) {
        free(c->piv);
        free(c->inv);
        free(c);
    }
    S->content = NULL;
    SUNLinSolFreeEmpty(S);
    return 0;
}

static SUNLinearSolver kls_new(SUNContext ctx, int band)
{
    SUNLinearSolver S = SUNLinSolNewEmpty(ctx);
    kls *c = calloc(1, sizeof *c);
    if (!S || !c) {
        free(c);
        if (S)
            SUNLinSolFreeEmpty(S);
        return NULL;
    }
    c->band = band;
    S->content = c;
    S->ops->gettype = kls_gettype;
    S->ops->getid = kls_getid;
    S->ops->setup = kls_setup;
    S->ops->solve = kls_solve;
    S->ops->lastflag = kls_lastflag;
    S->ops->free = kls_free;
    return S;
}

SUNLinearSolver sim_kernels_dense_solver(SUNContext ctx)
{
    return kls_new(ctx, 0);
}

SUNLinearSolver sim_kernels_band_solver(SUNContext ctx)
{
    return kls_new(ctx, 1);
}
