/* test_flow_tracers: tracers carried by the flow (flow_tracers, CVODE). Checks: in the steady
 * flow of one regularised Stokeslet the paths keep their closed-form invariant (the Stokes
 * stream function rho^2 / sqrt(r^2 + eps^2) and the azimuth); the rig's drift per beat
 * converges as the tolerance tightens and as the force table gets more samples per period;
 * a reciprocal stroke (free hinges, a sine drive: every half period retraces itself in
 * reverse) brings the tracers back to where they started (Stokes reversibility), while the
 * rig's locking hinges, which break the reversal, leave a net drift. */
#include "flowtest.h"
#include "test.h"

#include <string.h>

static void test_stokeslet_paths(void)
{
    flow_fluid fl = ft_free_fluid(0.1, 1.0);
    flow_table tb;
    CHECK(flow_table_alloc(&tb, 1, 1, 0.0, 1.0) == 0);
    tb.f[2] = 8 * FT_PI; /* F along z: u ~ 1/r */
    enum { P = 4 };
    double x0[3 * P] = { 0.5, 0.0, -1.0, 0.0, 0.3, -0.2, 1.0, 1.0, 0.5, -0.2, 0.1, -3.0 };
    double ts[2] = { 0.0, 2.0 }, xs[2 * 3 * P];
    flow_tracer_opts o = { 1e-10, 1e-12, 0, 0, FLOW_TRACER_ADAMS };
    char err[200];
    CHECK(flow_tracers(&fl, &tb, P, x0, 2, ts, xs, &o, err, sizeof err) == 0);
    double worst_psi = 0.0, worst_az = 0.0, moved = 1e300;
    for (int p = 0; p < P; p++) {
        const double *a = x0 + 3 * p, *b = xs + 3 * P + 3 * p;
        double ra = hypot(a[0], a[1]), rb = hypot(b[0], b[1]);
        double pa = ra * ra / sqrt(ra * ra + a[2] * a[2] + 0.01);
        double pb = rb * rb / sqrt(rb * rb + b[2] * b[2] + 0.01);
        worst_psi = fmax(worst_psi, fabs(pb - pa) / pa);
        worst_az = fmax(worst_az, fabs(atan2(b[1], b[0]) - atan2(a[1], a[0])));
        moved = fmin(moved, fabs(b[2] - a[2]));
    }
    printf(
        "steady Stokeslet: stream function kept to %.2g, azimuth to %.2g rad, every tracer moved "
        ">= %.3g along the force (%ld steps)\n",
        worst_psi, worst_az, moved, o.steps);
    CHECK(moved > 0.5);
    CHECK(worst_psi < 1e-8);
    CHECK(worst_az < 1e-10);
    flow_table_free(&tb);
}

/* Drift of tracers over `beats` beats of tb at tolerance rtol: d [3P]. */
static int drift(const flow_fluid *fl, const flow_table *tb, size_t P, const double *x0, int beats,
                 double rtol, double *d)
{
    double ts[2] = { tb->t0, tb->t0 + beats * tb->T }, *xs = malloc(6 * P * sizeof(double));
    flow_tracer_opts o = { rtol, rtol * 1e-3, 0, 0, FLOW_TRACER_ADAMS };
    char err[200];
    int rc = flow_tracers(fl, tb, P, x0, 2, ts, xs, &o, err, sizeof err);
    for (size_t i = 0; i < 3 * P; i++)
        d[i] = (xs[3 * P + i] - x0[i]) / beats;
    free(xs);
    return rc;
}

static double maxabs(const double *a, size_t n)
{
    double m = 0.0;
    for (size_t i = 0; i < n; i++)
        m = fmax(m, fabs(a[i]));
    return m;
}

enum { NP = 3 };
static const double seeds[3 * NP] = { 0.03, 0.05, 0.0, 0.08, -0.02, 0.005, 0.02, 0.1, -0.01 };

