/* test_hydro_fil: the N-link filament in regularised-Stokeslet drag (hydro_fil_solve through the
 * simulator). Checks: the resistance is symmetric positive definite (LAPACK's eigenvalues), with
 * and without a wall; a single link turning about its end tends to RFT's C_N l^3 / 3 as l/a
 * grows; the dissipation D >= 0 and the power balance M_act dtheta0 = D + sum m_i dalpha_i to
 * 1e-9 at every sample over a period (a tanh-secant filament beside a wall, the rig with its
 * locking hinges as events); self-convergence of the tip path and the pin force with the cells'
 * quadrature (second order); a filament swung into the wall stops with a message naming the link
 * and the time, with finite state; far walls change nothing. */
#include "hydrotest.h"
#include "links/simtest.h"
#include "test.h"

#include <lapacke.h>
#include <stdio.h>
#include <string.h>

static void test_spd(void)
{
    sim_model m;
    simtest_model(&m, 6, 1.0);
    ht_stokes(&m, 0.01, 1.0);
    const double p[3] = { 0.0, -0.05, 0.0 }, nrm[3] = { 0.0, 1.0, 0.0 };
    unsigned seed = 3;
    double worst_sym = 0.0, min_ev = 1e300;
    for (int wall = 0; wall < 2; wall++) {
        if (wall)
            hydro_wall_plane(&m.hydro.wall, p, nrm);
        double *work = malloc(hydro_fil_work_size(&m.fil, &m.hydro) * sizeof(double));
        for (int k = 0; k < 8; k++) {
            double alpha[5], R[36], ev[6];
            for (int i = 0; i < 5; i++) {
                seed = seed * 1664525u + 1013904223u;
                alpha[i] = 0.6 * ((double)(seed >> 8) / 8388608.0 - 1.0);
            }
            hydro_fil_info hi;
            CHECK(hydro_fil_resistance(&m.fil, &m.hydro, 1.2, alpha, work, R, &hi) == HYDRO_OK);
            for (int i = 0; i < 6; i++)
                for (int j = 0; j < 6; j++)
                    worst_sym = fmax(worst_sym, fabs(R[i + 6 * j] - R[j + 6 * i]) / fabs(R[0]));
            CHECK(LAPACKE_dsyev(LAPACK_COL_MAJOR, 'N', 'L', 6, R, 6, ev) == 0);
            min_ev = fmin(min_ev, ev[0] / ev[5]);
        }
        free(work);
    }
    printf("resistance: max asymmetry %.2g, min eigenvalue / max %.3g\n", worst_sym, min_ev);

    /* the auto quadrature (midpoint for far pairs) against q = 16 everywhere */
    double R[2][36], alpha[5] = { 0.3, -0.2, 0.4, 0.1, -0.5 };
    for (int u = 0; u < 2; u++) {
        m.hydro.quadrature = u ? 16 : 0;
        double *work = malloc(hydro_fil_work_size(&m.fil, &m.hydro) * sizeof(double));
        hydro_fil_info hi;
        CHECK(hydro_fil_resistance(&m.fil, &m.hydro, 1.2, alpha, work, R[u], &hi) == HYDRO_OK);
        free(work);
    }
    m.hydro.quadrature = 0;
    double dq = 0.0;
    for (int i = 0; i < 36; i++)
        dq = fmax(dq, fabs(R[1][i] - R[0][i]) / fabs(R[1][0]));
    printf("auto quadrature vs q = 16: max relative difference of R %.2g\n", dq);
    CHECK(dq < 2e-3);
    CHECK(worst_sym <= 1e-13);
    CHECK(min_ev > 0.0);
    sim_model_free(&m);
}

/* Cells much shorter than eps (8 per eps): the Cholesky factor of the ill-conditioned mobility
 * fails in round-off and the pseudo-inverse takes over; the resistance stays SPD, close to the
 * uniform-quadrature one (whose factor succeeds), and the power balance holds. */
