/* sim.h: the N-link simulator: CVODE (BDF, Newton; linear solver dense, band, or the
 * matrix-free O(N) "elastic" one built on fil_newton_solve) on the free joint angles of the
 * fil_ model, with joint stops as events (root finding, mode switch, re-initialisation on the
 * reduced state) or as a penalty, and a prescribed or measured base angle.
 *
 * The dense and band solvers get the exact Jacobian of the free-joint rates (fil_jacobian; with
 * Stokeslet drag the frozen-resistance Newton matrix of hydro_fil_newton, per filament for
 * several cilia) unless SIM_DISABLE_ANALYTIC_JACOBIAN asks for CVODE's difference quotients.
 *
 * The switchboard of skips: sim_model.disable (and beam_params.disable, beam.h) is a mask of
 * SIM_DISABLE_* bits; each bit turns one shortcut off so that the full path runs, and the answer
 * stays what the shortcut promises (scene key solver.disable, by the names of sim_disable_names;
 * summary.json's run.disable echoes them; 0, the default, takes every shortcut):
 * - SIM_DISABLE_UNIFORM_PATH: a tanh law with E_L = E_R is not reduced to m = E kappa (links:
 *   fil.linear cleared in the run's copy; beam: beam_model_new keeps the tanh law). Same answer
 *   to the solver tolerance (the tanh law is evaluated, not the product).
 * - SIM_DISABLE_LIMIT_SKIP (links): a filament without stops still runs the joint-event machinery
 *   (two root functions per free joint against stops at -inf, +inf): bit-identical answer, root
 *   evaluations counted.
 * - SIM_DISABLE_FORCE_SKIP (links): sim_analysis solves the balances for the pinning force at
 *   every sample even when no output needs it (no_force): bit-identical state.
 * - SIM_DISABLE_PERIODIC_STOP: run.until_periodic still measures the period-to-period difference
 *   but never stops early: all run.periods run; the answer agrees to run.periodic_tol.
 * - SIM_DISABLE_ANALYTIC_JACOBIAN: CVODE's difference-quotient Jacobian instead of the analytic
 *   one (links: dense and band solvers; Stokeslet drag: instead of hydro_fil_newton's frozen
 *   resistance; beam: its band Jacobian). Solver tolerance.
 * - SIM_DISABLE_COMPILED_KERNELS: SUNDIALS' own vector operations and dense/band LU instead of
 *   the compiled ones of sim_kernels.h (LAPACK). Round-off (solver tolerance).
 *
 * sim_model: everything a scene says (geometry, law, limits, drag, drive, solver and run
 * options); built by scene_build (or by hand: sim_model_init then fill), then constant.
 * sim_data: everything that changes (state, joint modes, workspace, CVODE memory, counters);
 * one sim_data per run, sim_data_new/sim_data_free; not shared between threads.
 *
 * Time stepping has a two-step seam for lockstep driving: sim_step1(d, t_next, meas) fixes
 * the base angle over (t, t_next] (the drive profile, or a cubic Hermite segment to a measured
 * angle and rate at t_next), sim_step2(d, t_next) integrates to t_next, switching modes at
 * every joint event on the way; call sim_reset() first. sim_run() (sim_run.c) is the plain
 * driver over periods; sim_analysis (sim_analysis.c) the observer of the metrics.
 *
 * Units: the scene's (dimensionless: C_N = 1, period 2 pi; SI: m, s, Pa s, N m). Angles rad.
 * Errors: functions return SIM_OK or a sim_status; sim_data_error() gives the message (with
 * CVODE's reason and the time reached). */
#ifndef CILIUM_SIM_H
#define CILIUM_SIM_H

#include "fil.h"
#include "profile.h"
#include "hydro.h"

#include <stddef.h>

