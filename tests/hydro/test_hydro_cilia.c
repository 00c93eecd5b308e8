/* test_hydro_cilia: several filaments in one fluid of regularised Stokeslets (hydro_cilia.h and
 * the simulator's K-filament state). Checks, each against an independent truth:
 * - one filament through the coupled path is the single-filament path bit for bit (direct
 *   solves at random states with and without a wall and with locked joints; a whole run);
 * - GMRES (block preconditioner) against the direct factorisation: a second method;
 * - two cilia far apart behave like two lone cilia, the difference decaying like a Stokeslet's:
 *   measured log-log slope -1 in free space; above a wall like the far field of a wall-parallel
 *   Stokeslet at fixed heights (Blake 1971: a stresslet, u ~ h z d^-3), the slope the kernel
 *   itself shows;
 * - power balance per filament and total D >= 0 at every sample with three cilia by a wall;
 * - a contact between two filaments stops the run naming both and the time, state finite;
 * - the segment distance used for contacts (exact cases). */
#include "hydro_cilia.h"
#include "scene.h"
#include "ciliatest.h"
#include "hydrotest.h"
#include "links/simtest.h"
#include "test.h"

#include <stdio.h>
#include <string.h>

/* Sanitizer builds (ASan + UBSan, ~10x slower) run the whole-period checks at a reduced size. */
#if defined(__SANITIZE_ADDRESS__)
#define CILIA_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define CILIA_SANITIZED 1
#endif
#endif
#ifndef CILIA_SANITIZED
#define CILIA_SANITIZED 0
#endif

/* the viscosity whose slender-body C_N of the unit filament at radius 0.02 is 1 (the RFT model's
 * c_n of simtest_model, whose Newton matrix the integrator uses) */
#define MU_02 (5.10517018598809 / (4.0 * SIMTEST_PI))

static sim_cilium cil(double x, double y, double angle, double phase)
{
    sim_cilium c = { { x, y }, angle, phase, NAN, NAN };
    return c;
}

static unsigned seed = 7;
static double rnd(void)
{
    seed = seed * 1664525u + 1013904223u;
    return (double)(seed >> 8) / 8388608.0 - 1.0;
}

static int same(const double *a, const double *b, size_t n)
{
    return memcmp(a, b, n * sizeof(double)) == 0;
}