static void test_fine_cells(void)
{
    sim_model m;
    simtest_rig(&m, FIL_LIMITS_NONE, 0.0);
    ht_stokes(&m, 0.002, 1.4);
    m.hydro.resolution = 64;
    double R[2][16], alpha[3] = { -0.5, -0.8, -0.3 }, ev[4];
    for (int u = 0; u < 2; u++) {
        m.hydro.quadrature = u ? 4 : 0;
        double *work = malloc(hydro_fil_work_size(&m.fil, &m.hydro) * sizeof(double));
        hydro_fil_info hi;
        CHECK(hydro_fil_resistance(&m.fil, &m.hydro, 0.7, alpha, work, R[u], &hi) == HYDRO_OK);
        if (!u) {
            double da[3], mom[3];
            fil_out o = { da, mom, NULL, { 0, 0 }, 0, 0, 0, 1 };
            CHECK(hydro_fil_solve(&m.fil, &m.hydro, 0.7, 0.3, alpha, NULL, work, &o, &hi) ==
                  HYDRO_OK);
            CHECK(o.D > 0.0);
            CHECK_NEAR(o.M_act * 0.3, o.D + o.P_el, 1e-12 * o.D);
        }
        free(work);
    }
    double d = 0.0;
    for (int i = 0; i < 16; i++)
        d = fmax(d, fabs(R[1][i] - R[0][i]) / fabs(R[1][0]));
    double Rc[16];
    memcpy(Rc, R[0], sizeof Rc);
    CHECK(LAPACKE_dsyev(LAPACK_COL_MAJOR, 'N', 'L', 4, Rc, 4, ev) == 0);
    printf("8 cells per eps: pseudo-inverse path vs q = 4 factor: max relative difference %.2g, "
           "eigenvalues of R from %.3g\n",
           d, ev[0]);
    CHECK(d < 0.03);
    CHECK(ev[0] > 0.0);
    sim_model_free(&m);
}

/* One link of length 1 turning about its end: R_00 against RFT's C_N l^3 / 3. */
static void test_single_link(void)
{
    double prev = 1e300;
    for (int e = 2; e <= 4; e++) {
        double ar = pow(10.0, 0.5 * e), a = 1.0 / ar;
        sim_model m;
        simtest_model(&m, 1, 1.0);
        ht_stokes(&m, a, 1.0);
        double *work = malloc(hydro_fil_work_size(&m.fil, &m.hydro) * sizeof(double)), R[1];
        hydro_fil_info hi;
        CHECK(hydro_fil_resistance(&m.fil, &m.hydro, 0.3, NULL, work, R, &hi) == HYDRO_OK);
        double CN = 4.0 * SIMTEST_PI / (log(2.0 * ar) + 0.5), rel = R[0] / (CN / 3.0) - 1.0;
        printf("single link l/a = %g: R / (C_N l^3/3) - 1 = %+.4f (x ln(2l/a) = %.3f)\n", ar, rel,
               rel * log(2.0 * ar));
        CHECK(fabs(rel) < prev);
        CHECK(fabs(rel) < 0.5);
        prev = fabs(rel);
        free(work);
        sim_model_free(&m);
    }
}

typedef struct {
    double worst_bal, min_D, scale;
    int samples, bad;
    double tipx[512], tipy[512], fpin;
} obs_ctx;

static void on_sample(void *ctx, sim_data *d, int period, int sample, double t)
{
    obs_ctx *o = ctx;
    (void)t;
    const sim_model *m = sim_data_model(d);
    size_t nj = m->fil.n_links - 1;
    double da[64], mom[64], th, dth;
    fil_out out = { da, mom, NULL, { 0, 0 }, 0, 0, 0, 1 };
    sim_solve_now(d, &out);
    sim_base(d, &th, &dth);
    double bal = out.M_act * dth - out.D - out.P_el;
    double sc = fabs(out.M_act * dth) + out.D + 1e-300;
    if (!isfinite(bal) || !isfinite(out.D))
        o->bad++;
    o->worst_bal = fmax(o->worst_bal, fabs(bal) / sc);
    o->min_D = fmin(o->min_D, out.D / sc);
    o->samples++;
    (void)nj;
    if (period == 0 && sample < 512) {
        simtest_tip(d, &o->tipx[sample], &o->tipy[sample]);
        o->fpin += hypot(out.F_pin[0], out.F_pin[1]);
    }
}

static int run_one(sim_model *m, obs_ctx *o)
{
    memset(o, 0, sizeof *o);
    o->min_D = 1e300;
    sim_data *d = sim_data_new(m);
    sim_observer ob = { on_sample, NULL, o };
    sim_run_info info;
    sim_status st = sim_run(d, &ob, &info);
    if (st != SIM_OK)
        fprintf(stderr, "run failed: %s\n", sim_data_error(d));
    sim_data_free(d);
    return st;
}