typedef enum {
    SIM_OK = 0,
    SIM_ERR_SOLVER = 1, /* CVODE failed (message says why, and the time reached) */
    SIM_ERR_ZENO = 2,   /* joint events accumulate at one instant */
    SIM_ERR_NOMEM = 3,
    SIM_STOPPED = 4, /* a stop request (sim_set_stop) ended it: not an error; the state in view
                      * is the last output time reached, every output before it whole */
} sim_status;

/* The skips' switchboard (see the top of this header): bits of sim_model.disable and
 * beam_params.disable. */
enum {
    SIM_DISABLE_UNIFORM_PATH = 1u << 0,
    SIM_DISABLE_LIMIT_SKIP = 1u << 1,
    SIM_DISABLE_FORCE_SKIP = 1u << 2,
    SIM_DISABLE_PERIODIC_STOP = 1u << 3,
    SIM_DISABLE_ANALYTIC_JACOBIAN = 1u << 4,
    SIM_DISABLE_COMPILED_KERNELS = 1u << 5,
};
#define SIM_DISABLE_COUNT 6
/* The bits' names, bit i = 1 << i (NULL-terminated): "uniform_path", "limit_skip",
 * "force_skip", "periodic_stop", "analytic_jacobian", "compiled_kernels"; the beam's subset
 * (the bits it has a shortcut for) in sim_disable_beam_names. */
extern const char *const sim_disable_names[SIM_DISABLE_COUNT + 1];
extern const char *const sim_disable_beam_names[];
/* The bit of a name (0 when unknown). */
unsigned sim_disable_bit(const char *name);

#define SIM_LINSOL_AUTO_N 32
/* Steps between Jacobian updates by default (CVODE's own is 51; an exact Jacobian is cheap
 * enough that a fresher one saves more Newton iterations and steps than it costs). */
#define SIM_JAC_EVERY 20

typedef enum {
    SIM_LINSOL_DENSE = 0,
    SIM_LINSOL_BAND = 1,    /* band approximation of the (dense) Jacobian, half-width bandwidth */
    SIM_LINSOL_ELASTIC = 2, /* matrix-free O(N): Newton matrix from the elastic part of the
                             * Jacobian, solved by the recursion (fil_newton_solve) */
    SIM_LINSOL_AUTO = 3,    /* dense below SIM_LINSOL_AUTO_N free joints, elastic from there
                             * (the crossover measured by `cilium bench links`) */
} sim_linsol;

/* The base angle theta0(t): any common/profile kind (kind 0, PROFILE_SINE, by default).
 * - PROFILE_SINE: centre + A w(t) sin(2 pi t / T + phase), w the smootherstep ramp over
 *   ramp_periods periods (0: none), as common/profile's PROFILE_SINE.
 * - PROFILE_SWEEP: back and forth between sweep.from and sweep.to at sweep.speed with blended
 *   turns (the paper's rig: 180 degrees at 5 degrees per second), forever.
 * - PROFILE_SAMPLED: cubic Hermite through the model's samples (sim_model_set_samples), held at
 *   the last one after it.
 * period is the run's period for every kind: the sine's T, a sweep's back and forth (two half
 * sweeps), the samples' span; run.periods, samples and period metrics count in it. Unclamped. */
typedef struct {
    profile_kind kind;
    double amplitude;        /* rad (sine) */
    double period;           /* time unit (every kind: see above) */
    double phase;            /* rad (sine) */
    double centre;           /* rad (sine) */
    double ramp_periods;     /* >= 0 (sine) */
    profile_sweep sweep;     /* PROFILE_SWEEP: from, to (rad), speed (rad per time unit), blend */
    profile_sampled sampled; /* PROFILE_SAMPLED: t, angle [n], owned by the model (rate NULL) */
} sim_drive;

/* One of several cilia (docs/hydro.md section 7): filaments of the same geometry, law and
 * limits, each at its own base, turned by its own angle, driven by the model's drive with its
 * own phase (and, for a sine, its own amplitude and centre). */
