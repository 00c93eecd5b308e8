/* sim.c: the N-link simulator's core (see sim.h): state and modes, right-hand side, CVODE set-up
 * for the reduced state (free joints only), joint-stop events and mode resolution. */
#include "sim.h"

#include "cv_call.h"
#include "hydro_cilia.h"

#include "profile.h"
#include "scene_schema.h"
#include "sim_kernels.h"

#include <cvode/cvode.h>
#include <math.h>
#include <nvector/nvector_serial.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sunlinsol/sunlinsol_band.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_band.h>
#include <sunmatrix/sunmatrix_dense.h>

/* Root kinds: a free joint reaching its min or max stop; a locked joint whose constraint
 * moment changes sign (it would pull away from the stop). */
enum { ROOT_FREE_MIN, ROOT_FREE_MAX, ROOT_LOCKED };

struct sim_data {
    const sim_model *m; /* &own: the run's own copy of the model */
    sim_model own;      /* the caller's model, its arrays copied into this allocation */
    size_t N, nj;       /* links, joints */
    double t;
    /* base: the drive, or a Hermite segment [h_t0, h_t1] to a measured angle */
    int measured;
    double h_t0, h_t1, h_th0, h_dth0, h_th1, h_dth1;
    /* state: all joint angles, their modes, and the map state index -> joint */
    double *alpha;     /* [nj] accepted state */
    double *alpha_tmp; /* [nj] trial state for the rhs and roots */
    unsigned char *mode;
    unsigned char *just; /* [nj] switched in the current event (no flip back) */
    size_t *free_idx;    /* [nj] */
    size_t n_free;
    double *work;    /* fil_work_size(N) */
    double *nwork;   /* fil_newton_work_size(N) */
    double *nb, *nx; /* [nj] Newton right-hand side and solution, all joints */
    int ls_ready;    /* the elastic solver is set up for time ls_t */
    double ls_t;
    double *dalpha, *lambda, *moment; /* [nj] */
    double *jac, *jwork;              /* analytic Jacobian [nj x nj] and its workspace, or NULL */
    /* roots */
    int n_roots;
    int *rootsfound, *rootdir; /* [2 nj] */
    size_t *root_joint;        /* [2 nj] */
    int *root_kind;            /* [2 nj] */
    /* CVODE */
    SUNContext ctx;
    void *cv;
    N_Vector y;
    N_Vector ydky; /* dense output at a sample time (sim_step2_samples) */
    SUNMatrix A;
    SUNLinearSolver LS;
    sunindextype cv_n;
    sim_stats acc;
    unsigned long gen; /* bumped whenever the state in view (t, alpha, modes) changes */
    unsigned long now_gen;
    int now_valid; /* sim_solve_now's cache (now_out, now_buf) is for generation now_gen */
    fil_out now_out;
    double *now_buf;  /* [3 nj] rates, moments, constraint moments of the cache */
    int root_pending; /* sim_step2_samples: an event at root_t not handled yet (state in y) */
    double root_t;
    double zeno_t;
    long zeno_count;
    void (*event_hook)(void *ctx, sim_data *d);
    void *event_ctx;
    int (*stop)(void *ctx); /* the stop request (sim_set_stop), or NULL */
    void *stop_ctx;
    char err[320];
    int events;    /* joint stops as events: the model's, or stops at -inf, +inf (limit skip off) */
    double *hwork; /* hydro_fil_work_size doubles when m->hydro.on */
    char hmsg[200]; /* why a Stokeslet solve failed (contact, not definite) */
    /* several cilia (m->n_cilia >= 1): K filaments of nj1 joints each, nj = K nj1 */
    int multi;
    size_t K, nj1, view;
    sim_drive *cdrive;  /* [K] each cilium's drive */
    double *cbase;      /* [2K] bases */
    double *cz;         /* [K] their planes' offsets (base[2]) */
    double *cth, *cdth; /* [K] base angles and rates at the last solve */
    double *cil_out;    /* [5K] the last solve's F_pin, M_act, D, P_el per cilium */
    double *now_cil;    /* [5K] sim_solve_now's cache of them */
    fil_out *couts;     /* [K] */
    double *cwork;      /* hydro_cilia_work_size doubles (Stokeslets) */
};

int sim_model_init(sim_model *m, size_t n_links)
{
    memset(m, 0, sizeof *m);
    m->h = calloc(3 * (n_links ? n_links : 1), sizeof(double));
    if (!m->h)
        return -1;
    m->c_n = m->h + n_links;
    m->c_t = m->h + 2 * n_links;
    m->fil.n_links = n_links;
    m->fil.h = m->h;
    m->fil.c_n = m->c_n;
    m->fil.c_t = m->c_t;
    m->fil.law.kind = FIL_LAW_UNIFORM;
    m->fil.limits = FIL_LIMITS_NONE;
    /* the scene schema's links defaults: one place for them */
    m->drive.amplitude = scene_schema_default("actuation.amplitude", 0);
    m->drive.period = scene_schema_default("actuation.period", 0);
    m->rtol = scene_schema_default("solver.rtol", 0);
    m->atol = scene_schema_default("solver.atol", 0);
    m->linsol = SIM_LINSOL_AUTO;
    m->cilia_method = HYDRO_CILIA_AUTO;
    m->bandwidth = (int)scene_schema_default("solver.bandwidth", 0);
    m->max_steps = (long)scene_schema_default("solver.max_steps", 0);
    m->event_tol = scene_schema_default("filament.limits.tol", 0);
    m->periods = scene_schema_default("run.periods", 0);
    m->samples_per_period = (int)scene_schema_default("run.samples_per_period", 0);
    m->periodic_tol = scene_schema_default("run.periodic_tol", 0);
    return 0;
}

void sim_model_free(sim_model *m)
{
    free(m->h);
    free(m->drive_samples);
    free(m->cilia);
    m->cilia = NULL;
    m->n_cilia = 0;
    m->h = m->c_n = m->c_t = m->drive_samples = NULL;
    m->drive.sampled.t = m->drive.sampled.angle = NULL;
}

int sim_model_set_cilia(sim_model *m, const sim_cilium *c, size_t K)
{
    sim_cilium *n = K ? malloc(K * sizeof *n) : NULL;
    if (K && !n)
        return -1;
    if (K)
        memcpy(n, c, K * sizeof *n);
    free(m->cilia);
    m->cilia = n;
    m->n_cilia = K;
    return 0;
}

int sim_model_set_samples(sim_model *m, const double *t, const double *angle, size_t n)
{
    double *s = malloc(2 * (n ? n : 1) * sizeof(double));
    if (!s)
        return -1;
    memcpy(s, t, n * sizeof(double));
    memcpy(s + n, angle, n * sizeof(double));
    free(m->drive_samples);
    m->drive_samples = s;
    m->drive.kind = PROFILE_SAMPLED;
    m->drive.sampled.t = s;
    m->drive.sampled.angle = s + n;
    m->drive.sampled.rate = NULL;
    m->drive.sampled.n = n;
    m->drive.period = n >= 2 ? t[n - 1] - t[0] : 0.0;
    return 0;
}