static void test_power_balance(void)
{
    /* tanh-secant filament, base 0.05 above a wall below it, beating upwards */
    sim_model m;
    simtest_model(&m, 6, 1.0);
    m.fil.law.kind = FIL_LAW_TANH_SECANT;
    m.fil.law.E_L = 1e-2;
    m.fil.law.E_R = 2e-3;
    fil_model_prepare(&m.fil);
    m.drive.centre = SIMTEST_PI / 2;
    m.periods = 1;
    m.samples_per_period = 64;
    ht_stokes(&m, 0.03, 1.0);
    const double p[3] = { 0.0, -0.05, 0.0 }, nrm[3] = { 0.0, 1.0, 0.0 };
    hydro_wall_plane(&m.hydro.wall, p, nrm);
    obs_ctx o;
    CHECK(run_one(&m, &o) == SIM_OK);
    printf("secant beside a wall: %d samples, max |balance| %.2g, min D %.3g\n", o.samples,
           o.worst_bal, o.min_D);
    CHECK(o.bad == 0);
    CHECK(o.worst_bal <= 1e-9);
    CHECK(o.min_D >= 0.0);
    sim_model_free(&m);

    /* the rig: SI, free hinges locking at their stops (events) */
    simtest_rig(&m, FIL_LIMITS_EVENTS, 0.0);
    m.periods = 1;
    m.samples_per_period = 64;
    ht_stokes(&m, 0.002, 1.4);
    CHECK(run_one(&m, &o) == SIM_OK);
    printf("rig with events: %d samples, max |balance| %.2g, min D %.3g\n", o.samples, o.worst_bal,
           o.min_D);
    CHECK(o.bad == 0);
    CHECK(o.worst_bal <= 1e-9);
    CHECK(o.min_D >= 0.0);
    sim_model_free(&m);
}

/* Tip path and mean pin force over the first period at quadrature q. */
static void conv_run(int q, double *tx, double *ty, double *fp)
{
    sim_model m;
    simtest_model(&m, 4, 1.0);
    m.fil.law.E = 2e-3;
    fil_model_prepare(&m.fil);
    m.periods = 1;
    m.samples_per_period = 32;
    m.rtol = 1e-10;
    m.atol = 1e-12;
    ht_stokes(&m, 0.05, 1.0);
    m.hydro.quadrature = q;
    obs_ctx o;
    CHECK(run_one(&m, &o) == SIM_OK);
    memcpy(tx, o.tipx, 32 * sizeof(double));
    memcpy(ty, o.tipy, 32 * sizeof(double));
    *fp = o.fpin / 32.0;
    sim_model_free(&m);
}

static void test_self_convergence(void)
{
    double tx[4][32], ty[4][32], fp[4], dtip[3], dfp[3];
    for (int k = 0; k < 4; k++)
        conv_run(1 << k, tx[k], ty[k], &fp[k]);
    for (int k = 0; k < 3; k++) {
        dtip[k] = 0.0;
        for (int s = 0; s < 32; s++)
            dtip[k] = fmax(dtip[k], hypot(tx[k + 1][s] - tx[k][s], ty[k + 1][s] - ty[k][s]));
        dfp[k] = fabs(fp[k + 1] - fp[k]);
    }
    double otip = log(dtip[1] / dtip[2]) / log(2.0), ofp = log(dfp[1] / dfp[2]) / log(2.0);
    printf(
        "quadrature q = 1, 2, 4, 8: tip path changes %.3g %.3g %.3g (order %.2f); mean pin force "
        "%.8f %.8f %.8f %.8f, changes %.3g %.3g %.3g (order %.2f)\n",
        dtip[0], dtip[1], dtip[2], otip, fp[0], fp[1], fp[2], fp[3], dfp[0], dfp[1], dfp[2], ofp);
    CHECK(dtip[2] < dtip[1] && dtip[1] < dtip[0]);
    CHECK(otip > 1.6 && otip < 2.5);
    CHECK(ofp > 1.6 && ofp < 2.5);
}

static void test_contact_and_far_wall(void)
{
    /* base 0.02 above a wall, the filament swung down onto it */
    sim_model m;
    simtest_model(&m, 4, 1.0);
    m.fil.law.E = 2e-3;
    fil_model_prepare(&m.fil);
    m.drive.centre = 0.3; /* swings down first, to -0.7 rad: into the wall y = -0.05 */
    m.drive.phase = SIMTEST_PI;
    m.periods = 1;
    m.samples_per_period = 16;
    ht_stokes(&m, 0.03, 1.0);
    const double p[3] = { 0.0, -0.05, 0.0 }, nrm[3] = { 0.0, 1.0, 0.0 };
    hydro_wall_plane(&m.hydro.wall, p, nrm);
    sim_data *d = sim_data_new(&m);
    sim_run_info info;
    sim_status st = sim_run(d, NULL, &info);
    const char *msg = sim_data_error(d);
    /* the first link (0.25 long, base 0.05 above) comes within the contact distance 0.03 where
     * 0.05 - 0.25 sin(-theta0) = 0.03, theta0 = -0.08: t = asin(0.38) = 0.39 (a little later for
     * its last cell's centre, 0.0125 short of the end) */
    printf("contact: status %d, t = %.4g (expected about 0.39-0.41): %s\n", (int)st, info.t_end,
           msg);
    CHECK(info.t_end > 0.3 && info.t_end < 0.45);
    CHECK(st == SIM_ERR_SOLVER);
    CHECK(strstr(msg, "contact: link") != NULL && strstr(msg, "wall") != NULL &&
          strstr(msg, "at t = ") != NULL);
    const double *a = sim_alpha(d);
    for (size_t i = 0; i < 3; i++)
        CHECK(isfinite(a[i]));
    sim_data_free(d);

    /* a wall far away changes the resistance by ~ (size / distance) only */
    double work_R[2][16];
    for (int w = 0; w < 2; w++) {
        const double pf[3] = { 0.0, -1e5, 0.0 };
        m.hydro.wall.on = 0;
        if (w)
            hydro_wall_plane(&m.hydro.wall, pf, nrm);
        double *work = malloc(hydro_fil_work_size(&m.fil, &m.hydro) * sizeof(double));
        double alpha[3] = { 0.1, -0.2, 0.3 };
        hydro_fil_info hi;
        CHECK(hydro_fil_resistance(&m.fil, &m.hydro, 0.4, alpha, work, work_R[w], &hi) == HYDRO_OK);
        free(work);
    }
    double dmax = 0.0;
    for (int i = 0; i < 16; i++)
        dmax = fmax(dmax, fabs(work_R[1][i] - work_R[0][i]) / fabs(work_R[0][0]));
    printf("far wall (1e5 lengths): max relative change of R %.2g\n", dmax);
    CHECK(dmax < 1e-4);
    sim_model_free(&m);
}