typedef struct {
    double base[3];   /* base position (x, y) in the beat plane and z, the offset of its own
                       * parallel plane (Stokeslets; 0 the beat plane) */
    double angle;     /* rad: added to the base angle (how the cilium is mounted) */
    double phase;     /* rad: added to a sine drive's phase (0 for the other drives) */
    double amplitude; /* rad: a sine drive's amplitude (NAN: the model's) */
    double centre;    /* rad: a sine drive's centre (NAN: the model's) */
} sim_cilium;

typedef struct {
    fil_model fil;     /* the filament; fil.h, fil.c_n, fil.c_t point at the arrays below */
    hydro_fluid hydro; /* regularised-Stokeslet drag when hydro.on (else RFT: c_n, c_t) */
    double *h;         /* [N] link lengths, owned (sim_model_init) */
    double *c_n, *c_t; /* [N] drag coefficients, owned */
    sim_drive drive;
    double *drive_samples; /* [2 n] a sampled drive's t then angle, owned (or NULL) */
    /* solver */
    double rtol, atol;
    sim_linsol linsol;
    int bandwidth;    /* band solver half-bandwidth (mu = ml) */
    long max_steps;   /* CVODE mxstep per output interval */
    double hmax;      /* maximum step (0: none) */
    double event_tol; /* rad: a free joint may pass a stop by this much before the event */
    unsigned disable; /* SIM_DISABLE_* bits: the shortcuts not taken (0: all taken) */
    int jac_every;    /* dense, band: the most steps between Jacobian updates (CVODE's msbj;
                       * 0: SIM_JAC_EVERY) */
    /* run */
    double periods;         /* periods to run (> 0) */
    int samples_per_period; /* output times per period (>= 1) */
    int until_periodic;     /* stop early once two successive periods agree */
    double periodic_tol;    /* ... to this relative tolerance on the joint angles */
    /* several cilia (sim_model_set_cilia): n_cilia = 0 is the one filament at the origin; K >= 1
     * filaments share the fluid (Stokeslets: coupled, hydro_cilia.h; RFT: independent), the
     * state holds K (N-1) joints (filament c's at c (N-1)) */
    size_t n_cilia;
    sim_cilium *cilia;      /* [n_cilia], owned */
    int cilia_method;       /* hydro_cilia_method of the coupled solve (HYDRO_CILIA_AUTO) */
    double cilia_gmres_tol; /* its GMRES tolerance (0: the default) */
} sim_model;

typedef struct sim_data sim_data;

/* Counters of one run. */
typedef struct {
    long steps, rhs_evals, jac_evals, root_evals, lin_rhs_evals, err_test_fails, nonlin_fails;
    long events, reinits;
} sim_stats;

/* Allocate the model's arrays for n_links links and set the defaults (everything but the
 * geometry, law and drag coefficients, which the caller fills). Returns 0 or -1 (no memory). */
int sim_model_init(sim_model *m, size_t n_links);
void sim_model_free(sim_model *m);

/* Make the drive a sampled one through t[n], angle[n] (copied; t strictly increasing, n >= 2),
 * its period the samples' span t[n-1] - t[0]. Returns 0 or -1 (no memory). */
int sim_model_set_samples(sim_model *m, const double *t, const double *angle, size_t n);

/* Make the model K cilia (copied; K = 0: back to one filament). Returns 0 or -1 (no memory). */
int sim_model_set_cilia(sim_model *m, const sim_cilium *c, size_t K);

/* One allocation sized from the model, holding its own copy of it (arrays included: the
 * caller may change or free m afterwards); the state is straight (alpha = 0) at t = 0.
 * sim_data_model() returns that copy. */
sim_data *sim_data_new(const sim_model *m);
void sim_data_free(sim_data *d);

/* Start (or restart) at time t0 with joint angles alpha [N-1] (NULL: straight). Modes of
 * joints at a stop are resolved from the balances. */
sim_status sim_reset(sim_data *d, double t0, const double *alpha);