void sim_drive_eval(const sim_drive *dr, double t, double *theta, double *dtheta)
{
    /* the team's basal profiles (common/profile), unclamped */
    profile_params p = profile_sine_default(dr->amplitude, dr->period);
    p.kind = dr->kind;
    p.sine.phase = dr->phase;
    p.sine.centre = dr->centre;
    p.sine.ramp_periods = dr->ramp_periods;
    p.sweep = dr->sweep;
    p.sampled = dr->sampled;
    profile_eval(&p, t, theta, dtheta);
}

/* Base angle and rate at t: the drive, or the measured Hermite segment. */
static void base_at(const sim_data *d, double t, double *th, double *dth)
{
    if (!d->measured) {
        sim_drive_eval(&d->m->drive, t, th, dth);
        return;
    }
    double hh = d->h_t1 - d->h_t0;
    double s = hh > 0.0 ? (t - d->h_t0) / hh : 1.0;
    if (s < 0.0)
        s = 0.0;
    if (s > 1.0)
        s = 1.0;
    double s2 = s * s, s3 = s2 * s;
    double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
    double d00 = 6 * s2 - 6 * s, d10 = 3 * s2 - 4 * s + 1, d01 = -d00, d11 = 3 * s2 - 2 * s;
    *th = h00 * d->h_th0 + h10 * hh * d->h_dth0 + h01 * d->h_th1 + h11 * hh * d->h_dth1;
    *dth = hh > 0.0 ? (d00 * d->h_th0 + d01 * d->h_th1) / hh + d10 * d->h_dth0 + d11 * d->h_dth1
                    : d->h_dth1;
}

static int events_on(const sim_data *d)
{
    return d->events;
}

/* Base angle and rate of cilium c at t: its own drive (a measured base: the measurement), turned
 * by its angle. */
static void cil_base(const sim_data *d, size_t c, double t, double *th, double *dth)
{
    if (d->measured)
        base_at(d, t, th, dth);
    else
        sim_drive_eval(&d->cdrive[c], t, th, dth);
    *th += d->m->cilia[c].angle;
}

/* Several cilia: every filament's balances (Stokeslets: coupled, one solve; RFT: each its own),
 * out's arrays [K nj1], its scalars the sums; per cilium into d->cil_out. 0 or -1 (hmsg). */
static int solve_multi(sim_data *d, double t, const double *alpha, fil_out *out)
{
    size_t K = d->K, nj1 = d->nj1;
    const unsigned char *mode = events_on(d) ? d->mode : NULL;
    for (size_t c = 0; c < K; c++) {
        cil_base(d, c, t, &d->cth[c], &d->cdth[c]);
        fil_out o = { out->dalpha + c * nj1,
                      out->moment ? out->moment + c * nj1 : NULL,
                      out->lambda ? out->lambda + c * nj1 : NULL,
                      { 0, 0 },
                      0,
                      0,
                      0,
                      out->power };
        d->couts[c] = o;
    }
    if (!d->m->hydro.on) {
        for (size_t c = 0; c < K; c++)
            fil_solve(&d->m->fil, d->cth[c], d->cdth[c], alpha + c * nj1,
                      mode ? mode + c * nj1 : NULL, d->work, &d->couts[c]);
    } else {
        hydro_cilia_set hs = {
            K, d->cbase, (hydro_cilia_method)d->m->cilia_method, d->m->cilia_gmres_tol, d->cz, 0
        };
        hydro_cilia_info hi;
        if (hydro_cilia_solve(&d->m->fil, &d->m->hydro, &hs, d->cth, d->cdth, alpha, mode, d->cwork,
                              d->couts, &hi) != HYDRO_OK) {
            if (hi.status == HYDRO_ERR_CONTACT && hi.pair)
                snprintf(d->hmsg, sizeof d->hmsg,
                         "contact: link %zu of cilium %zu met link %zu of cilium %zu (axes %.3g "
                         "apart) at t = %.10g",
                         hi.link, hi.cilium, hi.link2, hi.cilium2, hi.distance, t);
            else if (hi.status == HYDRO_ERR_CONTACT)
                snprintf(d->hmsg, sizeof d->hmsg,
                         "contact: link %zu of cilium %zu reached the wall (height %.3g) at t = "
                         "%.10g",
                         hi.link, hi.cilium, hi.distance, t);
            else
                snprintf(d->hmsg, sizeof d->hmsg, "stokeslets: the cilia's %s at t = %.10g",
                         hi.status == HYDRO_ERR_NOMEM ? "solve ran out of memory"
                                                      : "mobility solve failed",
                         t);
            out->F_pin[0] = out->F_pin[1] = out->M_act = out->D = out->P_el = 0.0;
            memset(d->cil_out, 0, 5 * K * sizeof(double));
            return -1;
        }
        d->hmsg[0] = 0;
    }
    out->F_pin[0] = out->F_pin[1] = out->M_act = out->D = out->P_el = 0.0;
    for (size_t c = 0; c < K; c++) {
        const fil_out *o = &d->couts[c];
        double *r = d->cil_out + 5 * c;
        r[0] = o->F_pin[0];
        r[1] = o->F_pin[1];
        r[2] = o->M_act;
        r[3] = o->D;
        r[4] = o->P_el;
        out->F_pin[0] += r[0];
        out->F_pin[1] += r[1];
        out->M_act += r[2];
        out->D += r[3];
        out->P_el += r[4];
    }
    return 0;
}

/* Trial joint angles: the accepted ones with the free ones replaced from y. */
static double *scatter(sim_data *d, N_Vector y)
{
    const double *yv = N_VGetArrayPointer(y);
    memcpy(d->alpha_tmp, d->alpha, d->nj * sizeof(double));
    for (size_t k = 0; k < d->n_free; k++)
        d->alpha_tmp[d->free_idx[k]] = yv[k];
    return d->alpha_tmp;
}

/* Returns 0, or -1 when the Stokeslet solve failed (d->hmsg says why; out is zero). */
static int solve_at(sim_data *d, double t, const double *alpha, fil_out *out)
{
    if (d->multi)
        return solve_multi(d, t, alpha, out);
    double th, dth;
    base_at(d, t, &th, &dth);
    if (!d->m->hydro.on) {
        fil_solve(&d->m->fil, th, dth, alpha, events_on(d) ? d->mode : NULL, d->work, out);
        return 0;
    }
    hydro_fil_info hi;
    if (hydro_fil_solve(&d->m->fil, &d->m->hydro, th, dth, alpha, events_on(d) ? d->mode : NULL,
                        d->hwork, out, &hi) == HYDRO_OK) {
        d->hmsg[0] = 0;
        return 0;
    }
    if (hi.status == HYDRO_ERR_CONTACT)
        snprintf(d->hmsg, sizeof d->hmsg,
                 "contact: link %zu of the filament reached the wall (height %.3g) at t = %.10g",
                 hi.link, hi.height, t);
    else
        snprintf(d->hmsg, sizeof d->hmsg,
                 "stokeslets: the mobility is not positive definite at t = %.10g", t);
    return -1;
}