/* K = 1 at the origin: hydro_cilia_solve (direct) is hydro_fil_solve, bit for bit. */
static void test_identical(void)
{
    sim_model m;
    simtest_rig(&m, FIL_LIMITS_EVENTS, 0.0);
    ht_stokes(&m, 0.002, 1.4);
    int ok = 1, n = 0;
    for (int wall = 0; wall < 2; wall++) {
        if (wall) {
            const double p[3] = { 0.0, -0.004, 0.0 }, nrm[3] = { 0.3, 1.0, 0.0 };
            hydro_wall_plane(&m.hydro.wall, p, nrm);
        }
        double *w1 = malloc(hydro_fil_work_size(&m.fil, &m.hydro) * sizeof(double));
        double *w2 = malloc(hydro_cilia_work_size(&m.fil, &m.hydro, 1) * sizeof(double));
        for (int k = 0; k < 6; k++) {
            double alpha[3], th = 1.2 + 0.3 * rnd(), dth = rnd();
            unsigned char mode[3];
            for (int i = 0; i < 3; i++) {
                alpha[i] = -0.7 + 0.6 * rnd();
                mode[i] = (k % 3 == 1 && i == 1) ? FIL_LOCK_MIN : FIL_FREE;
            }
            double a1[9], a2[9];
            fil_out o1 = { a1, a1 + 3, a1 + 6, { 0, 0 }, 0, 0, 0, 1 };
            fil_out o2 = { a2, a2 + 3, a2 + 6, { 0, 0 }, 0, 0, 0, 1 };
            hydro_fil_info i1;
            hydro_cilia_info i2;
            double base[2] = { 0.0, 0.0 };
            hydro_cilia_set s = { 1, base, HYDRO_CILIA_DIRECT, 0.0, NULL, 0 };
            CHECK(hydro_fil_solve(&m.fil, &m.hydro, th, dth, alpha, mode, w1, &o1, &i1) ==
                  HYDRO_OK);
            CHECK(hydro_cilia_solve(&m.fil, &m.hydro, &s, &th, &dth, alpha, mode, w2, &o2, &i2) ==
                  HYDRO_OK);
            ok &= same(a1, a2, 9) && same(o1.F_pin, o2.F_pin, 2) && same(&o1.M_act, &o2.M_act, 1) &&
                  same(&o1.D, &o2.D, 1) && same(&o1.P_el, &o2.P_el, 1);
            n++;
        }
        free(w1);
        free(w2);
    }
    printf("one filament, coupled path vs single: %d states, identical %s\n", n, ok ? "yes" : "no");
    CHECK(ok);

    /* a whole run (events, one period): every sample's outputs and the final state */
    m.hydro.wall.on = 0;
    m.periods = 1;
    m.samples_per_period = 32;
    double rec[2][4 * 33 + 3];
    memset(rec, 0, sizeof rec);
    for (int u = 0; u < 2; u++) {
        sim_cilium c = cil(0.0, 0.0, 0.0, 0.0);
        CHECK(sim_model_set_cilia(&m, &c, u ? 1 : 0) == 0);
        sim_data *d = sim_data_new(&m);
        sim_reset(d, 0.0, NULL);
        for (int s = 1; s <= (CILIA_SANITIZED ? 8 : 32); s++) {
            double tn = s * m.drive.period / 32;
            sim_step1(d, tn, NULL);
            CHECK(sim_step2(d, tn) == SIM_OK);
            double da[3];
            fil_out o = { da, NULL, NULL, { 0, 0 }, 0, 0, 0, 1 };
            sim_solve_now(d, &o);
            rec[u][4 * s] = o.F_pin[0];
            rec[u][4 * s + 1] = o.F_pin[1];
            rec[u][4 * s + 2] = o.M_act;
            rec[u][4 * s + 3] = o.D;
        }
        memcpy(rec[u] + 4 * 33, sim_alpha(d), 3 * sizeof(double));
        sim_data_free(d);
    }
    CHECK(sim_model_set_cilia(&m, NULL, 0) == 0);
    int run_same = memcmp(rec[0] + 4, rec[1] + 4, (4 * 32 + 3) * sizeof(double)) == 0;
    printf("one filament, a rig period with events through cilia: identical %s\n",
           run_same ? "yes" : "no");
    CHECK(run_same);
    sim_model_free(&m);
}

