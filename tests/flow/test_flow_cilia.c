/* test_flow_cilia: the flow outputs of several cilia (docs/flow.md section 9).
 * - Superposition: a row of 2 cilia far apart above a wall pumps 2 times a lone cilium's flux
 *   (the lone one run by the one-filament code, an independent path), to the interactions' size:
 *   the deviation falls like the wall's d^-3 between spacings 16 L and 32 L. An elastic filament
 *   without stops (smooth in its parameters): the rig's locking hinges switch at events, and a
 *   perturbation as small as a far neighbour's flow can add or drop a hinge event, which changes
 *   a period's flux by a percent (measured: 1.7e-2 at 32 L with 15 events instead of 13).
 * - The recorder's bookkeeping (the rig, 3 cilia 1.5 L apart with a phase lag 0.6 rad), at
 *   every sample of the period: each cilium's share of the
 *   points carries its own pin force (sim_solve_now of that cilium), and the input power
 *   sum_c M_act_c dtheta0_c equals the sum of the filaments' dissipations sum_c D_c (the hinge
 *   law has no elastic power).
 * - Blake's flux of all cilia's forces and the flux integrated through half-planes upstream and
 *   downstream of the row agree at every sample.
 * - rft: each cilium's link drag goes in one-way as for one filament: the points and forces of
 *   cilium c are the lone filament's, moved by its base (phase lag 0).
 * - Out of the beat plane (cilia.z): two cilia with one base line, in planes z = 0 and z = D
 *   (D = 16 L, 32 L) above the wall: each cilium's points lie in its own plane; the forces
 *   normal to the planes that hold the two in them are opposite (mirror symmetry about z = D/2)
 *   and not zero; and the flow near the cilium at z = D is the lone cilium's near z = 0, to the
 *   interactions' size, which falls like D^-4 here: the far field of a force along x above the
 *   wall is u_i ~ x_i x_1 / r^5 (Blake), so across the plane, at points a link's length or so
 *   off the line of the bases along x, u_z ~ L D / D^5 (and the normal forces it induces go the
 *   same way). The recorder used to put every cilium in the plane z = 0 and drop the normal
 *   forces. */
#include "flowtest.h"
#include "test.h"

#include <string.h>

#define L_RIG 0.06

static const char *const smooth_ov[] = { "filament.stiffness={\"law\":\"uniform\",\"E\":0.0005}",
                                         "filament.limits=null", NULL };

static const char *const wall_ov[] = { "fluid.model=stokeslets",
                                       "fluid.coefficients=null",
                                       "fluid.resolution=2",
                                       "fluid.wall={\"point\":[0,-0.002],\"normal\":[0,1]}",
                                       "actuation.centre=1.5707963267948966",
                                       "actuation.amplitude=1.2",
                                       "run.periods=1",
                                       "run.samples_per_period=10",
                                       NULL };

/* the hinged rig's row: a looser tolerance (its checks are identities at each sample) */
static const char *const rig_ov[] = { "solver.rtol=1e-6", "solver.atol=1e-8", NULL };

/* wall_ov, and smooth_ov when smooth (else rig_ov), plus one more override (or none). */
static int wall_model(sim_model *m, int smooth, const char *extra)
{
    const char *ov[16];
    size_t n = 0;
    for (size_t i = 0; wall_ov[i]; i++)
        ov[n++] = wall_ov[i];
    for (size_t i = 0; smooth && smooth_ov[i]; i++)
        ov[n++] = smooth_ov[i];
    for (size_t i = 0; !smooth && rig_ov[i]; i++)
        ov[n++] = rig_ov[i];
    if (extra)
        ov[n++] = extra;
    return ft_model(m, ov, n);
}

/* An observer around the recorder that checks each sample's bookkeeping. */
typedef struct {
    flow_recorder rec;
    double force_err, force_scale, power_err, power_scale;
    int samples;
} checker;