static int rhs(sunrealtype t, N_Vector y, N_Vector ydot, void *ud)
{
    sim_data *d = ud;
    double *a = scatter(d, y), *yd = N_VGetArrayPointer(ydot);
    fil_out out = { d->dalpha, NULL, NULL, { 0, 0 }, 0, 0, 0, 0 };
    if (solve_at(d, t, a, &out))
        return -1; /* contact or a singular mobility: stop (hmsg says why and when) */
    if (d->n_free == 0)
        yd[0] = 0.0; /* dummy component while every joint is locked */
    for (size_t k = 0; k < d->n_free; k++)
        yd[k] = d->dalpha[d->free_idx[k]];
    return 0;
}

/* Root functions, each > 0 where the current modes are consistent, crossing downward at an
 * event: free joints alpha - alpha_min + tol, alpha_max - alpha + tol; locked joints their
 * constraint moment with the sign that pushes off the stop. */
static int groot(sunrealtype t, N_Vector y, sunrealtype *g, void *ud)
{
    sim_data *d = ud;
    const fil_model *fm = &d->m->fil;
    double *a = scatter(d, y);
    int need_lambda = 0;
    for (int r = 0; r < d->n_roots; r++)
        need_lambda |= d->root_kind[r] == ROOT_LOCKED;
    if (need_lambda) {
        fil_out out = { d->dalpha, NULL, d->lambda, { 0, 0 }, 0, 0, 0, 0 };
        if (solve_at(d, t, a, &out))
            return -1;
    }
    for (int r = 0; r < d->n_roots; r++) {
        size_t j = d->root_joint[r];
        switch (d->root_kind[r]) {
        case ROOT_FREE_MIN:
            g[r] = a[j] - fm->alpha_min + d->m->event_tol;
            break;
        case ROOT_FREE_MAX:
            g[r] = fm->alpha_max - a[j] + d->m->event_tol;
            break;
        default:
            g[r] = d->mode[j] == FIL_LOCK_MIN ? -d->lambda[j] : d->lambda[j];
            break;
        }
    }
    return 0;
}

/* The analytic Jacobian for the dense and band solvers: every joint's (fil_jacobian), the free
 * joints' block copied into CVODE's matrix (the band solver keeps its band of it). */
static int jac_fn(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix J, void *ud, N_Vector t1,
                  N_Vector t2, N_Vector t3)
{
    sim_data *d = ud;
    (void)fy;
    (void)t1;
    (void)t2;
    (void)t3;
    double *a = scatter(d, y), th, dth;
    size_t nj = d->nj, nf = d->n_free;
    if (nf == 0) {
        SUNMatZero(J);
        return 0;
    }
    if (d->m->hydro.on) {
        /* Stokeslets: -R_FF^-1 diag(dm/dalpha) with the resistance frozen (hydro_fil_newton);
         * several cilia: each filament's own block, its self-resistance alone (the coupling
         * through the fluid is left to the Newton iteration) */
        size_t K = d->multi ? d->K : 1, nj1 = d->multi ? d->nj1 : nj;
        if (d->multi)
            memset(d->jac, 0, nj * nj * sizeof(double));
        for (size_t c = 0; c < K; c++) {
            size_t o = c * nj1;
            hydro_fluid hf = d->m->hydro;
            if (d->multi) {
                cil_base(d, c, t, &th, &dth);
                hf.wall.p[0] -= d->cbase[2 * c]; /* the filament's base at the origin */
                hf.wall.p[1] -= d->cbase[2 * c + 1];
            } else {
                base_at(d, t, &th, &dth);
            }
            hydro_fil_info hi;
            if (hydro_fil_newton(&d->m->fil, &hf, th, a + o, events_on(d) ? d->mode + o : NULL,
                                 d->hwork, d->jac + o + o * nj, nj, &hi) != HYDRO_OK)
                return 1; /* recoverable: CVODE retries with a smaller step */
        }
    } else if (d->multi) {
        /* each filament's own (RFT) block: the coupling is left to the Newton iteration */
        memset(d->jac, 0, nj * nj * sizeof(double));
        for (size_t c = 0; c < d->K; c++) {
            size_t o = c * d->nj1;
            cil_base(d, c, t, &th, &dth);
            fil_out oc = { d->dalpha + o, NULL, NULL, { 0, 0 }, 0, 0, 0, 0 };
            fil_jacobian(&d->m->fil, th, dth, a + o, events_on(d) ? d->mode + o : NULL, d->jwork,
                         &oc, d->jac + o + o * nj, nj);
        }
    } else {
        base_at(d, t, &th, &dth);
        fil_out out = { d->dalpha, NULL, NULL, { 0, 0 }, 0, 0, 0, 0 };
        fil_jacobian(&d->m->fil, th, dth, a, events_on(d) ? d->mode : NULL, d->jwork, &out, d->jac,
                     nj);
    }
    if (SUNMatGetID(J) == SUNMATRIX_DENSE) {
        for (size_t c = 0; c < nf; c++) {
            const double *col = d->jac + nj * d->free_idx[c];
            double *dst = SM_COLUMN_D(J, (sunindextype)c);
            for (size_t r = 0; r < nf; r++)
                dst[r] = col[d->free_idx[r]];
        }
    } else {
        sunindextype mu = SM_UBAND_B(J), ml = SM_LBAND_B(J), n = (sunindextype)nf;
        for (sunindextype c = 0; c < n; c++) {
            const double *col = d->jac + nj * d->free_idx[c];
            sunindextype r0 = c - mu < 0 ? 0 : c - mu, r1 = c + ml >= n ? n - 1 : c + ml;
            for (sunindextype r = r0; r <= r1; r++)
                SM_ELEMENT_B(J, r, c) = col[d->free_idx[r]];
        }
    }
    return 0;
}

/* The matrix-free linear solver (SIM_LINSOL_ELASTIC): CVODE hands each Newton system
 * (I - gamma J) x = b over; it is solved with the elastic part of J (fil_newton_apply) at the
 * geometry of the last setup, O(N), no matrix. */
static SUNLinearSolver_Type ls_gettype(SUNLinearSolver LS)
{
    (void)LS;
    return SUNLINEARSOLVER_MATRIX_EMBEDDED;
}

/* The geometry and joint stiffnesses at the predicted state, once per step: CVODE (6.4) does not
 * call a setup for a matrix-embedded solver, so the Newton iterations of one step (same tcur)
 * share it, and a new tcur (a new step or a retry) sets it up again. */
static int ls_prepare(sim_data *d)
{
    sunrealtype tcur, gamma, rl1;
    N_Vector ypred, yn, fn, zn1;
    void *ud;
    if (CVodeGetNonlinearSystemData(d->cv, &tcur, &ypred, &yn, &fn, &gamma, &rl1, &zn1, &ud))
        return -1;
    if (d->ls_ready && tcur == d->ls_t)
        return 0;
    double *a = scatter(d, ypred), th, dth;
    base_at(d, tcur, &th, &dth);
    fil_newton_setup(&d->m->fil, th, a, d->nwork);
    d->ls_t = tcur;
    d->ls_ready = 1;
    return 0;
}

