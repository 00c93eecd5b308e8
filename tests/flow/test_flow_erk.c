/* test_flow_erk: the tracers' two integrators (flow_tracers with FLOW_TRACER_ADAMS and
 * FLOW_TRACER_ERK) against a third, independent one: classical fixed-step RK4 written here, with
 * n steps per interval of the force table (the table is linear in time between its samples, so
 * no step straddles a kink), whose own convergence (fourth order: 16 times closer per halving)
 * is checked first. Also the steady Stokeslet's closed-form paths with the explicit method. */
#include "flowtest.h"
#include "test.h"

#include <string.h>

/* Fixed-step RK4 through [tb->t0, tb->t0 + beats T], nsub steps per table interval: x [3P] in
 * and out. 0 or -1 (no memory). */
static int rk4(const flow_fluid *fl, const flow_table *tb, size_t P, double *x, int beats, int nsub)
{
    size_t n3 = 3 * P;
    double *w = malloc((5 * n3 + 6 * tb->M) * sizeof(double));
    if (!w)
        return -1;
    double *k1 = w, *k2 = k1 + n3, *k3 = k2 + n3, *k4 = k3 + n3, *xt = k4 + n3, *y = xt + n3,
           *f = y + 3 * tb->M;
    double dts = tb->T / (double)tb->ns, h = dts / nsub;
    size_t nint = (size_t)beats * tb->ns;
    for (size_t it = 0; it < nint; it++)
        for (int j = 0; j < nsub; j++) {
            double t0 = tb->t0 + (double)it * dts + j * h;
            /* the ends nudged inside the interval: the table is continuous, the nudge only keeps
             * each stage on the interval's own linear piece */
            flow_table_at(tb, t0 + 1e-12 * h, y, f);
            flow_velocity(fl, tb->M, y, f, P, x, k1);
            for (size_t i = 0; i < n3; i++)
                xt[i] = x[i] + 0.5 * h * k1[i];
            flow_table_at(tb, t0 + 0.5 * h, y, f);
            flow_velocity(fl, tb->M, y, f, P, xt, k2);
            for (size_t i = 0; i < n3; i++)
                xt[i] = x[i] + 0.5 * h * k2[i];
            flow_velocity(fl, tb->M, y, f, P, xt, k3);
            for (size_t i = 0; i < n3; i++)
                xt[i] = x[i] + h * k3[i];
            flow_table_at(tb, t0 + h * (1.0 - 1e-12), y, f);
            flow_velocity(fl, tb->M, y, f, P, xt, k4);
            for (size_t i = 0; i < n3; i++)
                x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    free(w);
    return 0;
}

enum { NP = 3, BEATS = 2 };
static const double seeds[3 * NP] = { 0.03, 0.05, 0.0, 0.08, -0.02, 0.005, 0.02, 0.1, -0.01 };

static void test_rig(void)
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
    /* the reference and its own convergence */
    double r4[3 * NP], r8[3 * NP], r16[3 * NP];
    memcpy(r4, seeds, sizeof r4);
    memcpy(r8, seeds, sizeof r8);
    memcpy(r16, seeds, sizeof r16);
    CHECK(rk4(&fl, &tb, NP, r4, BEATS, 4) == 0);
    CHECK(rk4(&fl, &tb, NP, r8, BEATS, 8) == 0);
    CHECK(rk4(&fl, &tb, NP, r16, BEATS, 16) == 0);
    double e4 = ft_maxdiff(r4, r8, 3 * NP), e8 = ft_maxdiff(r8, r16, 3 * NP);
    double moved = ft_maxdiff(r16, seeds, 3 * NP);
    printf("RK4 with 4, 8, 16 steps per table interval: differences %.2g, %.2g m (ratio %.1f: "
           "fourth order 16); the tracers moved up to %.3g m in %d beats\n",
           e4, e8, e4 / e8, moved, BEATS);
    CHECK(e4 / e8 > 8.0 && e4 / e8 < 32.0);
    CHECK(moved > 1e-3);
    /* the two integrators of flow_tracers against it, at two tolerances */
    double ts[2] = { tb.t0, tb.t0 + BEATS * tb.T };
    const int meth[2] = { FLOW_TRACER_ADAMS, FLOW_TRACER_ERK };
    const char *name[2] = { "Adams", "explicit RK" };
    double err[2][2];
    long steps[2][2];
    for (int a = 0; a < 2; a++)
        for (int k = 0; k < 2; k++) {
            double tol = k ? 1e-10 : 1e-7, xs[2 * 3 * NP];
            flow_tracer_opts o = { tol, tol * 1e-3, 0, 0, meth[a] };
            char msg[200];
            CHECK(flow_tracers(&fl, &tb, NP, seeds, 2, ts, xs, &o, msg, sizeof msg) == 0);
            err[a][k] = ft_maxdiff(xs + 3 * NP, r16, 3 * NP);
            steps[a][k] = o.steps;
        }
    for (int a = 0; a < 2; a++)
        printf("%s: %.2g m from RK4 at rtol 1e-7, %.2g m at rtol 1e-10 (%ld, %ld steps for %zu "
               "table intervals)\n",
               name[a], err[a][0], err[a][1], steps[a][0], steps[a][1], BEATS * tb.ns);
    /* the reference is good to about e8 / 15 */
    CHECK(e8 < 1e-2 * err[0][0]);
    CHECK(err[0][0] < 1e-3 * moved && err[1][0] < 1e-5 * moved);
    CHECK(err[0][1] < err[0][0]);
    CHECK(err[1][1] <= err[1][0]);
    CHECK(err[1][1] < 1e-8 * moved + e8);
    /* one step per interval at most twice over: the explicit method needs no restarts */
    CHECK(steps[1][0] < 2 * (long)(BEATS * tb.ns));
    flow_table_free(&tb);
    sim_model_free(&m);
}

/* The steady regularised Stokeslet along z: the paths keep rho^2 / sqrt(r^2 + eps^2) and their
 * azimuth (the closed form), with the explicit method. */
static void test_stokeslet_paths(void)
{
    flow_fluid fl = ft_free_fluid(0.1, 1.0);
    flow_table tb;
    CHECK(flow_table_alloc(&tb, 1, 1, 0.0, 1.0) == 0);
    tb.f[2] = 8 * FT_PI;
    enum { P = 4 };
    double x0[3 * P] = { 0.5, 0.0, -1.0, 0.0, 0.3, -0.2, 1.0, 1.0, 0.5, -0.2, 0.1, -3.0 };
    double ts[2] = { 0.0, 2.0 }, xs[2 * 3 * P];
    flow_tracer_opts o = { 1e-10, 1e-12, 0, 0, FLOW_TRACER_ERK };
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
    printf("steady Stokeslet, explicit RK: stream function kept to %.2g, azimuth to %.2g rad, "
           "every tracer moved >= %.3g (%ld steps)\n",
           worst_psi, worst_az, moved, o.steps);
    CHECK(moved > 0.5);
    CHECK(worst_psi < 1e-8);
    CHECK(worst_az < 1e-10);
    flow_table_free(&tb);
}

int main(void)
{
    test_stokeslet_paths();
    test_rig();
    return test_summary();
}