static void check_sample(void *ctx, sim_data *d, int period, int sample, double t)
{
    checker *c = ctx;
    flow_recorder_sample(&c->rec, d, period, sample, t);
    if (c->rec.failed || sample >= c->rec.spp || (double)period >= c->rec.m->periods)
        return;
    const flow_table *tb = &c->rec.cur;
    const double *f = tb->f + (size_t)sample * 3 * tb->M, *row = c->rec.cil_cur;
    double P = 0.0, D = 0.0;
    for (size_t k = 0; k < c->rec.K; k++) {
        double s[2] = { 0, 0 }, da[8];
        for (size_t p = k * c->rec.Mc; p < (k + 1) * c->rec.Mc; p++) {
            s[0] += f[3 * p];
            s[1] += f[3 * p + 1];
        }
        fil_out out = { da, NULL, NULL, { 0, 0 }, 0, 0, 0, 1 };
        sim_view(d, k);
        sim_solve_now(d, &out);
        c->force_err = fmax(c->force_err, hypot(s[0] - out.F_pin[0], s[1] - out.F_pin[1]));
        c->force_scale = fmax(c->force_scale, hypot(out.F_pin[0], out.F_pin[1]));
        P += row[2 * ((size_t)sample * c->rec.K + k)];
        D += row[2 * ((size_t)sample * c->rec.K + k) + 1];
    }
    sim_view(d, 0);
    c->power_err = fmax(c->power_err, fabs(P - D));
    c->power_scale = fmax(c->power_scale, fabs(D));
    c->samples++;
}

/* Run m with the checker; the last period's table into tb (handed over). */
static int run_checked(const sim_model *m, double eps, int sub, checker *c, flow_table *tb)
{
    memset(c, 0, sizeof *c);
    if (flow_recorder_init(&c->rec, m, eps, sub))
        return -1;
    sim_data *d = sim_data_new(m);
    sim_observer ob = { check_sample, flow_recorder_end_period, c };
    sim_run_info ri;
    int rc = d && sim_run(d, &ob, &ri) == SIM_OK && !c->rec.failed && c->rec.complete > 0 ? 0 : -1;
    if (rc)
        fprintf(stderr, "run_checked: %s %s\n", d ? sim_data_error(d) : "no memory", c->rec.err);
    sim_data_free(d);
    if (!rc) {
        *tb = c->rec.last;
        c->rec.last.y = NULL;
    }
    flow_recorder_free(&c->rec);
    return rc;
}

static double mean_blake(const flow_fluid *fl, const flow_table *tb, const double *e)
{
    double q = 0.0;
    for (size_t j = 0; j < tb->ns; j++)
        q += flow_flux_blake(fl, tb->M, tb->y + j * 3 * tb->M, tb->f + j * 3 * tb->M, e) /
             (double)tb->ns;
    return q;
}

/* The rig's row: the bookkeeping at every sample, and Blake against the integral. */
static void stokeslet_bookkeeping(void)
{
    const double e[3] = { 1, 0, 0 };
    sim_model m;
    if (!CHECK(wall_model(&m, 0, "cilia={\"count\":3,\"spacing\":0.09,\"phase_lag\":0.6}") == 0))
        return;
    checker c;
    flow_table tb;
    if (CHECK(run_checked(&m, m.hydro.eps, 2, &c, &tb) == 0)) {
        flow_fluid fl = ft_wall_fluid(&m);
        printf("rig, 3 cilia 1.5 L apart, lag 0.6 rad: per sample, pin forces %.2g of %.3g N, "
               "power - dissipation %.2g of %.3g W (%d samples)\n",
               c.force_err, c.force_scale, c.power_err, c.power_scale, c.samples);
        CHECK(c.samples >= 10);
        CHECK(c.force_scale > 0 && c.force_err < 1e-10 * c.force_scale);
        CHECK(c.power_scale > 0 && c.power_err < 1e-9 * c.power_scale);
        /* Blake and the integral, through half-planes before and after the row */
        double up[3] = { -2 * L_RIG, 0, 0 }, dn[3] = { 0.18 + 3 * L_RIG, 0, 0 };
        double worst = 0, scale = 0;
        for (size_t j = 0; j < tb.ns; j++) {
            const double *y = tb.y + j * 3 * tb.M, *f = tb.f + j * 3 * tb.M;
            double b = flow_flux_blake(&fl, tb.M, y, f, e);
            double iu = flow_flux_integrated(&fl, tb.M, y, f, e, up, 6);
            double id = flow_flux_integrated(&fl, tb.M, y, f, e, dn, 6);
            scale = fmax(scale, fabs(b));
            worst = fmax(worst, fmax(fabs(iu - b), fabs(id - b)));
        }
        printf("  Blake vs integrated (upstream, downstream), worst of %zu samples %.2g of "
               "%.3g m^3/s\n",
               tb.ns, worst, scale);
        CHECK(scale > 0);
        CHECK(worst < 1e-8 * scale);
        flow_table_free(&tb);
    }
    sim_model_free(&m);
}

