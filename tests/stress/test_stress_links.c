/* Numerical stress of the N-link simulator: extreme but legal scenes through the scene API
 * (scene_parse -> validate -> scene_build -> sim_run), each under a step budget
 * (solver.max_steps) and a wall-clock guard. For each: no NaN or Inf in the state or the
 * reactions at any output sample, joints within their stops (events), the power balance
 * pointwise; the solver either succeeds or stops with a message and a finite partial state.
 * Cases: E_R 1e-6 .. 1e-1, E_L/E_R up to 1e6, eps down to 1e-3, N up to 1000, A = pi/2 and
 * beyond the rig's stops, the rig for 1000 periods (thousands of events; 100 under the
 * sanitizers), penalty stops, until_periodic, and a constant-speed sweep with true corners
 * (zero blend) fed through the measured-angle seam. */
#include "profile.h"
#include "scene.h"
#include "stress.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PI 3.14159265358979323846

typedef struct {
    sim_status status;
    sim_run_info info;
    sim_stats stats;
    stress_obs obs;
    char error[512];
} run_result;

/* Parse text with overrides, build and run; invariants checked at every sample. The scene
 * must be accepted (these are legal). Returns 0 when the run ended (either way) cleanly. */
static int run_scene(const char *name, const char *text, const char *const *sets, size_t nsets,
                     unsigned budget_s, run_result *r)
{
    memset(r, 0, sizeof *r);
    stress_begin(name, budget_s);
    char err[512];
    cJSON *t = scene_parse("stress.json", text, sets, nsets, err, sizeof err);
    CHECK(t != NULL);
    if (!t) {
        printf("  rejected: %s\n", err);
        stress_end();
        return -1;
    }
    sim_model m;
    scene_info info;
    int rc = scene_build(t, &m, &info);
    CHECK_EQ(rc, 0);
    cJSON_Delete(t);
    if (rc) {
        stress_end();
        return -1;
    }
    sim_data *d = sim_data_new(&m);
    CHECK(d != NULL);
    if (!d || stress_obs_init(&r->obs, &m)) {
        sim_data_free(d);
        sim_model_free(&m);
        stress_end();
        return -1;
    }
    sim_observer ob = { stress_sample, stress_end_period, &r->obs };
    r->status = sim_run(d, &ob, &r->info);
    sim_get_stats(d, &r->stats);
    snprintf(r->error, sizeof r->error, "%s", sim_data_error(d));
    /* the partial (or final) state is finite */
    const double *a = sim_alpha(d);
    int fin = isfinite(sim_time(d));
    for (size_t i = 0; i + 1 < m.fil.n_links; i++)
        fin &= isfinite(a[i]) != 0;
    CHECK(fin);
    CHECK(stress_obs_ok(&r->obs));
    if (r->status != SIM_OK) {
        /* a clean stop says why */
        CHECK(strlen(r->error) > 0);
        printf("  stopped: %s (t = %g, %d periods)\n", r->error, r->info.t_end,
               r->info.periods_run);
    }
    printf("  status %d, %d periods, %ld steps, %ld events, power balance worst %.1e, "
           "worst beyond a stop %.1e, %.2f s\n",
           (int)r->status, r->info.periods_run, r->stats.steps, r->stats.events, r->obs.worst_power,
           r->obs.worst_beyond, r->info.wall_s);
    sim_data_free(d);
    sim_model_free(&m);
    stress_end();
    return 0;
}

static void finish(run_result *r)
{
    stress_obs_free(&r->obs);
}

static const char paper[] =
    "{\"filament\":{\"links\":20,\"stiffness\":{\"law\":\"uniform\",\"E\":1e-3}},"
    "\"solver\":{\"rtol\":1e-6,\"atol\":1e-8,\"max_steps\":20000},"
    "\"run\":{\"periods\":1,\"samples_per_period\":50}}";

