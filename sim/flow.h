/* flow.h: the flow a filament drives (docs/flow.md): the fluid velocity anywhere from the forces
 * the filament (or several filaments) put on the fluid, tracers carried by it, and the pumped
 * flux above a wall.
 *
 * The input of everything here is a set of regularised point forces: positions y [3M] and
 * forces on the fluid f [3M] (3-D, the beat plane is z = 0), "the forces the filaments put on
 * the fluid at time t". Several cilia only add points. flow_fil_forces gives them for one
 * filament at a state: under fluid.model stokeslets the solved cell forces (the consistent
 * flow: the same forces that move the filament); under rft the local drag of each link spread
 * as Stokeslets along it (one-way coupling: the filament never feels that flow).
 *
 * The fluid: viscosity mu, regularisation eps (the blob of hydro.h), and a boundary: none, a
 * no-slip wall (the regularised Blake image system, hydro_kernel) or a flat free surface (a
 * stress-free plane: the mirror image with the normal force component reversed, exact by
 * symmetry: u.n = 0 and no shear on it).
 *
 * A flow_table holds such point sets at equally spaced times over one period (linear
 * interpolation in time between them, periodic), the input of the tracers (CVODE's Adams with
 * fixed-point iteration, or ARKODE's explicit Runge-Kutta; tolerances of their own) and of the
 * time averages.
 *
 * Units: the caller's, consistent (lengths, mu, forces; velocities length per time).
 * Contract: caller-owned buffers unless a function says it allocates (flow_table_alloc,
 * flow_table_free); pure functions otherwise; velocity sums run under OpenMP over field points.
 * Errors: functions returning int give 0, or -1 with a message in err. */
#ifndef CILIUM_FLOW_H
#define CILIUM_FLOW_H

#include "hydro.h"
#include "sim.h"

#include <stddef.h>

typedef enum {
    FLOW_B_NONE = 0,
    FLOW_B_WALL = 1, /* no slip on the plane */
    FLOW_B_FREE = 2, /* a free surface: no normal velocity, no shear stress */
} flow_boundary_kind;

typedef struct {
    double eps, mu;
    flow_boundary_kind kind;
    hydro_wall plane; /* the boundary's plane (point, unit normal into the fluid); kind != NONE */
} flow_fluid;

/* S(x, y) [9] (row-major: velocity i per force j) for the fluid's boundary. */
void flow_kernel(const flow_fluid *fl, const double x[3], const double y[3], double S[9]);

/* Velocities u [3P] at points x [3P] of M forces f [3M] at y [3M]. */
void flow_velocity(const flow_fluid *fl, size_t M, const double *y, const double *f, size_t P,
                   const double *x, double *u);

/* ---- one filament's forces ---- */

/* Points the filament is represented by: cells (hydro_fil_cells; under rft the same rule with
 * eps = fl_eps) times sub points per cell. */
size_t flow_fil_points(const sim_model *m, double fl_eps, int sub);

/* The forces on the fluid of the filament at (theta0, dtheta0, alpha, mode): y, f [3 points]
 * (z = 0). Under rft, eps = fl_eps sets the cell length; under stokeslets the model's own
 * cells. Returns 0, or -1 with err (a Stokeslet solve that failed, no memory). */
int flow_fil_forces(const sim_model *m, double fl_eps, int sub, double theta0, double dtheta0,
                    const double *alpha, const unsigned char *mode, double *y, double *f, char *err,
                    size_t errlen);

/* Cells (centres c, vectors d, total forces F [dim M]: hydro_cilia_cell_forces' shapes with
 * dim 2, z = 0, or hydro_cilia_cell_forces3's with dim 3) spread over sub points each:
 * y, f [3 M sub], each point at its share of the cell, carrying F / sub. */
void flow_cells_spread(size_t M, int sub, size_t dim, const double *c, const double *d,
                       const double *F, double *y, double *f);

/* ---- forces over a period ---- */

typedef struct {
    size_t M;  /* points per sample */
    size_t ns; /* samples: at t0 + k T / ns, k = 0..ns-1; ns = 1: steady */
    double t0, T;
    double *y, *f; /* [ns][3M] each */
} flow_table;

int flow_table_alloc(flow_table *tb, size_t M, size_t ns, double t0, double T);
void flow_table_free(flow_table *tb);

/* The points and forces at time t (periodic, linear between samples) into y, f [3M]. */
void flow_table_at(const flow_table *tb, double t, double *y, double *f);

/* A coarser table: every k-th sample of tb (ns divisible by k); allocates out. */
int flow_table_decimate(const flow_table *tb, size_t k, flow_table *out);

/* The period-averaged velocity at P points x: (1/ns) sum over the samples (the periodic
 * trapezoid of the table), u [3P]. */
void flow_mean_velocity(const flow_fluid *fl, const flow_table *tb, size_t P, const double *x,
                        double *u);

/* ---- tracers ---- */

/* The tracers' integrator: CVODE's Adams with fixed-point iteration (restarted at each of the
 * table's sample times), or ARKODE's explicit Runge-Kutta (Dormand-Prince 5(4), a one-step
 * method that needs no restart there). */