/* Three cilia by a wall: GMRES with the block preconditioner against the direct solve. */
static void test_gmres(void)
{
    sim_model m;
    simtest_model(&m, 8, 1.0);
    m.fil.limits = FIL_LIMITS_EVENTS;
    m.fil.alpha_min = -1.0;
    m.fil.alpha_max = 1.0;
    fil_model_prepare(&m.fil);
    ht_stokes(&m, 0.02, 1.0);
    m.hydro.resolution = 3;
    const double p[3] = { 0.0, -0.03, 0.0 }, nrm[3] = { 0.0, 1.0, 0.0 };
    hydro_wall_plane(&m.hydro.wall, p, nrm);
    enum { K = 3, NJ = 7 };
    double base[2 * K] = { 0.0, 0.0, 0.5, 0.0, 1.0, 0.0 };
    double *w = malloc(hydro_cilia_work_size(&m.fil, &m.hydro, K) * sizeof(double));
    double worst = 0.0;
    int iters = 0, iters1 = 0;
    for (int k = 0; k < 4; k++) {
        double th[K], dth[K], alpha[K * NJ];
        unsigned char mode[K * NJ];
        for (int c = 0; c < K; c++) {
            th[c] = 1.57 + 0.2 * rnd();
            dth[c] = rnd();
        }
        for (int i = 0; i < K * NJ; i++) {
            alpha[i] = 0.05 * rnd();
            mode[i] = (k % 2 && i % 5 == 2) ? FIL_LOCK_MAX : FIL_FREE;
        }
        double r[2][K][3 * NJ + 5];
        for (int meth = 0; meth < 2; meth++) {
            fil_out o[K];
            for (int c = 0; c < K; c++) {
                fil_out oc = { r[meth][c], r[meth][c] + NJ, r[meth][c] + 2 * NJ, { 0, 0 }, 0, 0, 0,
                               1 };
                o[c] = oc;
            }
            hydro_cilia_set s = { K,     base, meth ? HYDRO_CILIA_GMRES : HYDRO_CILIA_DIRECT,
                                  1e-12, NULL, 0 };
            hydro_cilia_info hi;
            hydro_status hs =
                hydro_cilia_solve(&m.fil, &m.hydro, &s, th, dth, alpha, mode, w, o, &hi);
            if (hs != HYDRO_OK)
                printf("solve failed: status %d pair %d cilium %zu link %zu distance %g\n", (int)hs,
                       hi.pair, hi.cilium, hi.link, hi.distance);
            CHECK(hs == HYDRO_OK);
            if (meth)
                iters = hi.iterations > iters ? hi.iterations : iters;
            for (int c = 0; c < K; c++) {
                r[meth][c][3 * NJ] = o[c].F_pin[0];
                r[meth][c][3 * NJ + 1] = o[c].F_pin[1];
                r[meth][c][3 * NJ + 2] = o[c].M_act;
                r[meth][c][3 * NJ + 3] = o[c].D;
                r[meth][c][3 * NJ + 4] = o[c].P_el;
            }
        }
        /* each quantity against its own scale over the filaments */
        for (int q = 0; q < 3 * NJ + 5; q++) {
            double sc = 0.0, df = 0.0;
            for (int c = 0; c < K; c++) {
                sc = fmax(sc, fabs(r[0][c][q]));
                df = fmax(df, fabs(r[1][c][q] - r[0][c][q]));
            }
            if (sc > 1e-12)
                worst = fmax(worst, df / sc);
        }
        /* one filament: the preconditioner is the exact inverse */
        fil_out o1 = { r[1][0], NULL, NULL, { 0, 0 }, 0, 0, 0, 1 };
        hydro_cilia_set s1 = { 1, base, HYDRO_CILIA_GMRES, 1e-12, NULL, 0 };
        hydro_cilia_info h1;
        CHECK(hydro_cilia_solve(&m.fil, &m.hydro, &s1, th, dth, alpha, mode, w, &o1, &h1) ==
              HYDRO_OK);
        iters1 = h1.iterations > iters1 ? h1.iterations : iters1;
    }
    printf("GMRES vs direct, 3 cilia by a wall: max relative difference %.2g, at most %d "
           "iterations (one filament: %d)\n",
           worst, iters, iters1);
    CHECK(worst < 1e-8);
    CHECK(iters1 <= 2);
    free(w);
    sim_model_free(&m);
}

/* Filament 0's outputs (rates, F_pin, M_act) at a fixed pose with a second filament d away,
 * relative difference from filament 0 alone. */
static void test_far_field(void)
{
    sim_model m;
    simtest_model(&m, 6, 1.0);
    ht_stokes(&m, 0.02, 1.0);
    m.hydro.resolution = 3;
    /* free space */
    static const double ds[] = { 2, 4, 8, 16, 32, 64 };
    double e[6], ew[6];
    for (int i = 0; i < 6; i++)
        e[i] = ciliatest_interaction(&m, ds[i]);
    /* above a wall through the bases (the cell-surface case), cilia leaning over it */
    const double p[3] = { 0.0, -0.02, 0.0 }, nrm[3] = { 0.0, 1.0, 0.0 };
    hydro_wall_plane(&m.hydro.wall, p, nrm);
    for (int i = 0; i < 6; i++)
        ew[i] = ciliatest_interaction(&m, ds[i]);
    /* the kernel's own far field at heights 0.5 and 0.3 above the wall (force along it) */
    double sk[2];
    for (int i = 0; i < 2; i++) {
        double S[2][9];
        for (int j = 0; j < 2; j++) {
            double x[3] = { ds[4 + j], 0.5, 0.0 }, y[3] = { 0.0, 0.3, 0.0 };
            const double p0[3] = { 0.0, 0.0, 0.0 };
            hydro_wall w;
            hydro_wall_plane(&w, p0, nrm);
            hydro_kernel(&w, x, y, 0.02, 1.0, S[j]);
        }
        sk[i] =
            ciliatest_slope(ds[4], fabs(S[0][i == 0 ? 0 : 4]), ds[5], fabs(S[1][i == 0 ? 0 : 4]));
    }
    printf("interaction of two cilia d apart (relative change of cilium 0's rates and forces):\n");
    for (int i = 0; i < 6; i++)
        printf("  d = %4g L: free %.3e  wall %.3e\n", ds[i], e[i], ew[i]);
    double sf = ciliatest_slope(ds[4], e[4], ds[5], e[5]),
           sw = ciliatest_slope(ds[4], ew[4], ds[5], ew[5]);
    printf("slopes (d = 32..64): free %.3f (Stokeslet: -1), wall %.3f (kernel S_xx %.3f, S_yy "
           "%.3f)\n",
           sf, sw, sk[0], sk[1]);
    for (int i = 1; i < 6; i++) {
        CHECK(e[i] < e[i - 1]);
        CHECK(ew[i] < ew[i - 1]);
    }
    CHECK(fabs(sf + 1.0) < 0.05);
    CHECK(fabs(sk[0] + 3.0) < 0.05);
    CHECK(fabs(sw - sk[0]) < 0.1);
    sim_model_free(&m);
}