static void stiffness_extremes(void)
{
    run_result r;
    /* floppy (Sp = 31) and stiff (Sp = 1.8) uniform filaments: must succeed */
    const char *soft[] = { "filament.stiffness.E=1e-6" };
    run_scene("uniform E = 1e-6, N = 20", paper, soft, 1, 30, &r);
    CHECK_EQ(r.status, SIM_OK);
    finish(&r);
    const char *stiff[] = { "filament.stiffness.E=1e-1", "run.periods=2" };
    run_scene("uniform E = 1e-1, N = 20", paper, stiff, 2, 30, &r);
    CHECK_EQ(r.status, SIM_OK);
    finish(&r);
    /* E_L/E_R = 1e6, secant and tangent, eps 0.1 and 1e-3: success or a clean stop */
    const char *s6[] = { "filament.stiffness.law=tanh-secant", "filament.stiffness.E=null",
                         "filament.stiffness.E_L=1", "filament.stiffness.E_R=1e-6",
                         "filament.links=10" };
    run_scene("secant E_L/E_R = 1e6, N = 10", paper, s6, 5, 60, &r);
    finish(&r);
    const char *t6[] = { "filament.stiffness.law=tanh-tangent",
                         "filament.stiffness.E_L=1e-1",
                         "filament.stiffness.E_R=1e-7",
                         "filament.stiffness.eps=1e-3",
                         "filament.links=10",
                         "filament.stiffness.E=null" };
    run_scene("tangent E_L/E_R = 1e6, eps = 1e-3, N = 10", paper, t6, 6, 60, &r);
    finish(&r);
    /* a whole object through --set (replaces the default object) */
    const char *s3[] = {
        "filament.stiffness={\"law\":\"tanh-secant\",\"E_L\":1,\"E_R\":1e-3,\"eps\":1e-3}"
    };
    run_scene("secant E_L/E_R = 1e3, eps = 1e-3, N = 20", paper, s3, 1, 60, &r);
    finish(&r);
    /* the paper's Fig. 4d filament: A = pi/2, N = 40, E_L/E_R = 1000 */
    const char *f4[] = { "filament.links=40", "filament.stiffness.law=tanh-secant",
                         "filament.stiffness.E_L=2", "filament.stiffness.E_R=2e-3",
                         "filament.stiffness.E=null" };
    run_scene("secant E_L/E_R = 1e3, N = 40, A = pi/2", paper, f4, 5, 60, &r);
    CHECK_EQ(r.status, SIM_OK);
    finish(&r);
}

static void many_links(void)
{
    run_result r;
    char n[64], p[64];
    snprintf(n, sizeof n, "filament.links=%d", stress_scale(1000, 200));
    /* one period (a fraction of one is refused; ceil(fraction) ran one before) */
    snprintf(p, sizeof p, "run.periods=1");
    const char *s[] = { n, p, "solver.linear=elastic", "run.samples_per_period=200" };
    run_scene("uniform E = 1e-3, N = 1000 (200 sanitized), elastic", paper, s, 4, 60, &r);
    CHECK_EQ(r.status, SIM_OK);
    finish(&r);
    const char *s2[] = { n,
                         p,
                         "solver.linear=elastic",
                         "run.samples_per_period=200",
                         "filament.stiffness.law=tanh-tangent",
                         "filament.stiffness.E_L=1e-2",
                         "filament.stiffness.E_R=1e-3",
                         "filament.stiffness.E=null" };
    run_scene("tangent E_L/E_R = 10, N = 1000 (200 sanitized), elastic", paper, s2, 8, 60, &r);
    CHECK_EQ(r.status, SIM_OK);
    finish(&r);
}

static void rig(void)
{
    char *text = test_read_file(CILIUM_SOURCE_DIR "/scenes/rig.json", NULL);
    CHECK(text != NULL);
    if (!text)
        return;
    run_result r;
    /* 1000 periods of the rig with free hinges: thousands of limit events, periodic */
    char per[64];
    snprintf(per, sizeof per, "run.periods=%d", stress_scale(1000, 100));
    const char *s[] = { per, "run.samples_per_period=20", "outputs=[]" };
    run_scene("rig, free hinges, 1000 periods (100 sanitized)", text, s, 3, 60, &r);
    CHECK_EQ(r.status, SIM_OK);
    CHECK(r.stats.events >= 4L * r.info.periods_run); /* every hinge locks and unlocks */
    /* periodic: the last two period ends agree (a free-hinge beat repeats exactly) */
    double diff = 0;
    for (size_t i = 0; i < r.obs.nj; i++)
        diff = fmax(diff, fabs(r.obs.period_end[i] - r.obs.period_end[r.obs.nj + i]));
    printf("  last two period ends differ by %.2e rad\n", diff);
    CHECK(diff < 1e-5);
    finish(&r);

    /* driven beyond the stops: amplitude 2.5 rad > pi/2 (rig) */
    const char *b[] = { "actuation.amplitude=2.5", "run.periods=5" };
    run_scene("rig, A = 2.5 rad", text, b, 2, 30, &r);
    CHECK_EQ(r.status, SIM_OK);
    finish(&r);
    const char *b2[] = { "actuation.amplitude=3.1", "run.periods=5", "actuation.centre=1" };
    run_scene("rig, A = 3.1 rad about centre 1 rad", text, b2, 3, 30, &r);
    CHECK_EQ(r.status, SIM_OK);
    finish(&r);

    /* penalty stops: the power balance holds with the penalty moments included */
    const char *pen[] = { "filament.limits.method=penalty", "filament.limits.stiffness=1",
                          "run.periods=5" };
    run_scene("rig, penalty stops", text, pen, 3, 30, &r);
    CHECK_EQ(r.status, SIM_OK);
    finish(&r);

    /* until_periodic stops once periodic, and the last two period ends then agree */
    const char *up[] = { "run.periods=50", "run.until_periodic=true", "run.periodic_tol=1e-7",
                         "run.samples_per_period=50" };
    run_scene("rig, until_periodic", text, up, 4, 30, &r);
    CHECK_EQ(r.status, SIM_OK);
    CHECK(r.info.stopped_periodic);
    CHECK(r.info.periods_run < 50);
    diff = 0;
    double sc = 0;
    for (size_t i = 0; i < r.obs.nj; i++) {
        diff = fmax(diff, fabs(r.obs.period_end[i] - r.obs.period_end[r.obs.nj + i]));
        sc = fmax(sc, fabs(r.obs.period_end[r.obs.nj + i]));
    }
    printf("  stopped after %d periods; period ends differ by %.2e (relative)\n",
           r.info.periods_run, diff / sc);
    CHECK(diff <= 1e-7 * sc * 10);
    finish(&r);

    /* a stiff limited paper filament that hits its stops often (events at N = 20) */
    const char *lim[] = { "filament.limits={\"min_deg\":-5,\"max_deg\":5}",
                          "filament.stiffness.E=1e-4", "run.periods=2" };
    run_scene("N = 20, E = 1e-4, stops at +-5 degrees (events)", paper, lim, 3, 60, &r);
    printf("  %ld events\n", r.stats.events);
    finish(&r);
    free(text);
}