/* Solve with the current gamma. */
static int ls_solve(SUNLinearSolver LS, SUNMatrix A, N_Vector x, N_Vector b, sunrealtype tol)
{
    sim_data *d = LS->content;
    (void)A;
    (void)tol;
    sunrealtype gamma;
    if (ls_prepare(d) || CVodeGetCurrentGamma(d->cv, &gamma))
        return -1;
    const double *bv = N_VGetArrayPointer(b);
    double *xv = N_VGetArrayPointer(x);
    if (d->n_free == 0) {
        xv[0] = bv[0];
        return 0;
    }
    memset(d->nb, 0, d->nj * sizeof(double));
    for (size_t k = 0; k < d->n_free; k++)
        d->nb[d->free_idx[k]] = bv[k];
    fil_newton_apply(&d->m->fil, events_on(d) ? d->mode : NULL, gamma, d->nb, d->nx, d->nwork);
    for (size_t k = 0; k < d->n_free; k++)
        xv[k] = d->nx[d->free_idx[k]];
    return 0;
}

static int ls_free(SUNLinearSolver LS)
{
    LS->content = NULL;
    SUNLinSolFreeEmpty(LS);
    return 0;
}

static SUNLinearSolver ls_new(sim_data *d)
{
    SUNLinearSolver LS = SUNLinSolNewEmpty(d->ctx);
    if (!LS)
        return NULL;
    LS->ops->gettype = ls_gettype;
    LS->ops->solve = ls_solve;
    LS->ops->free = ls_free;
    LS->content = d;
    return LS;
}

static void err_handler(int code, const char *module, const char *function, char *msg, void *ud)
{
    sim_data *d = ud;
    (void)code;
    snprintf(d->err, sizeof d->err, "%s %s: %s", module, function, msg);
}

/* Add the current CVODE instance's counters to the accumulated ones (before a re-init). */
static void flush_stats(sim_data *d)
{
    if (!d->cv)
        return;
    long v;
    CVodeGetNumSteps(d->cv, &v);
    d->acc.steps += v;
    CVodeGetNumRhsEvals(d->cv, &v);
    d->acc.rhs_evals += v;
    CVodeGetNumGEvals(d->cv, &v);
    d->acc.root_evals += v;
    CVodeGetNumErrTestFails(d->cv, &v);
    d->acc.err_test_fails += v;
    CVodeGetNumNonlinSolvConvFails(d->cv, &v);
    d->acc.nonlin_fails += v;
    if (CVodeGetNumJacEvals(d->cv, &v) == CV_SUCCESS)
        d->acc.jac_evals += v;
    if (CVodeGetNumLinRhsEvals(d->cv, &v) == CV_SUCCESS)
        d->acc.lin_rhs_evals += v;
}

static void cv_destroy(sim_data *d)
{
    flush_stats(d);
    if (d->cv)
        CVodeFree(&d->cv);
    if (d->LS)
        SUNLinSolFree(d->LS);
    if (d->A)
        SUNMatDestroy(d->A);
    if (d->y)
        N_VDestroy(d->y);
    if (d->ydky)
        N_VDestroy(d->ydky);
    d->ydky = NULL;
    d->cv = NULL;
    d->LS = NULL;
    d->A = NULL;
    d->y = NULL;
    d->cv_n = 0;
}

/* Build the reduced state (free joints) and the root list from the modes, and (re)start
 * CVODE at d->t: same size -> CVodeReInit, else a new instance of the new size. */
static sim_status cv_setup(sim_data *d)
{
    const sim_model *m = d->m;
    d->n_free = 0;
    d->n_roots = 0;
    for (size_t j = 0; j < d->nj; j++) {
        if (d->mode[j] == FIL_FREE) {
            d->free_idx[d->n_free++] = j;
            if (events_on(d)) {
                d->root_joint[d->n_roots] = j;
                d->root_kind[d->n_roots++] = ROOT_FREE_MIN;
                d->root_joint[d->n_roots] = j;
                d->root_kind[d->n_roots++] = ROOT_FREE_MAX;
            }
        } else {
            d->root_joint[d->n_roots] = j;
            d->root_kind[d->n_roots++] = ROOT_LOCKED;
        }
    }
    sunindextype n = (sunindextype)(d->n_free ? d->n_free : 1);
    int flag = 0;
/* each CVODE set-up call checked: the first that fails is named (CV_CALL), none after it runs */
#define SETUP(call)                                                                                \
    do {                                                                                           \
        if (flag == 0 && CV_CALL(call, d->err, sizeof d->err, "sim"))                              \
            flag = -1;                                                                             \
    } while (0)
    d->ls_ready = 0; /* new modes, new state: the elastic solver sets up again */
    if (d->cv && n == d->cv_n) {
        flush_stats(d);
        for (size_t k = 0; k < d->n_free; k++)
            NV_Ith_S(d->y, k) = d->alpha[d->free_idx[k]];
        if (d->n_free == 0)
            NV_Ith_S(d->y, 0) = 0.0;
        SETUP(CVodeReInit(d->cv, d->t, d->y));
    } else {
        cv_destroy(d);
        d->y = N_VNew_Serial(n, d->ctx);
        if (!d->y)
            return SIM_ERR_NOMEM;
        int kernels = !(m->disable & SIM_DISABLE_COMPILED_KERNELS);
        if (kernels)
            sim_kernels_nvector(d->y); /* CVODE's vectors are clones of y */
        for (size_t k = 0; k < d->n_free; k++)
            NV_Ith_S(d->y, k) = d->alpha[d->free_idx[k]];
        if (d->n_free == 0)
            NV_Ith_S(d->y, 0) = 0.0;
        d->cv = CVodeCreate(CV_BDF, d->ctx);
        if (!d->cv)
            return SIM_ERR_NOMEM;
        CVodeSetErrHandlerFn(d->cv, err_handler, d);
        SETUP(CVodeInit(d->cv, rhs, d->t, d->y));
        SETUP(CVodeSStolerances(d->cv, m->rtol, m->atol));
        SETUP(CVodeSetUserData(d->cv, d));
        sim_linsol ls = m->linsol;
        if (ls == SIM_LINSOL_AUTO && m->hydro.on)
            ls = SIM_LINSOL_DENSE; /* the elastic solver's Newton matrix is RFT's */
        if (d->multi && ls != SIM_LINSOL_BAND)
            ls = SIM_LINSOL_DENSE; /* several cilia: a block-diagonal Newton matrix */
        if (ls == SIM_LINSOL_AUTO)
            ls = n < SIM_LINSOL_AUTO_N ? SIM_LINSOL_DENSE : SIM_LINSOL_ELASTIC;
        if (ls == SIM_LINSOL_ELASTIC) {
            d->A = NULL;
            d->LS = ls_new(d);
        } else if (ls == SIM_LINSOL_BAND && m->bandwidth < n - 1) {
            sunindextype bw = m->bandwidth;
            d->A = SUNBandMatrix(n, bw, bw, d->ctx);
            if (d->A && kernels)
                d->LS = sim_kernels_band_solver(d->ctx);
            else
                d->LS = d->A ? SUNLinSol_Band(d->y, d->A, d->ctx) : NULL;
        } else {
            d->A = SUNDenseMatrix(n, n, d->ctx);
            if (d->A && kernels)
                d->LS = sim_kernels_dense_solver(d->ctx);
            else
                d->LS = d->A ? SUNLinSol_Dense(d->y, d->A, d->ctx) : NULL;
        }
        if (d->A && kernels)
            sim_kernels_matrix(d->A); /* lsetup's copies and I - gamma J */
        if (!d->LS)
            return SIM_ERR_NOMEM;
        SETUP(CVodeSetLinearSolver(d->cv, d->LS, d->A));
        /* the analytic Jacobian is resistive-force theory's: with Stokeslet drag it is a poor
         * Newton matrix (the paper's N = 40 filament took 55654 steps a period with it, 516
         * with CVODE's difference quotients of the true right-hand side), so Stokeslet runs
         * take their own, the Stokeslet resistance frozen (hydro_fil_newton; the difference
         * quotients under SIM_DISABLE_ANALYTIC_JACOBIAN) */
        if (d->A && !(m->disable & SIM_DISABLE_ANALYTIC_JACOBIAN)) {
            if (!d->jac) {
                size_t nj = d->nj ? d->nj : 1;
                d->jac = malloc((nj * nj + fil_jacobian_work_size(d->N)) * sizeof(double));
                if (!d->jac)
                    return SIM_ERR_NOMEM;
                d->jwork = d->jac + nj * nj;
            }
            SETUP(CVodeSetJacFn(d->cv, jac_fn));
        }
        if (d->A)
            SETUP(CVodeSetJacEvalFrequency(d->cv, m->jac_every > 0 ? m->jac_every : SIM_JAC_EVERY));
        SETUP(CVodeSetMaxNumSteps(d->cv, m->max_steps));
        if (m->hmax > 0.0)
            SETUP(CVodeSetMaxStep(d->cv, m->hmax));
        SETUP(CVodeSetNoInactiveRootWarn(d->cv));
        d->cv_n = n;
    }
    SETUP(CVodeRootInit(d->cv, d->n_roots, d->n_roots ? groot : NULL));
    if (flag == 0 && d->n_roots) {
        for (int r = 0; r < d->n_roots; r++)
            d->rootdir[r] = -1;
        SETUP(CVodeSetRootDirection(d->cv, d->rootdir));
    }
    d->acc.reinits++;
#undef SETUP
    if (flag != 0) {
        size_t l = strlen(d->err);
        snprintf(d->err + l, sizeof d->err - l, " at t = %.17g", d->t);
        return SIM_ERR_SOLVER;
    }
    return SIM_OK;
}

