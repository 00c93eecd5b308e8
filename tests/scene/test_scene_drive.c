/* test_scene_drive.c: a scene can use every common/profile drive.
 * - sweep: the paper's rig drive (scenes/rig-sweep.json, 180 degrees at 5 degrees per second)
 *   loads with its period, two half sweeps plus blends, and runs; the base angle the run sees
 *   is profile_eval's (an independent evaluation of the same profile).
 * - sampled: the rig's sine written as samples into a CSV runs to the sine's tip path within
 *   the cubic Hermite's error, which falls at its order as the samples are refined (a second
 *   method: the analytic sine).
 * - bad drives are refused with the key path and, for a file, FILE:LINE. */
#include "scene.h"
#include "test.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define PI 3.14159265358979323846

static const char rig_sine[] =
    "{\"units\":\"si\",\"filament\":{\"link_lengths\":[0.012,0.016,0.016,0.016],"
    "\"radius\":0.002,\"stiffness\":{\"law\":\"hinge\",\"E\":0},\"limits\":{\"min_deg\":-90,"
    "\"max_deg\":0}},\"fluid\":{\"viscosity\":1.4},\"actuation\":{\"period\":10},"
    "\"solver\":{\"rtol\":1e-11,\"atol\":1e-13},"
    "\"run\":{\"periods\":1,\"samples_per_period\":50}}";

/* The tip path of one period of a tree's model at 50 samples: x, y [51]. 0 on success. */
static int tip_path(const cJSON *t, double *x, double *y, sim_model *keep)
{
    sim_model m;
    scene_info info;
    if (scene_build(t, &m, &info))
        return -1;
    sim_data *d = sim_data_new(&m);
    int rc = d ? 0 : -1;
    size_t N = m.fil.n_links;
    double px[64], py[64];
    if (!rc && sim_reset(d, 0.0, NULL) != SIM_OK)
        rc = -1;
    for (int s = 0; s <= 50 && !rc; s++) {
        double tt = s * m.drive.period / 50;
        if (s) {
            sim_step1(d, tt, NULL);
            if (sim_step2(d, tt) != SIM_OK)
                rc = -1;
        }
        double th, dth;
        sim_base(d, &th, &dth);
        fil_positions(&m.fil, th, sim_alpha(d), px, py);
        x[s] = px[N];
        y[s] = py[N];
    }
    sim_data_free(d);
    if (keep)
        *keep = m;
    else
        sim_model_free(&m);
    return rc;
}

static void sweep(void)
{
    char err[512];
    cJSON *t = scene_load(CILIUM_SOURCE_DIR "/scenes/rig-sweep.json", NULL, 0, err, sizeof err);
    CHECK(t != NULL);
    if (!t) {
        fprintf(stderr, "%s\n", err);
        return;
    }
    sim_model m;
    scene_info info;
    CHECK(scene_build(t, &m, &info) == 0);
    /* 180 degrees at 5 deg/s: 36 s a half sweep, plus half of each 2 s blend */
    CHECK_NEAR(m.drive.period, 2.0 * (36.0 + 1.0), 1e-9);
    profile_params p = profile_sine_default(0.0, 1.0);
    p.kind = PROFILE_SWEEP;
    p.sweep.from = -PI / 2;
    p.sweep.to = PI / 2;
    p.sweep.speed = 5.0 * PI / 180.0;
    p.sweep.blend = 2.0;
    double worst = 0.0;
    for (int k = 0; k <= 148; k++) {
        double a, r, b, q;
        sim_drive_eval(&m.drive, 0.5 * k, &a, &r);
        profile_eval(&p, 0.5 * k, &b, &q);
        worst = fmax(worst, fmax(fabs(a - b), fabs(r - q)));
    }
    printf("  sweep: period %.6g s, base angle and rate as profile_eval's to %.1e\n",
           m.drive.period, worst);
    CHECK(worst == 0.0);
    sim_model_free(&m);
    cJSON_Delete(t);
    /* bad sweeps */
    const char *same[] = { "actuation.to=-1.5707963267948966" };
    t = scene_load(CILIUM_SOURCE_DIR "/scenes/rig-sweep.json", same, 1, err, sizeof err);
    CHECK(!t && strstr(err, "actuation.to: must differ"));
    const char *blend[] = { "actuation.blend=100" };
    t = scene_load(CILIUM_SOURCE_DIR "/scenes/rig-sweep.json", blend, 1, err, sizeof err);
    CHECK(!t && strstr(err, "actuation.blend: must be at most"));
    const char *amp[] = { "actuation.amplitude=1" };
    t = scene_load(CILIUM_SOURCE_DIR "/scenes/rig-sweep.json", amp, 1, err, sizeof err);
    CHECK(!t && strstr(err, "actuation.amplitude: not used by this scene: only for profile sine"));
    const char *nospeed[] = { "actuation.speed=null" };
    t = scene_load(CILIUM_SOURCE_DIR "/scenes/rig-sweep.json", nospeed, 1, err, sizeof err);
    CHECK(!t && strstr(err, "actuation.speed: missing"));
}