/* The rig driven by a constant-speed sweep (common/profile) through the measured-angle seam,
 * with zero blend time: the rate reverses instantly, a true corner, at every turn. */
static void sweep_corners(void)
{
    char *text = test_read_file(CILIUM_SOURCE_DIR "/scenes/rig.json", NULL);
    if (!text)
        return;
    for (int blend_case = 0; blend_case < 2; blend_case++) {
        stress_begin(blend_case ? "rig, sweep with 2 s blends" : "rig, sweep with zero blend", 30);
        char err[512];
        cJSON *t = scene_parse("rig.json", text, NULL, 0, err, sizeof err);
        CHECK(t != NULL);
        sim_model m;
        scene_info info;
        if (!t || scene_build(t, &m, &info)) {
            cJSON_Delete(t);
            stress_end();
            break;
        }
        cJSON_Delete(t);
        profile_params pp;
        memset(&pp, 0, sizeof pp);
        pp.kind = PROFILE_SWEEP;
        pp.min_angle = -INFINITY;
        pp.max_angle = INFINITY;
        pp.sweep.from = -PI / 2;
        pp.sweep.to = PI / 2;
        pp.sweep.speed = 5 * PI / 180 * 10; /* 50 deg/s: a half sweep in 3.6 s */
        pp.sweep.blend = blend_case ? 2.0 : 0.0;
        pp.sweep.half_sweeps = 0;
        CHECK_EQ(profile_check(&pp, NULL), PROFILE_OK);
        sim_data *d = sim_data_new(&m);
        stress_obs o;
        if (!d || stress_obs_init(&o, &m)) {
            sim_data_free(d);
            sim_model_free(&m);
            stress_end();
            break;
        }
        double a0, r0;
        profile_eval(&pp, 0.0, &a0, &r0);
        double meas0[2] = { a0, r0 };
        (void)meas0;
        sim_status st = sim_reset(d, 0.0, NULL);
        double dt = 0.01, tend = 4 * 3.6 + 1.0;
        int steps = 0;
        for (double tt = dt; st == SIM_OK && tt <= tend + 1e-9; tt += dt, steps++) {
            double meas[2];
            profile_eval(&pp, tt, &meas[0], &meas[1]);
            sim_step1(d, tt, meas);
            st = sim_step2(d, tt);
            if (st == SIM_OK)
                stress_check_state(&o, d);
        }
        sim_stats ss;
        sim_get_stats(d, &ss);
        if (st != SIM_OK)
            printf("  stopped: %s\n", sim_data_error(d));
        CHECK_EQ(st, SIM_OK);
        CHECK(stress_obs_ok(&o));
        printf("  %d ticks, %ld steps, %ld events, power balance worst %.1e\n", steps, ss.steps,
               ss.events, o.worst_power);
        CHECK(ss.events >= 3); /* the hinges switch at each turn */
        stress_obs_free(&o);
        sim_data_free(d);
        sim_model_free(&m);
        stress_end();
    }
    free(text);
}

int main(void)
{
    /* CILIUM_STRESS_SCENE=FILE: run that one scene (e.g. one printed by test_stress_random) */
    const char *one = getenv("CILIUM_STRESS_SCENE");
    if (one && *one) {
        char *text = test_read_file(one, NULL);
        run_result r;
        run_scene(one, text ? text : "", NULL, 0, 60, &r);
        finish(&r);
        free(text);
        return test_summary();
    }
    printf("stress (links)%s\n", STRESS_SANITIZED ? ": sanitized build, scaled down" : "");
    stiffness_extremes();
    many_links();
    rig();
    sweep_corners();
    return test_summary();
}