/* Make the modes consistent at d->t: a locked joint whose constraint moment would pull it off
 * its stop is freed; a free joint at a stop moving into it is locked. One switch at a time,
 * re-solving after each; a joint switched once in this event (d->just) is not switched back,
 * which bounds the loop by nj switches and rules out flip-flopping at one instant. */
static void resolve_modes(sim_data *d)
{
    const fil_model *fm = &d->m->fil;
    double tol = d->m->event_tol;
    for (size_t it = 0; it <= d->nj; it++) {
        fil_out out = { d->dalpha, NULL, d->lambda, { 0, 0 }, 0, 0, 0, 0 };
        solve_at(d, d->t, d->alpha, &out);
        size_t sw = d->nj;
        unsigned char to = FIL_FREE;
        for (size_t j = 0; j < d->nj && sw == d->nj; j++) {
            if (d->just[j])
                continue;
            if (d->mode[j] == FIL_LOCK_MIN && d->lambda[j] > 0.0) {
                sw = j;
                to = FIL_FREE;
            } else if (d->mode[j] == FIL_LOCK_MAX && d->lambda[j] < 0.0) {
                sw = j;
                to = FIL_FREE;
            } else if (d->mode[j] == FIL_FREE && d->alpha[j] <= fm->alpha_min + tol &&
                       d->dalpha[j] < 0.0) {
                sw = j;
                to = FIL_LOCK_MIN;
            } else if (d->mode[j] == FIL_FREE && d->alpha[j] >= fm->alpha_max - tol &&
                       d->dalpha[j] > 0.0) {
                sw = j;
                to = FIL_LOCK_MAX;
            }
        }
        if (sw == d->nj)
            return;
        d->mode[sw] = to;
        d->just[sw] = 1;
        if (to == FIL_LOCK_MIN)
            d->alpha[sw] = fm->alpha_min;
        else if (to == FIL_LOCK_MAX)
            d->alpha[sw] = fm->alpha_max;
    }
}

/* Several cilia: their own copy of the cilia, drives, bases and scratch (one allocation), and
 * the coupled solve's workspace. 0 or -1 (no memory). */
static int sim_data_cilia(sim_data *d, const sim_model *m)
{
    size_t K = m->n_cilia;
    size_t bytes =
        K * (sizeof(sim_drive) + sizeof(sim_cilium) + sizeof(fil_out)) + K * 15 * sizeof(double);
    unsigned char *p = calloc(1, bytes);
    if (!p)
        return -1;
    d->multi = 1;
    d->cdrive = (sim_drive *)(void *)p;
    sim_cilium *own = (sim_cilium *)(void *)(d->cdrive + K);
    d->couts = (fil_out *)(void *)(own + K);
    d->cbase = (double *)(void *)(d->couts + K);
    d->cz = d->cbase + 2 * K;
    d->cth = d->cz + K;
    d->cdth = d->cth + K;
    d->cil_out = d->cdth + K;
    d->now_cil = d->cil_out + 5 * K;
    memcpy(own, m->cilia, K * sizeof *own);
    d->own.cilia = own;
    for (size_t c = 0; c < K; c++) {
        d->cdrive[c] = d->own.drive;
        if (d->own.drive.kind == PROFILE_SINE) {
            d->cdrive[c].phase += own[c].phase;
            if (!isnan(own[c].amplitude))
                d->cdrive[c].amplitude = own[c].amplitude;
            if (!isnan(own[c].centre))
                d->cdrive[c].centre = own[c].centre;
        }
        d->cbase[2 * c] = own[c].base[0];
        d->cbase[2 * c + 1] = own[c].base[1];
        d->cz[c] = own[c].base[2];
    }
    if (m->hydro.on) {
        hydro_cilia_set hs = { K, d->cbase, HYDRO_CILIA_DIRECT, 0.0, d->cz, 0 };
        d->cwork = malloc(hydro_cilia_set_work_size(&m->fil, &m->hydro, &hs) * sizeof(double));
        if (!d->cwork) {
            free(p);
            d->cdrive = NULL;
            return -1;
        }
    }
    return 0;
}

