/* test_flow: the flow of regularised forces (sim/flow.h). Checks against independent truths:
 * a single Stokeslet against the singular Stokeslet far away (second order in eps / r) and
 * its exact value at its centre; no slip on a tilted wall; no normal flow and no shear on a
 * free surface; one filament's forces sum to the pin force and their moment to the actuator
 * torque of the filament solve (rft and stokeslets, at every sample of a period); the
 * period-averaged flow of the rig far away against a Stokeslet of its mean force (1/r
 * approach, free space) and a faster decay above a wall. */
#include "flowtest.h"
#include "test.h"

#include <string.h>

static void test_single(void)
{
    double mu = 1.3, eps = 0.01, F[3] = { 0.3, -0.7, 0.2 }, y[3] = { 0.1, 0.2, -0.3 };
    flow_fluid fl = ft_free_fluid(eps, mu);
    double err[2];
    double dir[3] = { 0.48, 0.6, 0.64 };
    for (int k = 0; k < 2; k++) {
        double r = k ? 100 * eps : 10 * eps, x[3], u[3];
        for (int i = 0; i < 3; i++)
            x[i] = y[i] + r * dir[i];
        flow_velocity(&fl, 1, y, F, 1, x, u);
        /* the singular Stokeslet F/(8 pi mu) (I/r + r r^T / r^3) */
        double fr = (F[0] * dir[0] + F[1] * dir[1] + F[2] * dir[2]), e = 0.0, s = 0.0;
        for (int i = 0; i < 3; i++) {
            double us = (F[i] + fr * dir[i]) / (8 * FT_PI * mu * r);
            e = fmax(e, fabs(u[i] - us));
            s = fmax(s, fabs(us));
        }
        err[k] = e / s;
    }
    double order = log10(err[0] / err[1]);
    printf("single Stokeslet vs singular: rel err %.3g at 10 eps, %.3g at 100 eps (order %.2f)\n",
           err[0], err[1], order);
    CHECK(err[1] < 1e-3);
    CHECK(order > 1.9 && order < 2.1);
    double u0[3];
    flow_velocity(&fl, 1, y, F, 1, y, u0);
    for (int i = 0; i < 3; i++)
        CHECK_NEAR(u0[i], F[i] / (4 * FT_PI * mu * eps), 1e-14 * fabs(F[i]) / (mu * eps));
}

static void test_boundaries(void)
{
    double p[3] = { 0.2, -0.1, 0.05 }, n[3] = { 0.3, 1.0, -0.4 };
    flow_fluid fl = ft_free_fluid(0.05, 1.0);
    hydro_wall_plane(&fl.plane, p, n);
    const double *nn = fl.plane.n;
    /* forces above the plane */
    enum { M = 5 };
    double y[3 * M], f[3 * M];
    unsigned seed = 7;
    for (int k = 0; k < 3 * M; k++) {
        seed = seed * 1664525u + 1013904223u;
        double r = (double)(seed >> 8) / 16777216.0;
        f[k] = r - 0.5;
        y[k] = p[k % 3] + 0.6 * r;
    }
    for (int k = 0; k < M; k++) /* lift each point well above the plane */
        for (int i = 0; i < 3; i++)
            y[3 * k + i] += (0.1 + 0.05 * k) * nn[i];
    /* points on the plane: in-plane directions t1, t2 */
    double t1[3] = { nn[1], -nn[0], 0.0 }, l = hypot(t1[0], t1[1]);
    t1[0] /= l, t1[1] /= l;
    double t2[3] = { nn[1] * t1[2] - nn[2] * t1[1], nn[2] * t1[0] - nn[0] * t1[2],
                     nn[0] * t1[1] - nn[1] * t1[0] };
    double worst_wall = 0.0, scale = 0.0, worst_un = 0.0, worst_shear = 0.0, grad = 0.0;
    for (int q = 0; q < 25; q++) {
        double a = -1.0 + 0.5 * (q % 5), b = -1.0 + 0.5 * (q / 5), x[3], u[3];
        for (int i = 0; i < 3; i++)
            x[i] = p[i] + a * t1[i] + b * t2[i];
        fl.kind = FLOW_B_WALL;
        flow_velocity(&fl, M, y, f, 1, x, u);
        worst_wall = fmax(worst_wall, fabs(u[0]) + fabs(u[1]) + fabs(u[2]));
        fl.kind = FLOW_B_NONE;
        flow_velocity(&fl, M, y, f, 1, x, u);
        scale = fmax(scale, fabs(u[0]) + fabs(u[1]) + fabs(u[2]));
        /* free surface: u.n = 0 and d(u.t)/dn = 0 (central differences across it) */
        fl.kind = FLOW_B_FREE;
        flow_velocity(&fl, M, y, f, 1, x, u);
        worst_un = fmax(worst_un, fabs(u[0] * nn[0] + u[1] * nn[1] + u[2] * nn[2]));
        double hh = 1e-5, xp[3], xm[3], up[3], um[3];
        for (int i = 0; i < 3; i++) {
            xp[i] = x[i] + hh * nn[i];
            xm[i] = x[i] - hh * nn[i];
        }
        flow_velocity(&fl, M, y, f, 1, xp, up);
        flow_velocity(&fl, M, y, f, 1, xm, um);
        for (int c = 0; c < 2; c++) {
            const double *t = c ? t2 : t1;
            double dp = up[0] * t[0] + up[1] * t[1] + up[2] * t[2];
            double dm = um[0] * t[0] + um[1] * t[1] + um[2] * t[2];
            worst_shear = fmax(worst_shear, fabs(dp - dm) / (2 * hh));
        }
        /* the gradient scale: the same difference in free space */
        fl.kind = FLOW_B_NONE;
        flow_velocity(&fl, M, y, f, 1, xp, up);
        flow_velocity(&fl, M, y, f, 1, xm, um);
        grad = fmax(grad, fabs(up[0] - um[0]) / (2 * hh));
    }
    printf("wall: |u| <= %.2g on it (free space %.3g); free surface: |u.n| <= %.2g, shear %.2g "
           "(gradients %.3g)\n",
           worst_wall, scale, worst_un, worst_shear, grad);
    CHECK(scale > 0.01);
    CHECK(worst_wall < 1e-14 * scale);
    CHECK(worst_un < 1e-14 * scale);
    CHECK(worst_shear < 1e-6 * grad);
}

