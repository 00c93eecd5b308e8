/* Numerical stress of the beam solver through the scene API (scene_parse -> scene_build_beam
 * -> beam_run): extreme stiffnesses (E 1e-6 .. 1e-1), E_L/E_R up to 1e6 with eps down to 1e-3
 * (the secant law deep in its ill-posed regime), both orders, a large amplitude. For each: the
 * run succeeds or fails with a message; every number it returns is finite (envelope, mean,
 * tip series, curvature range; the decay length finite or NAN when the fit is undefined), and
 * nothing hangs (wall-clock guard, and the step budget solver.max_steps: a run that exceeds
 * it stops with CVODE's reason). */
#include "beam.h"
#include "scene.h"
#include "stress.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static int all_finite(const double *v, size_t n)
{
    for (size_t i = 0; v && i < n; i++)
        if (!isfinite(v[i]))
            return 0;
    return 1;
}

/* Returns 0 (ran), 1 (failed cleanly), -1 (bad). */
static int run_beam(const char *name, const char *const *sets, size_t nsets, unsigned budget)
{
    stress_begin(name, budget);
    static const char base[] = "{\"model\":\"beam\",\"filament\":{\"grid\":41},"
                               "\"run\":{\"periods\":1,\"samples_per_period\":50},"
                               "\"outputs\":[\"tip\",\"envelope\",\"decay_length\"]}";
    char err[512];
    cJSON *t = scene_parse("beam.json", base, sets, nsets, err, sizeof err);
    CHECK(t != NULL);
    if (!t) {
        printf("  rejected: %s\n", err);
        stress_end();
        return -1;
    }
    beam_params p;
    beam_params_default(&p);
    int rc = scene_build_beam(t, &p, err, sizeof err);
    cJSON_Delete(t);
    CHECK_EQ(rc, 0);
    if (rc) {
        printf("  rejected: %s\n", err);
        stress_end();
        return -1;
    }
    beam_result r;
    memset(&r, 0, sizeof r);
    rc = beam_run(&p, NULL, &r, err, sizeof err);
    if (rc) {
        CHECK(strlen(err) > 0);
        printf("  failed cleanly: %s\n", err);
    } else {
        CHECK(all_finite(r.envelope, r.nx));
        CHECK(all_finite(r.mean, r.nx));
        CHECK(all_finite(r.tip_y, r.ntip));
        CHECK(isfinite(r.kappa_min) && isfinite(r.kappa_max));
        CHECK(isfinite(r.tip_amplitude));
        CHECK(isfinite(r.decay_length) || isnan(r.decay_length));
        CHECK(!isinf(r.decay_length_l2));
        printf("  ok: %d periods, %ld steps, tip amplitude %.4g, l %.4g, kappa in [%.3g, %.3g], "
               "%.2f s\n",
               r.periods_run, r.steps, r.tip_amplitude, r.decay_length_l2, r.kappa_min, r.kappa_max,
               r.wall_s);
    }
    beam_result_free(&r);
    stress_end();
    return rc ? 1 : 0;
}

int main(void)
{
    printf("stress (beam)%s\n", STRESS_SANITIZED ? ": sanitized build, scaled down" : "");
    const char *e6[] = { "filament.stiffness.E=1e-6" };
    CHECK_EQ(run_beam("uniform E = 1e-6", e6, 1, 30), 0);
    const char *e1[] = { "filament.stiffness.E=1e-1", "run.periods=2" };
    CHECK_EQ(run_beam("uniform E = 1e-1", e1, 2, 30), 0);
    const char *s3[] = { "filament.stiffness.law=tanh-secant", "filament.stiffness.E_L=1e-1",
                         "filament.stiffness.E_R=1e-4" };
    run_beam("secant E_L/E_R = 1e3 (ill-posed)", s3, 3, 60);
    const char *t6[] = { "filament.stiffness.law=tanh-tangent", "filament.stiffness.E_L=1",
                         "filament.stiffness.E_R=1e-6", "filament.stiffness.eps=1e-3" };
    run_beam("tangent E_L/E_R = 1e6, eps = 1e-3", t6, 4, 60);
    const char *s6[] = { "filament.stiffness.law=tanh-secant", "filament.stiffness.E_L=1",
                         "filament.stiffness.E_R=1e-6", "filament.stiffness.eps=1e-3",
                         "filament.order=4" };
    run_beam("secant E_L/E_R = 1e6, eps = 1e-3, order 4", s6, 5, 60);
    const char *big[] = { "actuation.amplitude=1.5", "filament.order=4" };
    CHECK_EQ(run_beam("uniform, A = 1.5 (far outside small amplitude)", big, 2, 30), 0);
    const char *up[] = { "run.until_periodic=true", "run.periods=200", "run.periodic_tol=1e-6",
                         "filament.stiffness.E=1e-1" };
    CHECK_EQ(run_beam("uniform E = 1e-1, until_periodic", up, 4, 60), 0);
    /* the step budget: the E_L/E_R = 10 beam takes ~16 steps per output interval (50 a
     * period), so 5 must stop it with a message in the first period (the last period is
     * stepped one step at a time for the observers), and the default budget must not */
    const char *bud[] = { "filament.stiffness.law=tanh-secant", "filament.stiffness.E_L=1e-3",
                          "filament.stiffness.E_R=1e-4", "run.periods=2", "solver.max_steps=5" };
    CHECK_EQ(run_beam("secant E_L/E_R = 10, solver.max_steps = 5", bud, 5, 30), 1);
    CHECK_EQ(run_beam("secant E_L/E_R = 10, default step budget", bud, 4, 30), 0);
    return test_summary();
}
