/* flow.c: the flow of regularised forces, one filament's forces, tables over a period, tracers
 * and the flux above a wall (see flow.h; docs/flow.md). */
#include "flow.h"

#include "sim_kernels.h"

#include <arkode/arkode_erkstep.h>
#include <cvode/cvode.h>
#include <math.h>
#include <nvector/nvector_serial.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sundials/sundials_context.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#define PI 3.14159265358979323846

static double dot3(const double *a, const double *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

void flow_kernel(const flow_fluid *fl, const double x[3], const double y[3], double S[9])
{
    if (fl->kind == FLOW_B_WALL) {
        hydro_kernel(&fl->plane, x, y, fl->eps, fl->mu, S);
        return;
    }
    double r[3] = { x[0] - y[0], x[1] - y[1], x[2] - y[2] };
    hydro_stokeslet(r, fl->eps, fl->mu, S);
    if (fl->kind == FLOW_B_FREE) {
        /* the mirror blob at y* with the force reflected: S(x - y*) Refl, Refl = I - 2 n n^T */
        const double *n = fl->plane.n;
        double h = hydro_wall_height(&fl->plane, y), Si[9];
        double ri[3] = { x[0] - (y[0] - 2 * h * n[0]), x[1] - (y[1] - 2 * h * n[1]),
                         x[2] - (y[2] - 2 * h * n[2]) };
        hydro_stokeslet(ri, fl->eps, fl->mu, Si);
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) {
                double v = 0.0;
                for (int k = 0; k < 3; k++)
                    v += Si[3 * i + k] * ((k == j ? 1.0 : 0.0) - 2.0 * n[k] * n[j]);
                S[3 * i + j] += v;
            }
    }
}

/* The free-space regularised Stokeslet's velocity at r = x - y of force f, added to acc, times
 * 8 pi mu: [f (r^2 + 2 eps^2) + (f . r) r] / (r^2 + eps^2)^(3/2), without forming S. */
static inline void add_stokeslet(const double *r, const double *f, double e2, double *acc)
{
    double r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2], s2 = r2 + e2;
    double inv = 1.0 / (s2 * sqrt(s2)), a = (r2 + 2.0 * e2) * inv;
    double fr = (f[0] * r[0] + f[1] * r[1] + f[2] * r[2]) * inv;
    acc[0] += a * f[0] + fr * r[0];
    acc[1] += a * f[1] + fr * r[1];
    acc[2] += a * f[2] + fr * r[2];
}

/* Free-space blobs as columns: yx, yy, yz, fx, fy, fz [n] each (the free surface's mirror blobs,
 * force reflected by I - 2 n n^T, appended after the M blobs: the image is one more free-space
 * Stokeslet). */
static void pack_blobs(const flow_fluid *fl, size_t M, const double *y, const double *f, size_t n,
                       double *col)
{
    const double *nv = fl->plane.n;
    for (size_t k = 0; k < M; k++)
        for (int i = 0; i < 3; i++) {
            col[(size_t)i * n + k] = y[3 * k + (size_t)i];
            col[(size_t)(3 + i) * n + k] = f[3 * k + (size_t)i];
        }
    if (n == M)
        return;
    for (size_t k = 0; k < M; k++) {
        const double *yk = y + 3 * k, *fk = f + 3 * k;
        double h = hydro_wall_height(&fl->plane, yk), fn = dot3(fk, nv);
        for (int i = 0; i < 3; i++) {
            col[(size_t)i * n + M + k] = yk[i] - 2.0 * h * nv[i];
            col[(size_t)(3 + i) * n + M + k] = fk[i] - 2.0 * fn * nv[i];
        }
    }
}