/* Sum of the forces = F_pin, their moment about the base = M_act, at every sample of a
 * period (the worst moment error relative to max |M_act| returned). */
static double fil_forces(int stokeslets, int sub)
{
    const char *ov[] = { "fluid.model=stokeslets", "fluid.coefficients=null" };
    sim_model m;
    if (!CHECK(ft_model(&m, ov, stokeslets ? 2 : 0) == 0))
        return NAN;
    sim_data *d = sim_data_new(&m);
    CHECK(sim_reset(d, 0.0, NULL) == SIM_OK);
    size_t N = m.fil.n_links, P = flow_fil_points(&m, 0.002, sub);
    double *y = malloc(6 * P * sizeof(double)), *f = y + 3 * P, *da = malloc(N * sizeof(double));
    double worst_f = 0.0, worst_m = 0.0, fs = 0.0, ms = 0.0;
    for (int k = 1; k <= 20; k++) {
        double t = k * m.drive.period / 20;
        sim_step1(d, t, NULL);
        if (!CHECK(sim_step2(d, t) == SIM_OK))
            break;
        fil_out out = { da, NULL, NULL, { 0, 0 }, 0, 0, 0, 1 };
        sim_solve_now(d, &out);
        double th, dth;
        sim_base(d, &th, &dth);
        char err[200];
        CHECK(flow_fil_forces(&m, 0.002, sub, th, dth, sim_alpha(d), sim_modes(d), y, f, err,
                              sizeof err) == 0);
        double F[2] = { 0, 0 }, Mz = 0.0;
        for (size_t p = 0; p < P; p++) {
            F[0] += f[3 * p];
            F[1] += f[3 * p + 1];
            Mz += y[3 * p] * f[3 * p + 1] - y[3 * p + 1] * f[3 * p];
            CHECK(f[3 * p + 2] == 0.0 && y[3 * p + 2] == 0.0);
        }
        worst_f = fmax(worst_f, hypot(F[0] - out.F_pin[0], F[1] - out.F_pin[1]));
        worst_m = fmax(worst_m, fabs(Mz - out.M_act));
        fs = fmax(fs, hypot(out.F_pin[0], out.F_pin[1]));
        ms = fmax(ms, fabs(out.M_act));
    }
    printf("%s forces, %zu points: |sum f - F_pin| <= %.2g (of %.3g N), |moment - M_act| <= "
           "%.2g (of %.3g N m)\n",
           stokeslets ? "stokeslets" : "rft", P, worst_f, fs, worst_m, ms);
    CHECK(fs > 0 && worst_f < 1e-12 * fs);
    CHECK(ms > 0);
    free(y);
    free(da);
    sim_data_free(d);
    sim_model_free(&m);
    return worst_m / ms;
}

static void test_fil_forces(void)
{
    /* Stokeslets: the cells' constant densities, evenly spread: the moment is exact */
    CHECK(fil_forces(1, 1) < 1e-12);
    CHECK(fil_forces(1, 3) < 1e-12);
    /* rft: a linear density at midpoints: the moment is second order in the spacing */
    double e1 = fil_forces(0, 1), e2 = fil_forces(0, 2);
    printf("rft moment: rel err %.3g, %.3g (order %.2f)\n", e1, e2, log2(e1 / e2));
    CHECK(e2 < 1e-3);
    CHECK(log2(e1 / e2) > 1.9 && log2(e1 / e2) < 2.1);
}

/* The period-averaged velocity far away: free space, a Stokeslet of the mean force (1/r
 * approach); above a wall, a faster decay. */