/* Base angle over (t, t_next]: meas == NULL uses the drive; else meas[0], meas[1] are the
 * measured angle and rate at t_next, joined to the current base by a cubic Hermite segment. */
void sim_step1(sim_data *d, double t_next, const double *meas);

/* Integrate to t_next (events handled on the way). */
sim_status sim_step2(sim_data *d, double t_next);

/* Integrate to t_next like sim_step2, calling f(ctx, d, k) at each output time ts[k] (nts of
 * them, increasing, in (sim_time(d), t_next]) with the state at ts[k] in view (sim_time,
 * sim_alpha, sim_base, sim_solve_now): taken from CVODE's dense output of the step that covers
 * it (CVodeGetDky), not by stopping there, so the outputs cost no steps and no root checks;
 * events are located and switched on the way as in sim_step2 (an output at an event time sees
 * the state before the switch). f may not step d. With a measured base (sim_step1 with meas)
 * it falls back to sim_step2 at each output time. */
typedef void (*sim_sample_fn)(void *ctx, sim_data *d, size_t k);
sim_status sim_step2_samples(sim_data *d, double t_next, const double *ts, size_t nts,
                             sim_sample_fn f, void *ctx);
/* Called after every joint event inside sim_step2 (modes switched, CVODE restarted; sim_time
 * is the event time), e.g. to split a quadrature at the event. NULL: none (the default). */
void sim_set_event_hook(sim_data *d, void (*hook)(void *ctx, sim_data *d), void *ctx);

/* A stop request: stop(ctx) is asked after every integrator step and every output time of
 * sim_step2 and sim_step2_samples (so sim_run's too); nonzero ends the call
 * with SIM_STOPPED, the state in view left at the last output time (or step end) reached. It
 * must be cheap and may be called often (e.g. read a flag a signal handler sets). NULL: none. */
void sim_set_stop(sim_data *d, int (*stop)(void *ctx), void *ctx);

/* Drive angle and rate at time t (the profile; no measurement). */
void sim_drive_eval(const sim_drive *dr, double t, double *theta, double *dtheta);

/* The current state: time, base angle and rate, joint angles [N-1] and modes [N-1]. */
double sim_time(const sim_data *d);
void sim_base(const sim_data *d, double *theta0, double *dtheta0);
const double *sim_alpha(const sim_data *d);
const unsigned char *sim_modes(const sim_data *d);

/* Solve the balances at the current state (observers): fills out (arrays [N-1] or NULL), with
 * the dissipation. Solved once per state: a second call at the same state copies the first. */
void sim_solve_now(sim_data *d, fil_out *out);

/* Several cilia: the filament the accessors above (sim_alpha, sim_modes, sim_base,
 * sim_solve_now) report, 0 .. sim_cilia_count - 1 (0 by default; sim_reset keeps it). The
 * positions of sim_base's filament are fil_positions' plus its base (m->cilia[c].base). The
 * stepping functions always advance every filament. */
void sim_view(sim_data *d, size_t c);
size_t sim_view_of(const sim_data *d);
size_t sim_cilia_count(const sim_data *d); /* 1 for the one-filament model */

/* The cells and forces on the fluid at the state in view, every filament's (Stokeslet cilia
 * only, n_cilia >= 1), in 3-D: as hydro_cilia_cell_forces3 (centres in each filament's plane
 * z_c, vectors, forces with the components that hold cilia out of the plane in theirs [3 M], the
 * cilium of each cell [M]; any NULL); returns M, or 0 (RFT, one filament, or the solve failed).
 * M is at most sim_cells_max(d). With the model's hydro (eps, mu, wall) the flow follows. */
size_t sim_cell_forces(sim_data *d, double *c, double *dvec, double *F, size_t *cil);
size_t sim_cells_max(const sim_data *d);

void sim_get_stats(sim_data *d, sim_stats *out);
const sim_model *sim_data_model(const sim_data *d);
const char *sim_data_error(const sim_data *d);