sim_data *sim_data_new(const sim_model *m)
{
    size_t K = m->n_cilia ? m->n_cilia : 1;
    size_t N = m->fil.n_links, nj = K * (N ? N - 1 : 0), nr = 2 * nj + 1;
    size_t ns = m->drive.kind == PROFILE_SAMPLED ? m->drive.sampled.n : 0;
    size_t nd = 7 * nj + fil_work_size(N) + fil_newton_work_size(N) + 1 + 3 * N + 2 * ns;
    size_t bytes = sizeof(sim_data) + nd * sizeof(double) + (nj + nr) * sizeof(size_t) +
                   3 * nr * sizeof(int) + 2 * nj + 16;
    /* one allocation: the struct, then doubles, size_t, int, char arrays */
    unsigned char *p = calloc(1, bytes);
    if (!p)
        return NULL;
    sim_data *d = (sim_data *)(void *)p;
    double *dp = (double *)(void *)(p + sizeof(sim_data));
    /* the model is copied, arrays and all: a caller may change or free its own afterwards */
    d->own = *m;
    double *own_h = dp + nd - 3 * N - 2 * ns;
    memcpy(own_h, m->fil.h, N * sizeof(double));
    memcpy(own_h + N, m->fil.c_n, N * sizeof(double));
    memcpy(own_h + 2 * N, m->fil.c_t, N * sizeof(double));
    d->own.h = own_h;
    d->own.c_n = own_h + N;
    d->own.c_t = own_h + 2 * N;
    d->own.fil.h = d->own.h;
    d->own.fil.c_n = d->own.c_n;
    d->own.fil.c_t = d->own.c_t;
    d->own.drive_samples = NULL; /* not the run's to free */
    if (ns) {
        double *own_s = own_h + 3 * N;
        memcpy(own_s, m->drive.sampled.t, ns * sizeof(double));
        memcpy(own_s + ns, m->drive.sampled.angle, ns * sizeof(double));
        d->own.drive.sampled.t = own_s;
        d->own.drive.sampled.angle = own_s + ns;
        d->own.drive.sampled.rate = NULL;
    }
    /* the switchboard's links bits that act on the run's copy of the model */
    if (m->disable & SIM_DISABLE_UNIFORM_PATH)
        d->own.fil.linear = 0; /* the law as given, even when it is linear */
    d->events = m->fil.limits == FIL_LIMITS_EVENTS;
    if ((m->disable & SIM_DISABLE_LIMIT_SKIP) && m->fil.limits == FIL_LIMITS_NONE) {
        d->events = 1; /* the event machinery against stops no joint reaches */
        d->own.fil.alpha_min = -INFINITY;
        d->own.fil.alpha_max = INFINITY;
    }
    d->m = &d->own;
    d->N = N;
    d->nj = nj;
    d->alpha = dp;
    d->alpha_tmp = dp + nj;
    d->dalpha = dp + 2 * nj;
    d->lambda = dp + 3 * nj;
    d->moment = dp + 4 * nj;
    d->work = dp + 5 * nj;
    d->nb = d->work + fil_work_size(N);
    d->nx = d->nb + nj;
    d->nwork = d->nx + nj;
    size_t *sp = (size_t *)(void *)(dp + nd);
    d->free_idx = sp;
    d->root_joint = sp + nj;
    int *ip = (int *)(void *)(sp + nj + nr);
    d->rootsfound = ip;
    d->rootdir = ip + nr;
    d->root_kind = ip + 2 * nr;
    unsigned char *cp = (unsigned char *)(ip + 3 * nr);
    d->mode = cp;
    d->just = cp + nj;
    if (m->hydro.on) { /* several cilia: for each filament's Newton block (jac_fn) */
        d->hwork = malloc(hydro_fil_work_size(&m->fil, &m->hydro) * sizeof(double));
        if (!d->hwork) {
            free(p);
            return NULL;
        }
    }
    d->K = K;
    d->nj1 = N ? N - 1 : 0;
    if (m->n_cilia && sim_data_cilia(d, m)) {
        free(d->hwork);
        free(p);
        return NULL;
    }
    if (SUNContext_Create(NULL, &d->ctx) != 0) {
        free(d->cdrive);
        free(d->cwork);
        free(d->hwork);
        free(p);
        return NULL;
    }
    return d;
}

void sim_data_free(sim_data *d)
{
    if (!d)
        return;
    cv_destroy(d);
    SUNContext_Free(&d->ctx);
    free(d->jac);
    free(d->now_buf);
    free(d->hwork);
    free(d->cdrive);
    free(d->cwork);
    free(d);
}

sim_status sim_reset(sim_data *d, double t0, const double *alpha)
{
    const fil_model *fm = &d->m->fil;
    cv_destroy(d);
    memset(&d->acc, 0, sizeof d->acc);
    d->err[0] = 0;
    d->hmsg[0] = 0;
    d->t = t0;
    d->measured = 0;
    d->root_pending = 0;
    d->gen++;
    d->zeno_t = t0;
    d->zeno_count = 0;
    for (size_t j = 0; j < d->nj; j++) {
        double a = alpha ? alpha[j] : 0.0;
        if (fm->limits == FIL_LIMITS_EVENTS) {
            if (a < fm->alpha_min)
                a = fm->alpha_min;
            if (a > fm->alpha_max)
                a = fm->alpha_max;
        }
        d->alpha[j] = a;
        d->mode[j] = FIL_FREE;
        d->just[j] = 0;
    }
    if (events_on(d))
        resolve_modes(d);
    return cv_setup(d);
}

void sim_step1(sim_data *d, double t_next, const double *meas)
{
    d->gen++; /* the base in view may change */
    if (!meas) {
        d->measured = 0;
        return;
    }
    /* the segment starts where the base is now (the drive's or the last measurement's) */
    double th, dth;
    base_at(d, d->t, &th, &dth);
    d->h_t0 = d->t;
    d->h_th0 = th;
    d->h_dth0 = dth;
    d->h_t1 = t_next;
    d->h_th1 = meas[0];
    d->h_dth1 = meas[1];
    d->measured = 1;
}

/* Copy the integrator's state back into the joint angles. */
static void gather(sim_data *d)
{
    d->gen++;
    for (size_t k = 0; k < d->n_free; k++)
        d->alpha[d->free_idx[k]] = NV_Ith_S(d->y, k);
}

/* A joint event at d->t: switch the joints whose roots fired, make the rest consistent,
 * restart CVODE on the new reduced state. */