static void test_far_field(void)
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
    flow_fluid fl = ft_free_fluid(m.hydro.eps, m.hydro.mu);
    double Fm[3] = { 0, 0, 0 };
    for (size_t j = 0; j < tb.ns; j++)
        for (size_t k = 0; k < tb.M; k++)
            for (int i = 0; i < 3; i++)
                Fm[i] += tb.f[j * 3 * tb.M + 3 * k + i] / (double)tb.ns;
    double L = 0.06, dir[3] = { 0.6, 0.0, 0.8 }, rel[3];
    for (int k = 0; k < 3; k++) {
        double R = L * 10 * pow(2.0, k), x[3] = { R * dir[0], R * dir[1], R * dir[2] }, u[3];
        flow_mean_velocity(&fl, &tb, 1, x, u);
        double fr = Fm[0] * dir[0] + Fm[1] * dir[1] + Fm[2] * dir[2], e = 0, s = 0;
        for (int i = 0; i < 3; i++) {
            double us = (Fm[i] + fr * dir[i]) / (8 * FT_PI * m.hydro.mu * R);
            e += (u[i] - us) * (u[i] - us);
            s += us * us;
        }
        rel[k] = sqrt(e / s);
    }
    printf("far field vs Stokeslet of the mean force (%.3g, %.3g) N: rel diff %.3g, %.3g, %.3g at "
           "10, 20, 40 L\n",
           Fm[0], Fm[1], rel[0], rel[1], rel[2]);
    CHECK(rel[2] < 0.05);
    CHECK(rel[1] / rel[2] > 1.7 && rel[1] / rel[2] < 2.3); /* the 1/r approach */
    flow_table_free(&tb);
    sim_model_free(&m);

    /* above a wall (2 mm below the base, the beat centred on its normal): along the wall at
     * 45 degrees from it the mean flow decays faster than 1/r */
    static const char wall[] = "fluid.wall={\"point\":[0,-0.002],\"normal\":[0,1]}";
    const char *ow[] = { "fluid.model=stokeslets", "fluid.coefficients=null", wall,
                         "actuation.centre=1.5707963267948966", "actuation.amplitude=1.2" };
    if (!CHECK(ft_model(&m, ow, 5) == 0))
        return;
    if (!CHECK(ft_record(&m, m.hydro.eps, 1, &tb) == 0)) {
        sim_model_free(&m);
        return;
    }
    fl.kind = FLOW_B_WALL;
    fl.plane = m.hydro.wall;
    double mag[3];
    for (int k = 0; k < 3; k++) {
        double R = L * 10 * pow(2.0, k), s = R / sqrt(2.0);
        double x[3] = { s, s - 0.002, 0.0 }, u[3];
        flow_mean_velocity(&fl, &tb, 1, x, u);
        mag[k] = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    }
    double p1 = log2(mag[0] / mag[1]), p2 = log2(mag[1] / mag[2]);
    printf("wall: mean |u| decays like r^-%.2f, r^-%.2f (10 to 20 L, 20 to 40 L)\n", p1, p2);
    CHECK(p2 > 1.8);
    flow_table_free(&tb);
    sim_model_free(&m);
}

/* flow_velocity's inline free-space and free-surface sums against flow_kernel's matrices. */
static void test_fast_sum(void)
{
    enum { M = 7, P = 5 };
    double y[3 * M], f[3 * M], x[3 * P], u[3 * P];
    unsigned seed = 11;
    for (int k = 0; k < 3 * M; k++) {
        seed = seed * 1664525u + 1013904223u;
        y[k] = (double)(seed >> 8) / 16777216.0 + 0.2;
        seed = seed * 1664525u + 1013904223u;
        f[k] = (double)(seed >> 8) / 16777216.0 - 0.5;
    }
    for (int k = 0; k < 3 * P; k++) {
        seed = seed * 1664525u + 1013904223u;
        x[k] = 2.0 * (double)(seed >> 8) / 16777216.0;
    }
    flow_fluid fl = ft_free_fluid(0.07, 0.9);
    double p0[3] = { 0, 0, 0 }, n0[3] = { 0.1, 0.2, 1.0 };
    hydro_wall_plane(&fl.plane, p0, n0);
    double worst = 0.0;
    for (int kind = 0; kind < 2; kind++) {
        fl.kind = kind ? FLOW_B_FREE : FLOW_B_NONE;
        flow_velocity(&fl, M, y, f, P, x, u);
        for (int p = 0; p < P; p++) {
            double e[3] = { 0, 0, 0 }, S[9];
            for (int k = 0; k < M; k++) {
                flow_kernel(&fl, x + 3 * p, y + 3 * k, S);
                for (int i = 0; i < 3; i++)
                    for (int j = 0; j < 3; j++)
                        e[i] += S[3 * i + j] * f[3 * k + j];
            }
            for (int i = 0; i < 3; i++)
                worst = fmax(worst, fabs(u[3 * p + i] - e[i]) / (fabs(e[i]) + 1e-3));
        }
    }
    printf("inline sums vs the kernel's matrices: rel diff %.2g\n", worst);
    CHECK(worst < 1e-13);
}

int main(void)
{
    test_single();
    test_fast_sum();
    test_boundaries();
    test_fil_forces();
    test_far_field();
    return test_summary();
}