enum { FLOW_TRACER_ADAMS = 0, FLOW_TRACER_ERK = 1 };

typedef struct {
    double rtol, atol;
    long steps, rhs_evals; /* out */
    int method;            /* FLOW_TRACER_ADAMS (0, the default) or FLOW_TRACER_ERK */
} flow_tracer_opts;

/* Carry P tracers from x0 [3P] at t = ts[0] through the times ts [nt] (increasing):
 * dx/dt = u(x, t), u from tb at t. xs [nt][3P] gets the positions (xs[0] = x0). */
int flow_tracers(const flow_fluid *fl, const flow_table *tb, size_t P, const double *x0, size_t nt,
                 const double *ts, double *xs, flow_tracer_opts *opt, char *err, size_t errlen);

/* ---- pumping above a wall ---- */

/* The flux through the half-plane {x : (x - c) . e = 0, (x - p) . n > 0} of the wall (p, n)
 * of fl (kind FLOW_B_WALL), e a unit vector along the wall, c a point, of M forces at y:
 * integrated numerically over the half-plane (tensor Gauss-Legendre after mapping both
 * directions to finite intervals, nq nodes per panel). */
double flow_flux_integrated(const flow_fluid *fl, size_t M, const double *y, const double *f,
                            const double e[3], const double c[3], int nq);

/* The same from Blake's far field: (1 / (pi mu)) sum_k (f_k . e) h_k (exact for a wall). */
double flow_flux_blake(const flow_fluid *fl, size_t M, const double *y, const double *f,
                       const double e[3]);

/* ---- recording a run: an observer (sim_observer) that keeps the last complete period ---- */

/* Several cilia (m->n_cilia >= 1): the table holds every cilium's points, cilium c's at
 * [c Mc, (c + 1) Mc): under stokeslets the coupled solve's cell forces (sim_cell_forces, the
 * consistent flow of all cilia), under rft each cilium's own link drag at its base (one-way, as
 * for one filament). The powers are recorded per cilium too. */
typedef struct {
    const sim_model *m;
    double eps;
    int sub, spp;
    size_t K, Mc;         /* filaments (1 without cilia) and points per filament */
    flow_table cur, last; /* the period in progress; the last complete one (last.ns = 0: none) */
    double *power_cur, *power; /* [spp] input power sum_c M_act_c dtheta0_c at each sample */
    double *cil_cur, *cil;     /* [spp][2K] per cilium: input power M_act dtheta0, dissipation D */
    double *scratch;           /* [9 K cells] sim_cell_forces' cells (3-D) */
    int complete;              /* complete periods recorded */
    int failed;
    char err[200];
} flow_recorder;

/* Record m's run with forces from flow_fil_forces(eps, sub) (several cilia: see above): 0, or
 * -1 (no memory). */
int flow_recorder_init(flow_recorder *r, const sim_model *m, double eps, int sub);
void flow_recorder_free(flow_recorder *r);
/* The observer callbacks (ctx = the recorder). */
void flow_recorder_sample(void *ctx, sim_data *d, int period, int sample, double t);
void flow_recorder_end_period(void *ctx, sim_data *d, int period);

/* ---- the scene's flow settings (flow_scene.c; docs/flow.md) ---- */

enum { FLOW_PLANE_BEAT = 0, FLOW_PLANE_XZ = 1, FLOW_PLANE_YZ = 2 };

typedef struct {
    int field, tracers, pumping, animation; /* the outputs asked for */
    int consistent;       /* 1: stokeslets (the filament's own forces); 0: rft, one-way */
    int boundary_one_way; /* the boundary is flow.boundary (the filament ignores it) */
    flow_fluid fluid;
    int sub; /* points per cell */
    double L;
    /* flow */
    int plane;
    double offset, extent[4];
    int nu, nv, frames;
    /* tracers */
    size_t ntr;
    double *seeds; /* [3 ntr], owned */
    int beats;
    double rtol, atol;
} flow_setup;

struct cJSON;

/* The relations of the flow keys in a scene tree (keys, types and ranges checked before):
 * flow.* only with an output flow, tracers or pumping, tracers.* only with tracers, at most one
 * kind of seeds, counts of numbers, pumping only with a wall, flow.boundary not with
 * fluid.wall. 0, or -1 with the key path and why. */
int flow_scene_check(const struct cJSON *t, const char **path, char *why, size_t whylen);

/* The settings of a valid scene tree with its built model m (defaults filled here): 0, or -1
 * (no memory). fs->field = tracers = pumping = 0 when the scene asks for none. */
int flow_setup_build(const struct cJSON *t, const sim_model *m, flow_setup *fs);
void flow_setup_free(flow_setup *fs);

/* Bytes the flow outputs' CSV files would take at most (17 characters a number), for the
 * run's output budget: flow.csv, flow_mean.csv, tracers.csv, tracers_drift.csv. */
double flow_setup_csv_bytes(const flow_setup *fs, int samples_per_period);
/* The same from a valid scene tree and its model (0 when it asks for none of them). */
double flow_scene_csv_bytes(const struct cJSON *t, const sim_model *m);

#endif