/* A row far apart pumps 2 times a lone cilium, to the interactions' d^-3. */
static void stokeslet_superposition(void)
{
    const double e[3] = { 1, 0, 0 };
    sim_model m1;
    if (!CHECK(wall_model(&m1, 1, NULL) == 0))
        return;
    flow_table t1;
    if (!CHECK(ft_record(&m1, m1.hydro.eps, 2, &t1) == 0)) {
        sim_model_free(&m1);
        return;
    }
    flow_fluid fl = ft_wall_fluid(&m1);
    double q1 = mean_blake(&fl, &t1, e);
    printf("lone cilium: flux %.8g m^3/s (%zu points)\n", q1, t1.M);
    CHECK(q1 > 0);
    const double spacing[2] = { 16 * L_RIG, 32 * L_RIG };
    double dev[2] = { NAN, NAN };
    for (int s = 0; s < 2; s++) {
        char ov[160];
        snprintf(ov, sizeof ov, "cilia={\"count\":2,\"spacing\":%.17g,\"phase_lag\":0}",
                 spacing[s]);
        sim_model m;
        if (!CHECK(wall_model(&m, 1, ov) == 0))
            continue;
        flow_table tb;
        if (CHECK(ft_record(&m, m.hydro.eps, 2, &tb) == 0)) {
            CHECK_EQ(tb.M, 2 * t1.M);
            double q = mean_blake(&fl, &tb, e);
            dev[s] = fabs(q / 2.0 - q1) / q1;
            printf("2 cilia %.0f L apart: flux %.8g m^3/s = 2 x %.8g, relative to the lone one's "
                   "%.3g\n",
                   spacing[s] / L_RIG, q, q / 2.0, dev[s]);
            flow_table_free(&tb);
        }
        sim_model_free(&m);
    }
    /* the interactions above a wall fall like d^-3 (docs/hydro.md section 7) */
    double slope = log(dev[1] / dev[0]) / log(spacing[1] / spacing[0]);
    printf("deviation from 2 x lone: %.3g (16 L), %.3g (32 L): slope %.2f\n", dev[0], dev[1],
           slope);
    CHECK(dev[0] < 1e-3 && dev[1] < 2e-4);
    CHECK(slope < -2.5 && slope > -3.5);
    flow_table_free(&t1);
    sim_model_free(&m1);
}

static void rft_row(void)
{
    static const char *const ov1[] = { "run.periods=1", "run.samples_per_period=8",
                                       "actuation.centre=1.5707963267948966" };
    static const char *const ov3[] = { "run.periods=1", "run.samples_per_period=8",
                                       "actuation.centre=1.5707963267948966",
                                       "cilia={\"count\":3,\"spacing\":0.05,\"phase_lag\":0}" };
    sim_model m1, m3;
    if (!CHECK(ft_model(&m1, ov1, 3) == 0))
        return;
    if (!CHECK(ft_model(&m3, ov3, 4) == 0)) {
        sim_model_free(&m1);
        return;
    }
    double eps = 0.002;
    flow_table t1, t3;
    if (CHECK(ft_record(&m1, eps, 2, &t1) == 0)) {
        if (CHECK(ft_record(&m3, eps, 2, &t3) == 0)) {
            CHECK_EQ(t3.M, 3 * t1.M);
            CHECK_EQ(t3.ns, t1.ns);
            double dy = 0, df = 0, fs = 0;
            for (size_t j = 0; j < t1.ns && t3.M == 3 * t1.M; j++)
                for (size_t c = 0; c < 3; c++)
                    for (size_t p = 0; p < t1.M; p++) {
                        const double *y1 = t1.y + j * 3 * t1.M + 3 * p,
                                     *f1 = t1.f + j * 3 * t1.M + 3 * p;
                        const double *y3 = t3.y + j * 3 * t3.M + 3 * (c * t1.M + p),
                                     *f3 = t3.f + j * 3 * t3.M + 3 * (c * t1.M + p);
                        dy = fmax(dy, hypot(y3[0] - y1[0] - 0.05 * (double)c, y3[1] - y1[1]));
                        df = fmax(df, hypot(f3[0] - f1[0], f3[1] - f1[1]));
                        fs = fmax(fs, hypot(f1[0], f1[1]));
                    }
            printf("rft, 3 cilia 0.05 m apart: points vs the lone filament's moved by the base "
                   "%.2g m, forces %.2g of %.3g N\n",
                   dy, df, fs);
            CHECK(dy < 1e-12);
            CHECK(df < 1e-9 * fs);
            flow_table_free(&t3);
        }
        flow_table_free(&t1);
    }
    sim_model_free(&m1);
    sim_model_free(&m3);
}