/* The sum over n column blobs at the points x [3P] from p0 to p1, times c, into u: one pass over
 * the blobs per point with the point hoisted, one sqrt and one division a pair, vectorised over
 * the blobs (SIMD reduction: the sum's order is the lanes'). On x86-64 with GCC, clones for AVX2
 * and the baseline are chosen at load time (the division and square root dominate; AVX2 does
 * four at a time). */
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
__attribute__((target_clones("arch=x86-64-v3", "default")))
#endif
static void
blob_sum(size_t n, const double *restrict col, double e2, double c, size_t p0, size_t p1,
         const double *restrict x, double *restrict u)
{
    const double *restrict yx = col, *restrict yy = col + n, *restrict yz = col + 2 * n;
    const double *restrict fx = col + 3 * n, *restrict fy = col + 4 * n, *restrict fz = col + 5 * n;
    for (size_t p = p0; p < p1; p++) {
        const double x0 = x[3 * p], x1 = x[3 * p + 1], x2 = x[3 * p + 2];
        double a0 = 0.0, a1 = 0.0, a2 = 0.0;
#if defined(__GNUC__) && !defined(__clang__) /* clang at -O1 (the asan build) cannot: -Werror */
#pragma omp simd reduction(+ : a0, a1, a2)
#endif
        for (size_t k = 0; k < n; k++) {
            double r0 = x0 - yx[k], r1 = x1 - yy[k], r2 = x2 - yz[k];
            double s2 = r0 * r0 + r1 * r1 + r2 * r2 + e2;
            double inv = 1.0 / (s2 * sqrt(s2)), a = (s2 + e2) * inv;
            double fr = (fx[k] * r0 + fy[k] * r1 + fz[k] * r2) * inv;
            a0 += a * fx[k] + fr * r0;
            a1 += a * fy[k] + fr * r1;
            a2 += a * fz[k] + fr * r2;
        }
        u[3 * p] = c * a0;
        u[3 * p + 1] = c * a1;
        u[3 * p + 2] = c * a2;
    }
}

enum { FLOW_BLOCK = 64 }; /* points per OpenMP work item */

void flow_velocity(const flow_fluid *fl, size_t M, const double *y, const double *f, size_t P,
                   const double *x, double *u)
{
    double e2 = fl->eps * fl->eps, c = 1.0 / (8.0 * PI * fl->mu);
    int threads = P * M > 20000;
    if (fl->kind == FLOW_B_WALL) {
        long np = (long)P;
#pragma omp parallel for schedule(static) if (threads)
        for (long p = 0; p < np; p++) {
            double acc[3] = { 0, 0, 0 }, S[9];
            const double *xp = x + 3 * p;
            for (size_t k = 0; k < M; k++) {
                const double *fk = f + 3 * k;
                hydro_kernel(&fl->plane, xp, y + 3 * k, fl->eps, fl->mu, S);
                for (int i = 0; i < 3; i++)
                    acc[i] += S[3 * i] * fk[0] + S[3 * i + 1] * fk[1] + S[3 * i + 2] * fk[2];
            }
            memcpy(u + 3 * p, acc, sizeof acc);
        }
        return;
    }
    size_t n = fl->kind == FLOW_B_FREE ? 2 * M : M;
    double stack[6 * 256], *col = n <= 256 ? stack : malloc(6 * n * sizeof(double));
    if (!col) {
        /* no memory for the columns: the same sum pair by pair */
        const double *nv = fl->plane.n;
        for (size_t p = 0; p < P; p++) {
            double acc[3] = { 0, 0, 0 };
            const double *xp = x + 3 * p;
            for (size_t k = 0; k < M; k++) {
                const double *fk = f + 3 * k, *yk = y + 3 * k;
                double r[3] = { xp[0] - yk[0], xp[1] - yk[1], xp[2] - yk[2] };
                add_stokeslet(r, fk, e2, acc);
                if (fl->kind == FLOW_B_FREE) {
                    double h = hydro_wall_height(&fl->plane, yk), fn = dot3(fk, nv);
                    double ri[3] = { r[0] + 2 * h * nv[0], r[1] + 2 * h * nv[1],
                                     r[2] + 2 * h * nv[2] };
                    double fi[3] = { fk[0] - 2 * fn * nv[0], fk[1] - 2 * fn * nv[1],
                                     fk[2] - 2 * fn * nv[2] };
                    add_stokeslet(ri, fi, e2, acc);
                }
            }
            for (int i = 0; i < 3; i++)
                u[3 * p + (size_t)i] = c * acc[i];
        }
        return;
    }
    pack_blobs(fl, M, y, f, n, col);
    long nb = (long)((P + FLOW_BLOCK - 1) / FLOW_BLOCK);
#pragma omp parallel for schedule(static) if (threads)
    for (long b = 0; b < nb; b++) {
        size_t p0 = (size_t)b * FLOW_BLOCK, p1 = p0 + FLOW_BLOCK < P ? p0 + FLOW_BLOCK : P;
        blob_sum(n, col, e2, c, p0, p1, x, u);
    }
    if (col != stack)
        free(col);
}