/* Write the rig's sine (A = pi/2, T = 10 s) as n + 1 samples over one period. */
static void write_sine(const char *path, int n)
{
    FILE *f = fopen(path, "w");
    if (!f)
        return;
    fprintf(f, "t,angle\n");
    for (int k = 0; k <= n; k++) {
        double t = 10.0 * k / n;
        fprintf(f, "%.17g,%.17g\n", t, PI / 2 * sin(2 * PI * t / 10.0));
    }
    fclose(f);
}

static void sampled(void)
{
    char err[512], dir[] = "/tmp/cilium_drive_XXXXXX";
    CHECK(mkdtemp(dir) != NULL);
    double xs[51], ys[51], x[51], y[51];
    cJSON *t = scene_parse("sine.json", rig_sine, NULL, 0, err, sizeof err);
    CHECK(t && tip_path(t, xs, ys, NULL) == 0);
    cJSON_Delete(t);
    double prev = 0.0;
    for (int n = 25; n <= 100; n *= 2) {
        char path[256], set[300];
        snprintf(path, sizeof path, "%s/sine%d.csv", dir, n);
        write_sine(path, n);
        snprintf(set, sizeof set, "actuation={\"profile\":\"sampled\",\"file\":\"%s\"}", path);
        const char *sets[] = { set };
        t = scene_parse("sampled.json", rig_sine, sets, 1, err, sizeof err);
        CHECK(t != NULL);
        if (!t) {
            fprintf(stderr, "  %s\n", err);
            continue;
        }
        sim_model m;
        CHECK(tip_path(t, x, y, &m) == 0);
        CHECK_NEAR(m.drive.period, 10.0, 1e-12);
        double worst = 0.0;
        for (int s = 0; s <= 50; s++)
            worst = fmax(worst, hypot(x[s] - xs[s], y[s] - ys[s]));
        printf("  sampled sine, %d intervals: tip path within %.3e m of the sine's\n", n, worst);
        CHECK(worst < 1e-3);
        if (prev > 0.0)
            CHECK(worst < 0.5 * prev); /* converges as the samples are refined */
        prev = worst;
        sim_model_free(&m);
        cJSON_Delete(t);
        unlink(path);
    }
    /* bad files, named with their line */
    struct {
        const char *text, *want;
    } bad[] = {
        { "t,angle\n0,0\n0,1\n", ":3: t must increase" },
        { "t,angle\n0,0\n1,x\n", ":3: column 2 is not a finite number" },
        { "t,angle\n0,0\n1,2,3\n", ":3: wants two columns" },
        { "t,angle\n0,0\n", "needs at least 2 samples" },
        { "t,angle\n0;0\n1;1\n", ":2: wants t,angle" },
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        char path[256], set[300];
        snprintf(path, sizeof path, "%s/bad.csv", dir);
        FILE *f = fopen(path, "w");
        if (f) {
            fputs(bad[i].text, f);
            fclose(f);
        }
        snprintf(set, sizeof set, "actuation={\"profile\":\"sampled\",\"file\":\"%s\"}", path);
        const char *sets[] = { set };
        t = scene_parse("sampled.json", rig_sine, sets, 1, err, sizeof err);
        printf("  %s\n", err);
        CHECK(!t && strstr(err, "actuation.file: ") && strstr(err, bad[i].want));
        cJSON_Delete(t);
        unlink(path);
    }
    const char *missing[] = { "actuation={\"profile\":\"sampled\",\"file\":\"/nonexistent.csv\"}" };
    t = scene_parse("sampled.json", rig_sine, missing, 1, err, sizeof err);
    CHECK(!t && strstr(err, "actuation.file: /nonexistent.csv: cannot open"));
    rmdir(dir);
}

int main(void)
{
    sweep();
    sampled();
    return test_summary();
}