/* One period of two cilia d apart: cilium 0's tip path against a lone cilium's. */
static double run_pair(sim_model *m, double d, double *tip_lone, int lone)
{
    sim_cilium c[2] = { cil(0.0, 0.0, 0.0, 0.0), cil(d, 0.0, 0.0, 0.0) };
    CHECK(sim_model_set_cilia(m, c, lone ? 1 : 2) == 0);
    sim_data *dd = sim_data_new(m);
    sim_reset(dd, 0.0, NULL);
    double worst = 0.0, sc = 0.0;
    for (int s = 1; s <= 16; s++) {
        double tn = s * m->drive.period / 16;
        sim_step1(dd, tn, NULL);
        CHECK(sim_step2(dd, tn) == SIM_OK);
        double tx, ty;
        simtest_tip(dd, &tx, &ty);
        if (lone) {
            tip_lone[2 * s] = tx;
            tip_lone[2 * s + 1] = ty;
        } else {
            worst = fmax(worst, hypot(tx - tip_lone[2 * s], ty - tip_lone[2 * s + 1]));
            sc = fmax(sc, hypot(tip_lone[2 * s], tip_lone[2 * s + 1]));
        }
    }
    sim_data_free(dd);
    return lone ? 0.0 : worst / sc;
}

static void test_lone(void)
{
    sim_model m;
    simtest_model(&m, 6, 1.0);
    ht_stokes(&m, 0.02, MU_02);
    m.hydro.resolution = 2;
    m.hydro.quadrature = 3; /* the interaction, not the quadrature, is under test */
    m.fil.law.E = 0.01;
    fil_model_prepare(&m.fil);
    m.rtol = 1e-9;
    m.atol = 1e-12;
    m.drive.period = 2.0 * SIMTEST_PI;
    double tip[2 * 17];
    run_pair(&m, 0.0, tip, 1);
    static const double ds[] = { 2, 8, 32 };
    double e[3];
    if (CILIA_SANITIZED) {
        /* reduced: the lone limit at one coarse tolerance, no slope */
        m.rtol = 1e-7;
        run_pair(&m, 0.0, tip, 1);
        e[0] = run_pair(&m, 2.0, tip, 0);
        e[1] = run_pair(&m, 8.0, tip, 0);
        printf("one period (sanitized, reduced): d = 2, 8 L: %.3e %.3e\n", e[0], e[1]);
        CHECK(e[1] < e[0]);
        sim_model_free(&m);
        return;
    }
    for (int i = 0; i < 3; i++)
        e[i] = run_pair(&m, ds[i], tip, 0);
    printf("one period, cilium 0's tip against a lone cilium's: d = 2, 8, 32 L: %.3e %.3e %.3e "
           "(slope %.3f)\n",
           e[0], e[1], e[2], ciliatest_slope(ds[1], e[1], ds[2], e[2]));
    CHECK(e[1] < e[0] && e[2] < e[1]);
    CHECK(e[2] < 0.1 * e[0]);
    CHECK(fabs(ciliatest_slope(ds[1], e[1], ds[2], e[2]) + 1.0) < 0.15);
    sim_model_free(&m);
}