static sim_status handle_event(sim_data *d)
{
    const fil_model *fm = &d->m->fil;
    CVodeGetRootInfo(d->cv, d->rootsfound);
    memset(d->just, 0, d->nj);
    for (int r = 0; r < d->n_roots; r++) {
        if (!d->rootsfound[r])
            continue;
        size_t j = d->root_joint[r];
        d->just[j] = 1;
        switch (d->root_kind[r]) {
        case ROOT_FREE_MIN:
            d->mode[j] = FIL_LOCK_MIN;
            d->alpha[j] = fm->alpha_min;
            break;
        case ROOT_FREE_MAX:
            d->mode[j] = FIL_LOCK_MAX;
            d->alpha[j] = fm->alpha_max;
            break;
        default:
            d->mode[j] = FIL_FREE;
            break;
        }
    }
    resolve_modes(d);
    d->gen++;
    d->acc.events++;
    /* Zeno guard: events piling up at one instant (relative 1e-12 of a period). */
    if (d->t - d->zeno_t <= 1e-12 * d->m->drive.period) {
        if (++d->zeno_count > (long)(4 * d->nj + 8)) {
            snprintf(d->err, sizeof d->err,
                     "joint events accumulate at t = %.17g (Zeno): %ld events at one instant", d->t,
                     d->zeno_count);
            return SIM_ERR_ZENO;
        }
    } else {
        d->zeno_t = d->t;
        d->zeno_count = 0;
    }
    return cv_setup(d);
}

static int pending_root(sim_data *d, double t_end, const double *ts, size_t nts, size_t *k,
                        sim_sample_fn f, void *ctx, sim_status *st);

sim_status sim_step2(sim_data *d, double t_next)
{
    if (d->root_pending) {
        size_t k = 0;
        sim_status st = SIM_OK;
        int r = pending_root(d, t_next, NULL, 0, &k, NULL, NULL, &st);
        if (r < 0)
            return st;
        if (r > 0) {
            d->t = t_next;
            return SIM_OK;
        }
    }
    while (d->t < t_next) {
        if (d->stop && d->stop(d->stop_ctx))
            return SIM_STOPPED;
        if (d->measured)
            CVodeSetStopTime(d->cv, t_next);
        sunrealtype tret = d->t;
        int flag = CVode(d->cv, t_next, d->y, &tret, CV_NORMAL);
        gather(d);
        d->t = tret;
        if (flag == CV_ROOT_RETURN) {
            sim_status st = handle_event(d);
            if (st != SIM_OK)
                return st;
            if (d->event_hook)
                d->event_hook(d->event_ctx, d);
            continue;
        }
        if (flag < 0 && d->hmsg[0]) {
            snprintf(d->err, sizeof d->err, "%s", d->hmsg);
            return SIM_ERR_SOLVER;
        }
        if (flag < 0) {
            char reason[200];
            snprintf(reason, sizeof reason, "%.199s", d->err);
            char *name = CVodeGetReturnFlagName(flag); /* malloc'd by CVODE */
            snprintf(d->err, sizeof d->err, "%.40s at t = %.10g: %.199s", name ? name : "CVODE",
                     tret, reason);
            free(name);
            return SIM_ERR_SOLVER;
        }
        d->t = t_next;
        d->gen++;
    }
    return SIM_OK;
}

/* A CVODE failure's message (flag < 0) with the time reached. */
static sim_status solver_failed(sim_data *d, int flag, double tret)
{
    /* the state CVODE reached, as the stepping-to-each-output path keeps it */
    gather(d);
    d->t = tret;
    if (d->hmsg[0]) { /* a Stokeslet solve failed (a contact): its own message */
        snprintf(d->err, sizeof d->err, "%s", d->hmsg);
        return SIM_ERR_SOLVER;
    }
    char reason[200];
    snprintf(reason, sizeof reason, "%.199s", d->err);
    char *name = CVodeGetReturnFlagName(flag); /* malloc'd by CVODE */
    snprintf(d->err, sizeof d->err, "%.40s at t = %.10g: %.199s", name ? name : "CVODE", tret,
             reason);
    free(name);
    return SIM_ERR_SOLVER;
}

/* The state at ts (within CVODE's last step) into d->alpha and d->t. */
static int dense_at(sim_data *d, double ts)
{
    if (!d->ydky) {
        d->ydky = N_VClone(d->y);
        if (!d->ydky)
            return -1;
    }
    if (CVodeGetDky(d->cv, ts, 0, d->ydky) != CV_SUCCESS)
        return -1;
    for (size_t k = 0; k < d->n_free; k++)
        d->alpha[d->free_idx[k]] = NV_Ith_S(d->ydky, k);
    d->t = ts;
    d->gen++;
    return 0;
}

/* Error at a failed dense output. */
static sim_status dky_failed(sim_data *d, double t)
{
    snprintf(d->err, sizeof d->err, "CVodeGetDky failed at t = %.17g", t);
    return SIM_ERR_SOLVER;
}

/* A joint event CVODE reported at d->root_t, beyond the end of the call that took the step
 * (CV_ONE_STEP cannot stop at the end as CV_NORMAL does): outputs and the state up to the root
 * still come from the step's interpolant (CVODE is not called until the event is handled), the
 * root's state is still in d->y. Handles the event once the root is reached: returns 1 when
 * t_end is before the root (state at t_end in view), 0 when the event was handled, or -1. */
static int pending_root(sim_data *d, double t_end, const double *ts, size_t nts, size_t *k,
                        sim_sample_fn f, void *ctx, sim_status *st)
{
    double tr = d->root_t;
    for (; *k < nts && ts[*k] < tr && ts[*k] <= t_end; (*k)++) {
        if (dense_at(d, ts[*k])) {
            *st = dky_failed(d, ts[*k]);
            return -1;
        }
        f(ctx, d, *k);
    }
    if (t_end < tr) {
        if (dense_at(d, t_end)) {
            *st = dky_failed(d, t_end);
            return -1;
        }
        return 1;
    }
    gather(d);
    d->t = tr;
    for (; *k < nts && ts[*k] <= tr; (*k)++)
        f(ctx, d, *k);
    d->root_pending = 0;
    *st = handle_event(d);
    if (*st == SIM_OK && d->event_hook)
        d->event_hook(d->event_ctx, d);
    return *st == SIM_OK ? 0 : -1;
}