/* ---- one filament ---- */

/* The cells of the rft representation: hydro's rule with eps = fl_eps. */
static hydro_fluid rft_cells_fluid(const sim_model *m, double fl_eps)
{
    hydro_fluid hf = m->hydro;
    hf.on = 0;
    hf.eps = fl_eps;
    hf.resolution = 0;
    hf.quadrature = 1;
    return hf;
}

size_t flow_fil_points(const sim_model *m, double fl_eps, int sub)
{
    hydro_fluid hf = m->hydro.on ? m->hydro : rft_cells_fluid(m, fl_eps);
    return hydro_fil_cells(&m->fil, &hf, NULL, NULL) * (size_t)(sub < 1 ? 1 : sub);
}

static int fail(char *err, size_t errlen, const char *msg)
{
    if (err && errlen)
        snprintf(err, errlen, "%s", msg);
    return -1;
}

void flow_cells_spread(size_t M, int sub, size_t dim, const double *c, const double *d,
                       const double *F, double *y, double *f)
{
    size_t p = 0;
    for (size_t b = 0; b < M; b++)
        for (int t = 0; t < sub; t++, p++) {
            double s = ((double)t + 0.5) / (double)sub - 0.5;
            for (size_t k = 0; k < 3; k++) {
                y[3 * p + k] = k < dim ? c[dim * b + k] + s * d[dim * b + k] : 0.0;
                f[3 * p + k] = k < dim ? F[dim * b + k] / (double)sub : 0.0;
            }
        }
}

int flow_fil_forces(const sim_model *m, double fl_eps, int sub, double theta0, double dtheta0,
                    const double *alpha, const unsigned char *mode, double *y, double *f, char *err,
                    size_t errlen)
{
    const fil_model *fm = &m->fil;
    size_t N = fm->n_links;
    if (sub < 1)
        sub = 1;
    if (m->hydro.on) {
        size_t M = hydro_fil_cells(fm, &m->hydro, NULL, NULL);
        double *work =
            malloc((hydro_fil_work_size(fm, &m->hydro) + 6 * M + 2 * N) * sizeof(double));
        if (!work)
            return fail(err, errlen, "flow: out of memory");
        double *c = work + hydro_fil_work_size(fm, &m->hydro), *d = c + 2 * M, *F = d + 2 * M;
        double *da = F + 2 * M;
        fil_out out = { da, NULL, NULL, { 0, 0 }, 0, 0, 0, 1 };
        hydro_fil_info info;
        if (hydro_fil_solve(fm, &m->hydro, theta0, dtheta0, alpha, mode, work, &out, &info) !=
            HYDRO_OK) {
            free(work);
            return fail(err, errlen,
                        info.status == HYDRO_ERR_CONTACT
                            ? "flow: the filament touches the wall: no forces"
                            : "flow: the Stokeslet solve failed (mobility not positive definite)");
        }
        hydro_fil_cell_forces(fm, &m->hydro, work, c, d, F);
        flow_cells_spread(M, sub, 2, c, d, F, y, f);
        free(work);
        return 0;
    }
    /* rft: the joint rates, then each link's local drag (force on the fluid c_n u_n n +
     * c_t u_t t, linear along the link) at the cells' sub-points */
    hydro_fluid hf = rft_cells_fluid(m, fl_eps);
    size_t *cells = malloc(N * sizeof *cells);
    hydro_fil_cells(fm, &hf, cells, NULL);
    double *work = malloc((fil_work_size(N) + 2 * (N + 1) + N) * sizeof(double));
    if (!work || !cells) {
        free(work);
        free(cells);
        return fail(err, errlen, "flow: out of memory");
    }
    double *px = work + fil_work_size(N), *py = px + N + 1, *da = py + N + 1;
    fil_out out = { da, NULL, NULL, { 0, 0 }, 0, 0, 0, 0 };
    fil_solve(fm, theta0, dtheta0, alpha, mode, work, &out);
    fil_positions(fm, theta0, alpha, px, py);
    double th = theta0, om = dtheta0, vx = 0.0, vy = 0.0;
    /* each sub-point carries the local (linear) density times its length: the total of
     * each cell stays exact, its moment is the midpoint rule's (second order in the spacing) */
    size_t p = 0;
    for (size_t k = 0; k < N; k++) {
        double tx = cos(th), ty = sin(th), nx = -ty, ny = tx;
        double ds = fm->h[k] / (double)(cells[k] * (size_t)sub);
        for (size_t j = 0; j < cells[k] * (size_t)sub; j++, p++) {
            double s = ((double)j + 0.5) * ds;
            double ux = vx - om * s * ty, uy = vy + om * s * tx;
            double un = ux * nx + uy * ny, ut = ux * tx + uy * ty;
            y[3 * p] = px[k] + s * tx;
            y[3 * p + 1] = py[k] + s * ty;
            y[3 * p + 2] = 0.0;
            f[3 * p] = ds * (fm->c_n[k] * un * nx + fm->c_t[k] * ut * tx);
            f[3 * p + 1] = ds * (fm->c_n[k] * un * ny + fm->c_t[k] * ut * ty);
            f[3 * p + 2] = 0.0;
        }
        vx += -om * fm->h[k] * ty;
        vy += om * fm->h[k] * tx;
        if (k + 1 < N) {
            th += alpha[k];
            om += da[k];
        }
    }
    free(work);
    free(cells);
    return 0;
}