/* Two cilia in parallel planes D apart: their points, normal forces and flow (see the top). */
static void stokeslet_out_of_plane(void)
{
    sim_model m1;
    if (!CHECK(wall_model(&m1, 1, NULL) == 0))
        return;
    flow_table t1;
    if (!CHECK(ft_record(&m1, m1.hydro.eps, 2, &t1) == 0)) {
        sim_model_free(&m1);
        return;
    }
    flow_fluid fl = ft_wall_fluid(&m1);
    /* probes near the lone cilium (its base at the origin), and the same beside z = D */
    enum { NP = 3 };
    const double probe[3 * NP] = { 0.03, 0.03, 0.0, 0.02, 0.05, 0.01, -0.01, 0.04, -0.015 };
    double *u1 = malloc(3 * NP * t1.ns * sizeof(double)), *u = malloc(3 * NP * sizeof(double));
    double uscale = 0;
    for (size_t j = 0; u1 && j < t1.ns; j++) {
        flow_velocity(&fl, t1.M, t1.y + j * 3 * t1.M, t1.f + j * 3 * t1.M, NP, probe,
                      u1 + 3 * NP * j);
        for (size_t k = 0; k < 3 * NP; k++)
            uscale = fmax(uscale, fabs(u1[3 * NP * j + k]));
    }
    const double sep[2] = { 16 * L_RIG, 32 * L_RIG };
    double dev[2] = { NAN, NAN };
    for (int s = 0; s < 2 && u1 && u; s++) {
        char ov[160];
        snprintf(ov, sizeof ov, "cilia={\"x\":[0,0],\"z\":[0,%.17g]}", sep[s]);
        sim_model m;
        if (!CHECK(wall_model(&m, 1, ov) == 0))
            continue;
        flow_table tb;
        if (CHECK(ft_record(&m, m.hydro.eps, 2, &tb) == 0) && CHECK(tb.M == 2 * t1.M) &&
            CHECK(tb.ns == t1.ns)) {
            double zerr = 0, fz_sum = 0, fz_scale = 0, fxy_scale = 0, udev = 0;
            double x[3 * NP];
            for (size_t k = 0; k < NP; k++) {
                x[3 * k] = probe[3 * k];
                x[3 * k + 1] = probe[3 * k + 1];
                x[3 * k + 2] = probe[3 * k + 2] + sep[s];
            }
            for (size_t j = 0; j < tb.ns; j++) {
                const double *y = tb.y + j * 3 * tb.M, *f = tb.f + j * 3 * tb.M;
                double fz[2] = { 0, 0 };
                for (size_t p = 0; p < tb.M; p++) {
                    size_t c = p / t1.M;
                    zerr = fmax(zerr, fabs(y[3 * p + 2] - (c ? sep[s] : 0.0)));
                    fz[c] += f[3 * p + 2];
                    fxy_scale = fmax(fxy_scale, hypot(f[3 * p], f[3 * p + 1]));
                }
                fz_sum = fmax(fz_sum, fabs(fz[0] + fz[1]));
                fz_scale = fmax(fz_scale, fmax(fabs(fz[0]), fabs(fz[1])));
                flow_velocity(&fl, tb.M, y, f, NP, x, u);
                for (size_t k = 0; k < 3 * NP; k++)
                    udev = fmax(udev, fabs(u[k] - u1[3 * NP * j + k]));
            }
            dev[s] = udev / uscale;
            printf("2 cilia in planes %.0f L apart: points off their planes %.2g m; normal force "
                   "per cilium up to %.3g N (in-plane forces up to %.3g), their sum %.2g; flow "
                   "near the second vs the lone cilium's: %.3g of %.3g m/s\n",
                   sep[s] / L_RIG, zerr, fz_scale, fxy_scale, fz_sum, udev, uscale);
            CHECK(zerr == 0.0);
            CHECK(fz_scale > 1e-9 * fxy_scale);
            CHECK(fz_sum < 1e-9 * fz_scale);
            flow_table_free(&tb);
        }
        sim_model_free(&m);
    }
    double slope = log(dev[1] / dev[0]) / log(sep[1] / sep[0]);
    printf("flow near the second cilium against the lone one's: %.3g (16 L), %.3g (32 L): slope "
           "%.2f\n",
           dev[0], dev[1], slope);
    CHECK(dev[0] < 1e-3);
    CHECK(slope < -3.5 && slope > -4.5);
    free(u1);
    free(u);
    flow_table_free(&t1);
    sim_model_free(&m1);
}

int main(void)
{
    rft_row();
    stokeslet_bookkeeping();
    stokeslet_superposition();
    stokeslet_out_of_plane();
    return test_summary();
}