static void test_power(void)
{
    sim_model m;
    ciliatest_hinged_model(&m, 6, 48);
    const double p[3] = { 0.0, -0.05, 0.0 }, nrm[3] = { 0.0, 1.0, 0.0 };
    hydro_wall_plane(&m.hydro.wall, p, nrm);
    sim_cilium c[3] = { cil(0.0, 0.0, 0.0, 0.0), cil(0.6, 0.0, 0.0, 0.5), cil(1.2, 0.0, 0.0, 1.0) };
    CHECK(sim_model_set_cilia(&m, c, 3) == 0);
    sim_data *d = sim_data_new(&m);
    ciliatest_balance b = { 0.0, 1e300, 0, 0 };
    sim_observer ob = { ciliatest_on_sample, NULL, &b };
    sim_run_info info;
    sim_status st = sim_run(d, &ob, &info);
    if (st != SIM_OK)
        fprintf(stderr, "%s\n", sim_data_error(d));
    CHECK(st == SIM_OK);
    sim_stats ss;
    sim_get_stats(d, &ss);
    printf("three cilia by a wall (events, phase lag 0.5 rad): %d samples, %ld events, max "
           "|balance| per filament %.2g, min total D / sum |D_c| %.3g\n",
           b.samples, ss.events, b.worst_bal, b.min_Dtot);
    CHECK(b.bad == 0);
    CHECK(b.worst_bal <= 1e-9);
    CHECK(b.min_Dtot >= 0.0);
    sim_data_free(d);
    sim_model_free(&m);
}

/* Two cilia beating towards each other: they meet; the run stops naming both, finite state. */
static void test_contact(void)
{
    sim_model m;
    simtest_model(&m, 5, 1.2);
    m.fil.law.E = 0.05;
    fil_model_prepare(&m.fil);
    ht_stokes(&m, 0.02, MU_02);
    m.hydro.resolution = 2;
    m.hydro.quadrature = 3;
    m.drive.centre = SIMTEST_PI / 2;
    m.periods = 1;
    /* mirror images: the second turned by pi with its drive reversed (amplitude -A) */
    sim_cilium c[2] = { cil(0.0, 0.0, 0.0, 0.0), cil(0.6, 0.0, 0.0, 0.0) };
    c[1].amplitude = -1.2;
    c[1].centre = SIMTEST_PI / 2;
    CHECK(sim_model_set_cilia(&m, c, 2) == 0);
    sim_data *d = sim_data_new(&m);
    sim_run_info info;
    sim_status st = sim_run(d, NULL, &info);
    const char *e = sim_data_error(d);
    fprintf(stderr, "two cilia swung together: status %d, \"%s\"\n", (int)st, e);
    CHECK(st == SIM_ERR_SOLVER);
    CHECK(strstr(e, "contact:") && strstr(e, "cilium 0") && strstr(e, "cilium 1") &&
          strstr(e, "t = "));
    int finite = 1;
    for (size_t c2 = 0; c2 < 2; c2++) {
        sim_view(d, c2);
        for (size_t i = 0; i < 4; i++)
            finite &= isfinite(sim_alpha(d)[i]);
    }
    CHECK(finite);
    /* the time: they lean towards each other only in the second half of the period, and meet
     * before the greatest lean (3/4 of it) */
    double tc = strstr(e, "t = ") ? strtod(strstr(e, "t = ") + 4, NULL) : -1.0;
    CHECK(tc > 0.5 * m.drive.period && tc < 0.75 * m.drive.period);
    sim_data_free(d);
    sim_model_free(&m);
}

static void test_segments(void)
{
    const double a0[2] = { 0, 0 }, a1[2] = { 1, 0 };
    const double b0[2] = { 0.5, -1 }, b1[2] = { 0.5, 1 }; /* crossing */
    const double c0[2] = { 0, 0.3 }, c1[2] = { 1, 0.3 };  /* parallel 0.3 above */
    const double e0[2] = { 2, 1 }, e1[2] = { 3, 1 };      /* beyond the end: (1,0)-(2,1) */
    CHECK(hydro_segment_distance(a0, a1, b0, b1) == 0.0);
    CHECK(fabs(hydro_segment_distance(a0, a1, c0, c1) - 0.3) < 1e-15);
    CHECK(fabs(hydro_segment_distance(a0, a1, e0, e1) - sqrt(2.0)) < 1e-15);
}