/* ---- tables ---- */

int flow_table_alloc(flow_table *tb, size_t M, size_t ns, double t0, double T)
{
    memset(tb, 0, sizeof *tb);
    tb->M = M;
    tb->ns = ns;
    tb->t0 = t0;
    tb->T = T;
    tb->y = calloc(6 * M * ns + 1, sizeof(double));
    if (!tb->y)
        return -1;
    tb->f = tb->y + 3 * M * ns;
    return 0;
}

void flow_table_free(flow_table *tb)
{
    free(tb->y);
    tb->y = tb->f = NULL;
}

void flow_table_at(const flow_table *tb, double t, double *y, double *f)
{
    size_t n3 = 3 * tb->M;
    if (tb->ns == 1) {
        memcpy(y, tb->y, n3 * sizeof(double));
        memcpy(f, tb->f, n3 * sizeof(double));
        return;
    }
    double s = (t - tb->t0) / tb->T;
    s -= floor(s);
    double pos = s * (double)tb->ns;
    size_t k = (size_t)pos;
    if (k >= tb->ns)
        k = tb->ns - 1;
    double w = pos - (double)k;
    size_t k1 = (k + 1) % tb->ns;
    const double *y0 = tb->y + k * n3, *y1 = tb->y + k1 * n3;
    const double *f0 = tb->f + k * n3, *f1 = tb->f + k1 * n3;
    for (size_t i = 0; i < n3; i++) {
        y[i] = (1.0 - w) * y0[i] + w * y1[i];
        f[i] = (1.0 - w) * f0[i] + w * f1[i];
    }
}

int flow_table_decimate(const flow_table *tb, size_t k, flow_table *out)
{
    if (k < 1 || tb->ns % k)
        return -1;
    if (flow_table_alloc(out, tb->M, tb->ns / k, tb->t0, tb->T))
        return -1;
    size_t n3 = 3 * tb->M;
    for (size_t j = 0; j < out->ns; j++) {
        memcpy(out->y + j * n3, tb->y + j * k * n3, n3 * sizeof(double));
        memcpy(out->f + j * n3, tb->f + j * k * n3, n3 * sizeof(double));
    }
    return 0;
}

void flow_mean_velocity(const flow_fluid *fl, const flow_table *tb, size_t P, const double *x,
                        double *u)
{
    double *us = malloc(3 * P * sizeof(double));
    memset(u, 0, 3 * P * sizeof(double));
    if (!us)
        return;
    size_t n3 = 3 * tb->M;
    for (size_t j = 0; j < tb->ns; j++) {
        flow_velocity(fl, tb->M, tb->y + j * n3, tb->f + j * n3, P, x, us);
        for (size_t i = 0; i < 3 * P; i++)
            u[i] += us[i] / (double)tb->ns;
    }
    free(us);
}

/* ---- tracers ---- */

typedef struct {
    const flow_fluid *fl;
    const flow_table *tb;
    size_t P;
    double *y, *f; /* [3M] the table at t */
} tracer_ctx;

static int tracer_rhs(sunrealtype t, N_Vector x, N_Vector xd, void *ud)
{
    tracer_ctx *c = ud;
    flow_table_at(c->tb, t, c->y, c->f);
    flow_velocity(c->fl, c->tb->M, c->y, c->f, c->P, N_VGetArrayPointer(x), N_VGetArrayPointer(xd));
    return 0;
}

