/* sim.c: the N-link simulator's core (see sim.h): state and modes, right-hand side, CVODE set-up
 * for the reduced state (free joints only), joint-stop events and mode resolution. */
#include "sim.h"

#include "profile.h"
#include "scene_schema.h"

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
    /* roots */
    int n_roots;
    int *rootsfound, *rootdir; /* [2 nj] */
    size_t *root_joint;        /* [2 nj] */
    int *root_kind;            /* [2 nj] */
    /* CVODE */
    SUNContext ctx;
    void *cv;
    N_Vector y;
    SUNMatrix A;
    SUNLinearSolver LS;
    sunindextype cv_n;
    sim_stats acc;
    double zeno_t;
    long zeno_count;
    char err[320];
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
    m->h = m->c_n = m->c_t = NULL;
}

void sim_drive_eval(const sim_drive *dr, double t, double *theta, double *dtheta)
{
    /* the team's basal profile (common/profile): the sine with smootherstep ramp, unclamped */
    profile_params p = profile_sine_default(dr->amplitude, dr->period);
    p.sine.phase = dr->phase;
    p.sine.centre = dr->centre;
    p.sine.ramp_periods = dr->ramp_periods;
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
    return d->m->fil.limits == FIL_LIMITS_EVENTS;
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

static void solve_at(sim_data *d, double t, const double *alpha, fil_out *out)
{
    double th, dth;
    base_at(d, t, &th, &dth);
    fil_solve(&d->m->fil, th, dth, alpha, events_on(d) ? d->mode : NULL, d->work, out);
}

static int rhs(sunrealtype t, N_Vector y, N_Vector ydot, void *ud)
{
    sim_data *d = ud;
    double *a = scatter(d, y), *yd = N_VGetArrayPointer(ydot);
    fil_out out = { d->dalpha, NULL, NULL, { 0, 0 }, 0, 0, 0, 0 };
    solve_at(d, t, a, &out);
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
        solve_at(d, t, a, &out);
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
    d->ls_ready = 0; /* new modes, new state: the elastic solver sets up again */
    if (d->cv && n == d->cv_n) {
        flush_stats(d);
        for (size_t k = 0; k < d->n_free; k++)
            NV_Ith_S(d->y, k) = d->alpha[d->free_idx[k]];
        if (d->n_free == 0)
            NV_Ith_S(d->y, 0) = 0.0;
        flag = CVodeReInit(d->cv, d->t, d->y);
    } else {
        cv_destroy(d);
        d->y = N_VNew_Serial(n, d->ctx);
        if (!d->y)
            return SIM_ERR_NOMEM;
        for (size_t k = 0; k < d->n_free; k++)
            NV_Ith_S(d->y, k) = d->alpha[d->free_idx[k]];
        if (d->n_free == 0)
            NV_Ith_S(d->y, 0) = 0.0;
        d->cv = CVodeCreate(CV_BDF, d->ctx);
        if (!d->cv)
            return SIM_ERR_NOMEM;
        CVodeSetErrHandlerFn(d->cv, err_handler, d);
        flag |= CVodeInit(d->cv, rhs, d->t, d->y);
        flag |= CVodeSStolerances(d->cv, m->rtol, m->atol);
        flag |= CVodeSetUserData(d->cv, d);
        sim_linsol ls = m->linsol;
        if (ls == SIM_LINSOL_AUTO)
            ls = n < SIM_LINSOL_AUTO_N ? SIM_LINSOL_DENSE : SIM_LINSOL_ELASTIC;
        if (ls == SIM_LINSOL_ELASTIC) {
            d->A = NULL;
            d->LS = ls_new(d);
        } else if (ls == SIM_LINSOL_BAND && m->bandwidth < n - 1) {
            sunindextype bw = m->bandwidth;
            d->A = SUNBandMatrix(n, bw, bw, d->ctx);
            d->LS = d->A ? SUNLinSol_Band(d->y, d->A, d->ctx) : NULL;
        } else {
            d->A = SUNDenseMatrix(n, n, d->ctx);
            d->LS = d->A ? SUNLinSol_Dense(d->y, d->A, d->ctx) : NULL;
        }
        if (!d->LS)
            return SIM_ERR_NOMEM;
        flag |= CVodeSetLinearSolver(d->cv, d->LS, d->A);
        flag |= CVodeSetMaxNumSteps(d->cv, m->max_steps);
        if (m->hmax > 0.0)
            flag |= CVodeSetMaxStep(d->cv, m->hmax);
        flag |= CVodeSetNoInactiveRootWarn(d->cv);
        d->cv_n = n;
    }
    if (flag == 0)
        flag = CVodeRootInit(d->cv, d->n_roots, d->n_roots ? groot : NULL);
    if (flag == 0 && d->n_roots) {
        for (int r = 0; r < d->n_roots; r++)
            d->rootdir[r] = -1;
        flag = CVodeSetRootDirection(d->cv, d->rootdir);
    }
    d->acc.reinits++;
    if (flag != 0) {
        snprintf(d->err, sizeof d->err, "CVODE set-up failed at t = %.17g", d->t);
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

sim_data *sim_data_new(const sim_model *m)
{
    size_t N = m->fil.n_links, nj = N ? N - 1 : 0, nr = 2 * nj + 1;
    size_t nd = 7 * nj + fil_work_size(N) + fil_newton_work_size(N) + 1 + 3 * N;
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
    double *own_h = dp + nd - 3 * N;
    memcpy(own_h, m->fil.h, N * sizeof(double));
    memcpy(own_h + N, m->fil.c_n, N * sizeof(double));
    memcpy(own_h + 2 * N, m->fil.c_t, N * sizeof(double));
    d->own.h = own_h;
    d->own.c_n = own_h + N;
    d->own.c_t = own_h + 2 * N;
    d->own.fil.h = d->own.h;
    d->own.fil.c_n = d->own.c_n;
    d->own.fil.c_t = d->own.c_t;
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
    if (SUNContext_Create(NULL, &d->ctx) != 0) {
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
    free(d);
}

sim_status sim_reset(sim_data *d, double t0, const double *alpha)
{
    const fil_model *fm = &d->m->fil;
    cv_destroy(d);
    memset(&d->acc, 0, sizeof d->acc);
    d->err[0] = 0;
    d->t = t0;
    d->measured = 0;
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

sim_status sim_step2(sim_data *d, double t_next)
{
    while (d->t < t_next) {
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
            continue;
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
    }
    return SIM_OK;
}

double sim_time(const sim_data *d)
{
    return d->t;
}

void sim_base(const sim_data *d, double *theta0, double *dtheta0)
{
    base_at(d, d->t, theta0, dtheta0);
}

const double *sim_alpha(const sim_data *d)
{
    return d->alpha;
}

const unsigned char *sim_modes(const sim_data *d)
{
    return d->mode;
}

void sim_solve_now(sim_data *d, fil_out *out)
{
    double *keep = out->dalpha;
    if (!keep)
        out->dalpha = d->dalpha;
    out->power = 1; /* observers get the dissipation too */
    solve_at(d, d->t, d->alpha, out);
    out->dalpha = keep ? keep : NULL;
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