/* The cilia keys: a row builds, and each refusal names its key path. */
static const char *const row_scene =
    "{\"units\": \"dimensionless\", \"filament\": {\"links\": 4, \"radius\": 0.02},"
    " \"fluid\": {\"model\": \"stokeslets\", \"wall\": {\"point\": [0, -0.05], "
    "\"normal\": [0, 1]}}, \"actuation\": {\"centre\": 1.5707963, \"amplitude\": 0.5},"
    " \"cilia\": {\"count\": 3, \"spacing\": 0.8, \"phase_lag\": 0.5}}";

static void scene_refused(const char *const *ov, size_t n, const char *path)
{
    ht_refused("c.json", row_scene, ov, n, path);
}

static void test_scene(void)
{
    char err[600];
    cJSON *t = scene_parse("c.json", row_scene, NULL, 0, err, sizeof err);
    CHECK(t != NULL);
    sim_model m;
    scene_info info;
    CHECK(t && scene_build(t, &m, &info) == 0);
    if (t) {
        CHECK(m.n_cilia == 3);
        CHECK(m.cilia[2].base[0] == 1.6 && m.cilia[2].phase == 1.0 && isnan(m.cilia[1].amplitude));
        sim_model_free(&m);
    }
    cJSON_Delete(t);
    /* cilia one by one; under rft they are independent (allowed) */
    const char *ov1[] = { "cilia.count=null", "cilia.spacing=null",   "cilia.phase_lag=null",
                          "cilia.x=[0, 1]",   "cilia.angle=[0, 0.1]", "cilia.phase=[0, 2]" };
    t = scene_parse("c.json", row_scene, ov1, 6, err, sizeof err);
    CHECK(t != NULL);
    cJSON_Delete(t);
    const char *ov2[] = { "fluid.model=rft", "fluid.wall=null", "filament.radius=null" };
    t = scene_parse("c.json", row_scene, ov2, 3, err, sizeof err);
    if (!t)
        fprintf(stderr, "rft cilia refused: %s\n", err);
    CHECK(t != NULL);
    cJSON_Delete(t);
    /* refusals */
    const char *r1[] = { "cilia.spacing=0.01" }; /* overlap at rest */
    scene_refused(r1, 1, "cilia: cilia 0 and 1 overlap at rest");
    const char *r2[] = { "cilia.y=[0, -0.2, 0]" }; /* a base beyond the wall */
    scene_refused(r2, 1, "cilia: cilium 1's base");
    const char *r3[] = { "cilia.angle=[0, 0]" };
    scene_refused(r3, 1, "cilia.angle: has 2 entries for 3 cilia");
    const char *r4[] = { "cilia.x=[0, 1, 2]" };
    scene_refused(r4, 1, "cilia.spacing");
    const char *r5[] = { "cilia.phase=[0, 1, 2]" };
    scene_refused(r5, 1, "cilia.phase_lag");
    const char *r6[] = { "outputs=[\"K\"]" };
    scene_refused(r6, 1, "outputs");
    const char *r7[] = { "run.until_periodic=true" };
    scene_refused(r7, 1, "run.until_periodic");
    const char *r8[] = { "solver.linear=elastic" };
    scene_refused(r8, 1, "solver.linear");
    const char *r9[] = { "actuation.profile=sweep", "actuation.from=0",
                         "actuation.to=1",          "actuation.speed=1",
                         "actuation.centre=null",   "actuation.amplitude=null" };
    scene_refused(r9, 6, "cilia.phase_lag"); /* a sine's key under a sweep */
    const char *r10[] = { "cilia.solver=fast" };
    scene_refused(r10, 1, "cilia.solver");
    const char *r11[] = { "fluid.model=rft", "fluid.wall=null", "filament.radius=null",
                          "cilia.solver=gmres" };
    scene_refused(r11, 4, "cilia.solver");
}

int main(int argc, char **argv)
{
    if (argc > 1 && !strcmp(argv[1], "lone")) {
        test_lone();
        return test_summary();
    }
    test_segments();
    test_scene();
    test_identical();
    test_gmres();
    test_far_field();
    test_lone();
    test_power();
    test_contact();
    return test_summary();
}