/* The next stop after tr before tend: the table's next sample time (where the linear
 * interpolation has a kink), or tend. */
static double next_stop(const flow_table *tb, double tr, double tend)
{
    double dts = tb->ns > 1 ? tb->T / (double)tb->ns : 0.0, stop = tend;
    if (dts > 0) {
        double nk = floor((tr - tb->t0) / dts + 1e-9) + 1.0;
        double tk = tb->t0 + nk * dts;
        if (tk < stop - 1e-12 * tb->T)
            stop = tk;
    }
    return stop;
}

int flow_tracers(const flow_fluid *fl, const flow_table *tb, size_t P, const double *x0, size_t nt,
                 const double *ts, double *xs, flow_tracer_opts *opt, char *err, size_t errlen)
{
    if (P == 0 || nt == 0)
        return 0;
    int erk = opt->method == FLOW_TRACER_ERK;
    SUNContext ctx = NULL;
    if (SUNContext_Create(NULL, &ctx))
        return fail(err, errlen, "tracers: SUNContext_Create failed");
    tracer_ctx c = { fl, tb, P, malloc(6 * tb->M * sizeof(double)), NULL };
    N_Vector x = N_VNew_Serial((sunindextype)(3 * P), ctx);
    void *cv = NULL, *ark = NULL;
    SUNNonlinearSolver nls = NULL;
    int rc = 0;
    if (x) {
        /* the compiled vector operations (sim_kernels.h): the packaged SUNDIALS' own are built
         * without optimisation and cost as much as the flow itself at a thousand tracers */
        sim_kernels_nvector(x);
        memcpy(N_VGetArrayPointer(x), x0, 3 * P * sizeof(double));
    }
    if (x && erk)
        ark = ERKStepCreate(tracer_rhs, ts[0], x, ctx);
    else if (x) {
        cv = CVodeCreate(CV_ADAMS, ctx);
        nls = SUNNonlinSol_FixedPoint(x, 0, ctx);
    }
    if (!c.y || !x || (erk ? !ark : !cv || !nls)) {
        rc = fail(err, errlen, "tracers: out of memory");
        goto done;
    }
    c.f = c.y + 3 * tb->M;
    memcpy(xs, x0, 3 * P * sizeof(double));
    if (erk ? ERKStepSStolerances(ark, opt->rtol, opt->atol) || ERKStepSetUserData(ark, &c) ||
                  ERKStepSetTableNum(ark, ARKODE_DORMAND_PRINCE_7_4_5) ||
                  ERKStepSetMaxNumSteps(ark, 1000000)
            : CVodeInit(cv, tracer_rhs, ts[0], x) || CVodeSStolerances(cv, opt->rtol, opt->atol) ||
                  CVodeSetUserData(cv, &c) || CVodeSetNonlinearSolver(cv, nls) ||
                  CVodeSetMaxNumSteps(cv, 1000000)) {
        rc = fail(err, errlen, "tracers: integrator set-up failed");
        goto done;
    }
    /* the table's kinks (linear in time between samples) are the flow's only non-smooth
     * points: stop at each so that no step straddles one. Adams restarts its history there;
     * the one-step ERK needs no restart and keeps its step size across. */
    for (size_t k = 1; k < nt; k++) {
        double tr = ts[k - 1];
        while (tr < ts[k]) {
            double stop = next_stop(tb, tr, ts[k]);
            int flag;
            if (erk) {
                ERKStepSetStopTime(ark, stop);
                flag = ERKStepEvolve(ark, stop, x, &tr, ARK_NORMAL);
            } else {
                CVodeSetStopTime(cv, stop);
                flag = CVode(cv, stop, x, &tr, CV_NORMAL);
            }
            if (flag < 0) {
                char msg[160];
                snprintf(msg, sizeof msg, "tracers: %s failed at t = %g (%s)",
                         erk ? "ARKODE" : "CVODE", tr,
                         flag == (erk ? ARK_TOO_MUCH_WORK : CV_TOO_MUCH_WORK) ? "too much work"
                                                                              : "error");
                rc = fail(err, errlen, msg);
                goto done;
            }
            if (!erk && flag == CV_TSTOP_RETURN && stop < ts[k])
                CVodeReInit(cv, tr, x); /* a kink of the table: restart the Adams history */
            if (tr >= stop)
                tr = stop;
        }
        memcpy(xs + k * 3 * P, N_VGetArrayPointer(x), 3 * P * sizeof(double));
    }
    long v;
    if (erk) {
        ERKStepGetNumSteps(ark, &v);
        opt->steps = v;
        ERKStepGetNumRhsEvals(ark, &v);
        opt->rhs_evals = v;
    } else {
        CVodeGetNumSteps(cv, &v);
        opt->steps = v;
        CVodeGetNumRhsEvals(cv, &v);
        opt->rhs_evals = v;
    }
done:
    if (nls)
        SUNNonlinSolFree(nls);
    if (cv)
        CVodeFree(&cv);
    if (ark)
        ERKStepFree(&ark);
    if (x)
        N_VDestroy(x);
    free(c.y);
    SUNContext_Free(&ctx);
    return rc;
}