/* ---- the plain driver (sim_run.c) ---- */

/* Called at every output time t = (period spp + sample) T / spp, from t = 0 to the end; the
 * last call (t = periods T) has sample 0 of the period after the last one run. end_period runs
 * after the last sample of each complete period. Either may be NULL. */
typedef struct {
    void (*sample)(void *ctx, sim_data *d, int period, int sample, double t);
    void (*end_period)(void *ctx, sim_data *d, int period);
    void *ctx;
} sim_observer;

typedef struct {
    sim_status status;    /* SIM_STOPPED: the stop request (sim_set_stop) ended it */
    int periods_run;      /* complete periods */
    int stopped_periodic; /* run.until_periodic stopped it */
    double periodic_diff; /* last relative difference between two successive periods */
    double t_end;         /* time reached */
    double wall_s;        /* wall-clock time of the integration */
} sim_run_info;

/* Run the model from straight at t = 0 for m->periods periods (or until periodic). A stop
 * request (sim_set_stop on d) ends it with SIM_STOPPED after the last whole output time: no
 * final sample then, t_end the time reached; everything the run allocated is freed. */
sim_status sim_run(sim_data *d, const sim_observer *obs, sim_run_info *info);

/* The same from joint angles alpha0 [N-1] (NULL: straight) at t0: output times t0 + (period
 * spp + sample) T / spp (e.g. one period from a periodic orbit). sim_run is sim_run_from(d, 0,
 * NULL, ...). */
sim_status sim_run_from(sim_data *d, double t0, const double *alpha0, const sim_observer *obs,
                        sim_run_info *info);

/* ---- per-period analysis (sim_analysis.c): an observer for the metrics ---- */

/* Accumulates, over each period, max_t |kappa_i| per joint, the mean of |F_pin| (periodic
 * trapezoid over the samples), the tip's mean position and its largest distance from it; keeps
 * the last complete period's values. Arrays [nj] owned (sim_analysis_init / _free). */
typedef struct {
    size_t nj;
    int spp;
    double *kmax_cur, *kmax;     /* [nj] max |kappa| over the current / last complete period */
    double *tipx_cur, *tipy_cur; /* [spp] tip positions in the current period */
    double fsum_cur, fx_cur, fy_cur;
    double pin_force_mean; /* last complete period: time average of |F_pin| */
    double pump_force[2];  /* last complete period: time average of F_pin, the force on the
                            * fluid (the filament is force-free): the net pumping */
    double tip_amplitude;  /* last complete period: max_t |x_tip - mean_t x_tip| */
    int complete;          /* complete periods seen */
    int no_force;          /* set by the caller: skip the per-sample solve for the force
                            * (pin_force_mean and pump_force then stay 0) unless the model's
                            * disable has SIM_DISABLE_FORCE_SKIP */
    double *xbuf, *ybuf;   /* [N+1] scratch */
} sim_analysis;

int sim_analysis_init(sim_analysis *a, const sim_model *m);
void sim_analysis_free(sim_analysis *a);
/* The observer callbacks (ctx = the sim_analysis). */
void sim_analysis_sample(void *ctx, sim_data *d, int period, int sample, double t);
void sim_analysis_end_period(void *ctx, sim_data *d, int period);

/* Period averages as integrals (sim_analysis.c): over [t0, t0 + T] from joint angles alpha0
 * [N-1] at t0, the period cut into `intervals` equal parts and, inside them, at every joint event
 * (found in a first pass through sim_set_event_hook, then the interval is integrated again piece
 * by piece from its start); every smooth piece gets 4-point Gauss-Legendre, so the jumps of the
 * forces at hinge lock and unlock cost no accuracy. Its own sim_data; the model is read-only. */