static void test_drift_convergence(void)
{
    const char *ov[] = { "fluid.model=stokeslets", "fluid.coefficients=null" };
    sim_model m;
    if (!CHECK(ft_model(&m, ov, 2) == 0))
        return;
    flow_table tb;
    if (!CHECK(ft_record(&m, m.hydro.eps, 1, &tb) == 0)) {
        sim_model_free(&m);
        return;
    }
    flow_fluid fl = ft_model_fluid(&m);
    double d[4][3 * NP];
    double tol[4] = { 1e-3, 1e-5, 1e-7, 1e-10 };
    for (int k = 0; k < 4; k++)
        CHECK(drift(&fl, &tb, NP, seeds, 1, tol[k], d[k]) == 0);
    double e0 = ft_maxdiff(d[0], d[3], 3 * NP), e1 = ft_maxdiff(d[1], d[3], 3 * NP),
           e2 = ft_maxdiff(d[2], d[3], 3 * NP), s = maxabs(d[3], 3 * NP);
    printf("drift per beat (max %.3g m): differences to rtol 1e-10: %.2g, %.2g, %.2g at rtol 1e-3, "
           "1e-5, 1e-7\n",
           s, e0, e1, e2);
    CHECK(s > 1e-5);
    CHECK(e1 < e0 && e2 < e1);
    CHECK(e2 < 1e-3 * s);
    /* the table's samples: 40, 20, 10 per period */
    flow_table t2, t4;
    CHECK(flow_table_decimate(&tb, 2, &t2) == 0 && flow_table_decimate(&tb, 4, &t4) == 0);
    double d2[3 * NP], d4[3 * NP];
    CHECK(drift(&fl, &t2, NP, seeds, 1, 1e-10, d2) == 0);
    CHECK(drift(&fl, &t4, NP, seeds, 1, 1e-10, d4) == 0);
    double a = ft_maxdiff(d4, d2, 3 * NP), b = ft_maxdiff(d2, d[3], 3 * NP);
    printf("drift against the samples per period: |10 - 20| %.3g, |20 - 40| %.3g (ratio %.2f)\n", a,
           b, a / b);
    CHECK(b < a);
    flow_table_free(&t2);
    flow_table_free(&t4);
    flow_table_free(&tb);
    sim_model_free(&m);
}

static void test_reversibility(void)
{
    /* free hinges without stops: the shape follows the base angle alone, and the sine's
     * half periods each go out and come back along the same path */
    const char *ov[] = { "fluid.model=stokeslets",
                         "fluid.coefficients=null",
                         "filament.stiffness={\"law\":\"uniform\",\"E\":0}",
                         "filament.limits=null",
                         "run.periods=1",
                         "run.samples_per_period=80" };
    sim_model m;
    if (!CHECK(ft_model(&m, ov, 6) == 0))
        return;
    flow_table tb;
    if (!CHECK(ft_record(&m, m.hydro.eps, 1, &tb) == 0)) {
        sim_model_free(&m);
        return;
    }
    flow_fluid fl = ft_model_fluid(&m);
    double ts[3] = { 0.0, 0.25 * tb.T, 0.5 * tb.T }, xs[3][3 * NP];
    flow_tracer_opts o = { 1e-10, 1e-13, 0, 0, FLOW_TRACER_ADAMS };
    char err[200];
    CHECK(flow_tracers(&fl, &tb, NP, seeds, 3, ts, xs[0], &o, err, sizeof err) == 0);
    double out = ft_maxdiff(xs[1], seeds, 3 * NP), back = ft_maxdiff(xs[2], seeds, 3 * NP);
    printf("reciprocal stroke: tracers %.3g m out at the turn, %.2g m from the start after it\n",
           out, back);
    CHECK(out > 1e-3);
    CHECK(back < 1e-5 * out);
    flow_table_free(&tb);
    sim_model_free(&m);

    /* the rig's locking hinges break the reversal: a net drift remains */
    const char *oh[] = { "fluid.model=stokeslets", "fluid.coefficients=null", "run.periods=1",
                         "run.samples_per_period=80" };
    if (!CHECK(ft_model(&m, oh, 4) == 0))
        return;
    if (!CHECK(ft_record(&m, m.hydro.eps, 1, &tb) == 0)) {
        sim_model_free(&m);
        return;
    }
    CHECK(flow_tracers(&fl, &tb, NP, seeds, 3, ts, xs[0], &o, err, sizeof err) == 0);
    double hinge = ft_maxdiff(xs[2], seeds, 3 * NP);
    printf("locking hinges: %.3g m from the start after the same half period\n", hinge);
    CHECK(hinge > 1e-2 * ft_maxdiff(xs[1], seeds, 3 * NP));
    flow_table_free(&tb);
    sim_model_free(&m);
}

int main(void)
{
    test_stokeslet_paths();
    test_drift_convergence();
    test_reversibility();
    return test_summary();
}