/* ---- pumping ---- */

double flow_flux_blake(const flow_fluid *fl, size_t M, const double *y, const double *f,
                       const double e[3])
{
    double s = 0.0;
    for (size_t k = 0; k < M; k++)
        s += dot3(f + 3 * k, e) * hydro_wall_height(&fl->plane, y + 3 * k);
    return s / (PI * fl->mu);
}

double flow_flux_integrated(const flow_fluid *fl, size_t M, const double *y, const double *f,
                            const double e[3], const double c[3], int nq)
{
    const double *n = fl->plane.n;
    /* w = n x e: along the wall, in the half-plane */
    double w[3] = { n[1] * e[2] - n[2] * e[1], n[2] * e[0] - n[0] * e[2],
                    n[0] * e[1] - n[1] * e[0] };
    double hc = hydro_wall_height(&fl->plane, c);
    double base[3] = { c[0] - hc * n[0], c[1] - hc * n[1], c[2] - hc * n[2] };
    /* polar coordinates in the half-plane about the point of the wall line nearest the forces'
     * centroid: h = rho sin(phi), s = s0 + rho cos(phi), phi in (0, pi) inner, rho = H t / (1 -
     * t). The far flow is O(1/rho^2) with a zero mean over phi: the flux converges only
     * conditionally, so phi is integrated at each rho; H the forces' mean distance */
    double H = 0.0, s0 = 0.0;
    for (size_t k = 0; k < M; k++) {
        double d[3] = { y[3 * k] - base[0], y[3 * k + 1] - base[1], y[3 * k + 2] - base[2] };
        H += sqrt(dot3(d, d));
        s0 += dot3(d, w);
    }
    H = M ? fmax(H / (double)M, 1e-300) : 1.0;
    s0 = M ? s0 / (double)M : 0.0;
    if (nq < 2)
        nq = 2;
    double *gx = malloc(2 * (size_t)nq * sizeof(double)), *gw = gx ? gx + nq : NULL;
    if (!gx)
        return NAN;
    hydro_gauss_legendre(nq, gx, gw);
    enum { PR = 16, PF = 16 };
    size_t P = (size_t)PR * PF * (size_t)(nq * nq);
    double *x = malloc(7 * P * sizeof(double));
    if (!x) {
        free(gx);
        return NAN;
    }
    double *u = x + 3 * P, *wt = u + 3 * P;
    size_t p = 0;
    for (int ir = 0; ir < PR; ir++)
        for (int qr = 0; qr < nq; qr++) {
            double t = (ir + 0.5 * (gx[qr] + 1.0)) / PR, wr = 0.5 * gw[qr] / PR;
            double rho = H * t / (1.0 - t), drho = H / ((1.0 - t) * (1.0 - t));
            for (int jf = 0; jf < PF; jf++)
                for (int qf = 0; qf < nq; qf++, p++) {
                    double ph = PI * (jf + 0.5 * (gx[qf] + 1.0)) / PF, wf = PI * 0.5 * gw[qf] / PF;
                    double h = rho * sin(ph), s = s0 + rho * cos(ph);
                    for (int i = 0; i < 3; i++)
                        x[3 * p + i] = base[i] + h * n[i] + s * w[i];
                    wt[p] = wr * wf * rho * drho;
                }
        }
    flow_velocity(fl, M, y, f, P, x, u);
    double Q = 0.0;
    for (p = 0; p < P; p++)
        Q += wt[p] * dot3(u + 3 * p, e);
    free(x);
    free(gx);
    return Q;
}