/* The rates are a smooth function of the shape. The straight rig (free hinges) is a symmetric
 * shape, so the rates move by O(delta^2) when it bends by delta; with the cells' quadrature
 * switched at a sharp distance, pairs of cells exactly at the switch (the straight filament's
 * centres lie on a lattice) flipped rule with round-off, and the rates jumped by 3e-5 of
 * themselves for bends of 1e-10 rad. Also: one pair of cells moved across the switch's band
 * changes its mobility block Lipschitz-continuously. */
static void test_smooth_in_shape(void)
{
    sim_model m;
    simtest_rig(&m, FIL_LIMITS_NONE, 0.0);
    ht_stokes(&m, 0.002, 1.4);
    double *work = malloc(hydro_fil_work_size(&m.fil, &m.hydro) * sizeof(double));
    double da0[3], worst = 0.0, scale = 0.0;
    for (int k = -1; k < 10; k++) {
        double d = k < 0 ? 0.0 : 1e-10 * pow(10.0, k / 3.0);
        double alpha[3] = { d, 0.3 * d, -0.5 * d }, da[3], mom[3];
        fil_out o = { da, mom, NULL, { 0, 0 }, 0, 0, 0, 1 };
        hydro_fil_info hi;
        CHECK(hydro_fil_solve(&m.fil, &m.hydro, 0.2, 1.0, alpha, NULL, work, &o, &hi) == HYDRO_OK);
        if (k < 0) {
            memcpy(da0, da, sizeof da0);
            scale = fabs(da0[0]);
        } else
            worst = fmax(worst, simtest_maxdiff(da, da0, 3) / scale);
    }
    printf("straight rig bent by 1e-10 to 1e-7 rad: rates move by at most %.2g of themselves\n",
           worst);
    CHECK(scale > 0.1);
    CHECK(worst < 1e-11);
    free(work);
    sim_model_free(&m);

    /* two cells of length 0.01, eps 0.01: the switch at far = 4 (cell + eps) = 0.08; a path from
     * 0.07 to 0.13 in steps of 1e-4: second differences ~ (step / distance)^2 where the rule
     * is smooth, ~ the midpoint's error (cell / distance)^2 / 12 ~ 1e-3 at a jump */
    double c[4] = { 0.0, 0.0, 0.0, 0.0 }, dv[4] = { 0.01, 0.0, 0.01, 0.0 }, G[16], g1 = 0, g2 = 0;
    double jump = 0.0, step = 1e-4;
    for (int i = 0; i <= 600; i++) {
        c[2] = 0.07 + step * i;
        c[3] = 0.3 * c[2];
        hydro_mobility_cells_far(NULL, 2, c, dv, 8, 0.08, 0.01, 1.0, G);
        double g = G[0 + 2 * 4]; /* u_x of cell 0 per F_x of cell 1 */
        if (i > 1)
            jump = fmax(jump, fabs(g - 2.0 * g1 + g2) / fabs(g));
        g2 = g1;
        g1 = g;
    }
    printf("one pair across the quadrature's band: largest relative second difference per 1e-4 "
           "step %.2g\n",
           jump);
    CHECK(jump < 1e-5);
}

int main(void)
{
    test_spd();
    test_single_link();
    test_fine_cells();
    test_smooth_in_shape();
    test_power_balance();
    test_self_convergence();
    test_contact_and_far_wall();
    return test_summary();
}