typedef struct {
    double pin_force_mean;   /* (1/T) int |F_pin| dt: the paper's Fbar */
    double pump_force[2];    /* (1/T) int F_pin dt: the mean force on the fluid */
    double torque_mean;      /* (1/T) int M_act dt */
    double torque_abs_mean;  /* (1/T) int |M_act| dt (not in the refinement test) */
    double power_mean;       /* (1/T) int M_act dtheta0 dt: the mean input power */
    double dissipation_mean; /* (1/T) int D dt */
    double elastic_mean;     /* (1/T) int P_el dt: 0 on a periodic orbit */
    long events;             /* joint events inside the period */
    int pieces;              /* smooth pieces integrated */
    int intervals;           /* equal intervals of the result */
    double refine_diff;      /* relative difference to the result with half the intervals (tol
                              * > 0), else 0 */
} sim_period_means;

/* tol > 0: the intervals are doubled until two successive results agree to tol relative (each
 * mean against its own scale: Fbar, mean |M_act|, dissipation); the tanh laws' transitions at
 * eps = 0.1 need several hundred intervals. tol <= 0: `intervals` as given. 0, or -1 with a
 * message in err (integration failure, no memory, intervals < 1, no agreement after 2^8
 * doublings). */
int sim_period_means_compute(const sim_model *m, double t0, const double *alpha0, int intervals,
                             double tol, sim_period_means *out, char *err, size_t errlen);

/* K = integral r(s) ds, r = kmax / kmax_sym per joint at s_i = x_{i+1} arclength (trapezoid
 * over the joints, r extended flat to s = 0 and s = L), K_max = max r, s_max its arclength
 * over the total length. Returns 0, or -1 if there is no joint or a symmetric maximum is 0. */
int sim_analysis_K(const sim_model *m, const double *kmax, const double *kmax_sym, double *K,
                   double *K_max, double *s_max);

/* ---- the symmetric reference (sim_reference.c): the analysis stage of K ---- */

/* The symmetric counterpart of a model: a tanh law with E_L = E_R (at the same E_R), or a
 * limited joint with E > 0 (the exact locking limit) with the same E and no stops; everything
 * else the same. ref shares m's arrays (sim_data_new copies them). Returns 0, or -1 when the
 * model has none (a uniform law without stops). */
int sim_reference_model(const sim_model *m, sim_model *ref);

typedef enum {
    SIM_REF_OK = 0,
    SIM_REF_NONE = 1,   /* the model has no symmetric counterpart: no K */
    SIM_REF_NO_K = 2,   /* the reference ran, but K is undefined (a joint never bends) */
    SIM_REF_FAILED = 3, /* the reference run failed (error says why) */
} sim_reference_status;

typedef struct {
    sim_reference_status status;
    double K, K_max, s_max;    /* sim_analysis_K of the main run's kmax against the reference's */
    double pin_force_mean_sym; /* the reference's time-averaged |F_pin| */
    double pin_force_ratio;    /* main / reference */
    sim_run_info info;         /* the reference run's */
    char error[320];           /* why, when status != SIM_REF_OK */
} sim_reference;

/* Run the reference of m (same periods, samples and stopping rule) and compare it with the
 * main run's analysis (its last complete period). Returns out->status. */
int sim_reference_run(const sim_model *m, const sim_analysis *main_run, sim_reference *out);

/* The same, starting the reference where start says (e.g. on its own periodic orbit):
 * start(ctx, ref, &t0, &alpha0) returns 0 with the start time and joint angles [N-1] (alpha0
 * NULL: straight; it must stay valid until end(ctx) is called after the run), and may change
 * the reference model's run settings (periods, until_periodic) before it runs; or -1 with
 * the message in why. start NULL: sim_reference_run. */
typedef int (*sim_reference_start)(void *ctx, sim_model *ref, double *t0, const double **alpha0,
                                   char *why, size_t whylen);
int sim_reference_run_from(const sim_model *m, const sim_analysis *main_run,
                           sim_reference_start start, void (*end)(void *ctx), void *ctx,
                           sim_reference *out);

#endif