sim_status sim_step2_samples(sim_data *d, double t_next, const double *ts, size_t nts,
                             sim_sample_fn f, void *ctx)
{
    size_t k = 0;
    sim_status st = SIM_OK;
    if (d->measured) {
        for (; k < nts; k++) {
            st = sim_step2(d, ts[k]);
            if (st != SIM_OK)
                return st;
            f(ctx, d, k);
        }
        return sim_step2(d, t_next);
    }
    long nsteps = 0; /* steps since the last output: the budget max_steps (as CV_NORMAL's) */
    for (;;) {
        if (d->stop && d->stop(d->stop_ctx))
            return SIM_STOPPED; /* after a step and the outputs it covered */
        if (d->root_pending) {
            int r = pending_root(d, t_next, ts, nts, &k, f, ctx, &st);
            if (r < 0)
                return st;
            if (r > 0)
                return SIM_OK;
            nsteps = 0;
        }
        if (d->n_free == 0) {
            /* every joint locked: CVODE's steps on the dummy state are unbounded, and only the
             * output times bound how far apart the constraint moments' signs are checked (as in
             * sim_step2), so step to each output time */
            double tn = k < nts ? ts[k] : t_next;
            st = sim_step2(d, tn);
            if (st != SIM_OK)
                return st;
            if (k == nts)
                return SIM_OK;
            f(ctx, d, k++);
            continue;
        }
        sunrealtype tcur = d->t;
        if (CVodeGetCurrentTime(d->cv, &tcur) != CV_SUCCESS)
            tcur = d->t;
        /* the outputs the last step covers, from its interpolant */
        for (; k < nts && ts[k] <= tcur && ts[k] <= t_next; k++) {
            if (dense_at(d, ts[k]))
                return dky_failed(d, ts[k]);
            f(ctx, d, k);
            nsteps = 0;
        }
        if (tcur >= t_next) {
            /* past the end: the state at t_next from the same interpolant (as CV_NORMAL) */
            if (d->t != t_next && dense_at(d, t_next))
                return dky_failed(d, t_next);
            d->t = t_next;
            return SIM_OK;
        }
        if (++nsteps > d->m->max_steps) {
            snprintf(d->err, sizeof d->err,
                     "CV_TOO_MUCH_WORK at t = %.10g: %ld steps before the next output time "
                     "(solver.max_steps)",
                     (double)tcur, d->m->max_steps);
            return SIM_ERR_SOLVER;
        }
        /* tout only sets the first step's size and direction: the next output time, as the
         * stepping driver's CV_NORMAL calls would */
        sunrealtype tret = d->t, tout = k < nts ? ts[k] : t_next;
        int flag = CVode(d->cv, tout, d->y, &tret, CV_ONE_STEP);
        if (flag < 0)
            return solver_failed(d, flag, tret);
        if (flag == CV_ROOT_RETURN) {
            d->root_pending = 1;
            d->root_t = tret;
        }
    }
}

void sim_set_stop(sim_data *d, int (*stop)(void *ctx), void *ctx)
{
    d->stop = stop;
    d->stop_ctx = ctx;
}

void sim_set_event_hook(sim_data *d, void (*hook)(void *ctx, sim_data *d), void *ctx)
{
    d->event_hook = hook;
    d->event_ctx = ctx;
}

double sim_time(const sim_data *d)
{
    return d->t;
}

void sim_base(const sim_data *d, double *theta0, double *dtheta0)
{
    if (d->multi)
        cil_base(d, d->view, d->t, theta0, dtheta0);
    else
        base_at(d, d->t, theta0, dtheta0);
}

const double *sim_alpha(const sim_data *d)
{
    return d->alpha + d->view * d->nj1;
}

const unsigned char *sim_modes(const sim_data *d)
{
    return d->mode + d->view * d->nj1;
}

void sim_view(sim_data *d, size_t c)
{
    d->view = c < d->K ? c : 0;
}

size_t sim_view_of(const sim_data *d)
{
    return d->view;
}

size_t sim_cilia_count(const sim_data *d)
{
    return d->K;
}

size_t sim_cells_max(const sim_data *d)
{
    if (!d->multi || !d->m->hydro.on)
        return 0;
    return d->K * hydro_fil_cells(&d->m->fil, &d->m->hydro, NULL, NULL);
}

size_t sim_cell_forces(sim_data *d, double *c, double *dvec, double *F, size_t *cil)
{
    if (!d->multi || !d->m->hydro.on)
        return 0;
    fil_out tmp = { d->dalpha, NULL, NULL, { 0, 0 }, 0, 0, 0, 1 };
    if (solve_at(d, d->t, d->alpha, &tmp)) /* the forces of exactly this state */
        return 0;
    hydro_cilia_set hs = {
        d->K, d->cbase, (hydro_cilia_method)d->m->cilia_method, d->m->cilia_gmres_tol, d->cz, 0
    };
    return hydro_cilia_cell_forces3(&d->m->fil, &d->m->hydro, &hs, d->cwork, c, dvec, F, cil);
}

/* The balances at the state in view, solved once per state: observers that ask again at the
 * same sample (the analysis, then the force and energy series) get the cached solution. */
void sim_solve_now(sim_data *d, fil_out *out)
{
    size_t nj = d->nj;
    if (!d->now_buf) {
        d->now_buf = malloc(3 * (nj ? nj : 1) * sizeof(double));
        if (!d->now_buf && d->multi) { /* no memory: nothing (out zero) */
            out->F_pin[0] = out->F_pin[1] = out->M_act = out->D = out->P_el = 0.0;
            return;
        }
        if (!d->now_buf) { /* no memory for the cache: solve straight into out */
            double *keep = out->dalpha;
            if (!keep)
                out->dalpha = d->dalpha;
            out->power = 1;
            solve_at(d, d->t, d->alpha, out);
            out->dalpha = keep;
            return;
        }
    }
    fil_out *c = &d->now_out;
    if (!d->now_valid || d->now_gen != d->gen) {
        memset(c, 0, sizeof *c);
        c->dalpha = d->now_buf;
        c->moment = d->now_buf + nj;
        c->lambda = d->now_buf + 2 * nj;
        c->power = 1; /* observers get the dissipation too */
        solve_at(d, d->t, d->alpha, c);
        if (d->multi)
            memcpy(d->now_cil, d->cil_out, 5 * d->K * sizeof(double));
        d->now_gen = d->gen;
        d->now_valid = 1;
    }
    /* several cilia: the one in view */
    size_t o = d->view * d->nj1, n = d->multi ? d->nj1 : nj;
    if (out->dalpha)
        memcpy(out->dalpha, c->dalpha + o, n * sizeof(double));
    if (out->moment)
        memcpy(out->moment, c->moment + o, n * sizeof(double));
    if (out->lambda)
        memcpy(out->lambda, c->lambda + o, n * sizeof(double));
    if (d->multi) {
        const double *r = d->now_cil + 5 * d->view;
        out->F_pin[0] = r[0];
        out->F_pin[1] = r[1];
        out->M_act = r[2];
        out->D = r[3];
        out->P_el = r[4];
        out->power = 1;
        return;
    }
    out->F_pin[0] = c->F_pin[0];
    out->F_pin[1] = c->F_pin[1];
    out->M_act = c->M_act;
    out->D = c->D;
    out->P_el = c->P_el;
    out->power = 1;
}

void sim_get_stats(sim_data *d, sim_stats *out)
{
    /* accumulated counters of finished CVODE instances plus the live one's */
    sim_stats keep = d->acc;
    memset(&d->acc, 0, sizeof d->acc);
    flush_stats(d);
    sim_stats cur = d->acc;
    d->acc = keep;
    *out = keep;
    out->steps += cur.steps;
    out->rhs_evals += cur.rhs_evals;
    out->root_evals += cur.root_evals;
    out->err_test_fails += cur.err_test_fails;
    out->nonlin_fails += cur.nonlin_fails;
    out->jac_evals += cur.jac_evals;
    out->lin_rhs_evals += cur.lin_rhs_evals;
}

const sim_model *sim_data_model(const sim_data *d)
{
    return d->m;
}

const char *sim_data_error(const sim_data *d)
{
    return d->err;
}
