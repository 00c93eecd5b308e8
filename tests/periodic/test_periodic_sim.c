/* test_periodic_sim: `cilium sim` with run.mode periodic, end to end through cmd_sim().
 * - A tanh N-link scene: exit 0, summary.json's "periodic" says ok with a residual within
 *   run.periodic_tol, Floquet multipliers and a relaxation time; its metrics (K, Fbar, tip
 *   amplitude) equal those of a spin-up scene run to periodicity (until_periodic 1e-10: the
 *   independent route), and its period means (quadratures) equal the sampled Fbar.
 * - A beam scene (uniform): exit 0, "periodic" ok, and the tip amplitude equals the analytic
 *   periodic solution's |Y(1)| to the grid's error.
 * - run.mode "newton": exit 2 naming run.mode; an impossible tolerance: exit 1 with the named
 *   reason in summary.json and no metrics. */
#include "beam.h"
#include "cmd_sim.h"
#include "cmd_sim_test.h"
#include "test.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static char dir[256];

static const char links_scene[] =
    "{\"model\":\"links\",\"filament\":{\"links\":10,\"stiffness\":{\"law\":\"tanh-tangent\","
    "\"E_L\":1e-2,\"E_R\":1e-3}},\"solver\":{\"rtol\":1e-10,\"atol\":1e-12},"
    "\"run\":{\"periods\":200,\"samples_per_period\":200,\"until_periodic\":true,"
    "\"periodic_tol\":1e-10},\"outputs\":[\"tip\",\"K\",\"pin_force\"]}";

static const char beam_scene[] =
    "{\"model\":\"beam\",\"filament\":{\"grid\":101,\"order\":4,\"stiffness\":{\"law\":"
    "\"uniform\",\"E\":1e-4}},\"solver\":{\"rtol\":1e-10,\"atol\":1e-14},"
    "\"run\":{\"periods\":20,\"periodic_tol\":1e-11},\"outputs\":[\"tip\",\"envelope\"]}";

static void write_file(const char *name, const char *text)
{
    cst_write_file(dir, name, text);
}

static int run(const char *scene, const char *set1, const char *set2, const char *out)
{
    return cst_run(dir, scene, set1, set2, out);
}

static cJSON *summary(const char *out)
{
    return cst_summary(dir, out);
}

static double num(const cJSON *js, const char *a, const char *b)
{
    const cJSON *o = cJSON_GetObjectItemCaseSensitive(js, a);
    const cJSON *v = b ? cJSON_GetObjectItemCaseSensitive(o, b) : o;
    return cJSON_IsNumber(v) ? v->valuedouble : NAN;
}

static const char *str(const cJSON *js, const char *a, const char *b)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(cJSON_GetObjectItemCaseSensitive(js, a), b);
    return cJSON_IsString(v) ? v->valuestring : "";
}

static void test_links(void)
{
    write_file("links.json", links_scene);
    CHECK(run("links.json", "run.mode=periodic", NULL, "per") == 0);
    CHECK(run("links.json", NULL, NULL, "spin") == 0);
    cJSON *p = summary("per"), *s = summary("spin");
    CHECK(p && s);
    if (!p || !s)
        return;
    const cJSON *pp = cJSON_GetObjectItemCaseSensitive(p, "periodic");
    CHECK(!strcmp(str(p, "periodic", "status"), "ok"));
    CHECK(num(p, "periodic", "residual") <= 1e-10);
    CHECK(cJSON_GetArraySize(cJSON_GetObjectItemCaseSensitive(pp, "floquet_multipliers")) == 9);
    CHECK(num(p, "periodic", "mu_max") < 1.0 && num(p, "periodic", "relaxation_time") > 0.0);
    CHECK(!strcmp(str(p, "periodic_reference", "status"), "ok"));
    CHECK(num(p, "run", "periods_run") == 1);
    CHECK(cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(cJSON_GetObjectItemCaseSensitive(s, "run"),
                                                        "stopped_periodic")));
    const char *keys[] = { "K", "K_max", "pin_force_mean", "pin_force_ratio", "tip_amplitude" };
    for (int i = 0; i < 5; i++) {
        double a = num(p, "metrics", keys[i]), b = num(s, "metrics", keys[i]);
        printf("%s: periodic %.10f, spin-up (%g periods) %.10f\n", keys[i], a,
               num(s, "run", "periods_run"), b);
        CHECK(fabs(a - b) < 1e-7 * fabs(b));
    }
    const cJSON *me = cJSON_GetObjectItemCaseSensitive(pp, "period_means");
    double q = num(me, "pin_force_mean", NULL), f = num(p, "metrics", "pin_force_mean");
    printf("Fbar: quadrature %.10f, sampled (200) %.10f\n", q, f);
    CHECK(fabs(q - f) < 1e-3 * f); /* 200 samples miss the tanh transitions by ~3e-5 */
    cJSON_Delete(p);
    cJSON_Delete(s);
}

static void test_beam(void)
{
    write_file("beam.json", beam_scene);
    CHECK(run("beam.json", "run.mode=periodic", NULL, "beam") == 0);
    cJSON *p = summary("beam");
    CHECK(p != NULL);
    if (!p)
        return;
    CHECK(!strcmp(str(p, "periodic", "status"), "ok"));
    double x = 1.0, re, im;
    CHECK(beam_exact_uniform(1e-4, 0.1, 6.283185307179586, &x, 1, &re, &im) == 0);
    double amp = num(p, "metrics", "tip_amplitude");
    printf("beam tip amplitude: periodic %.10f, analytic |Y(1)| %.10f\n", amp, hypot(re, im));
    CHECK(fabs(amp - hypot(re, im)) < 1e-5 * hypot(re, im));
    cJSON_Delete(p);
}

static void test_errors(void)
{
    write_file("links.json", links_scene);
    CHECK(run("links.json", "run.mode=newton", NULL, "bad") == 2);
    CHECK(run("links.json", "run.mode=periodic", "run.periodic_tol=1e-300", "fail") == 1);
    cJSON *p = summary("fail");
    CHECK(p != NULL);
    if (!p)
        return;
    const char *st = str(p, "periodic", "status");
    printf("impossible tolerance: status %s: %s\n", st, str(p, "periodic", "message"));
    CHECK(!strcmp(st, "iterations") || !strcmp(st, "residual"));
    CHECK(strstr(str(p, "periodic", "message"), "residual") != NULL);
    CHECK(cJSON_GetArraySize(cJSON_GetObjectItemCaseSensitive(p, "metrics")) == 0);
    cJSON_Delete(p);
}

int main(void)
{
    snprintf(dir, sizeof dir, "/tmp/test_periodic_sim.XXXXXX");
    CHECK(mkdtemp(dir) != NULL);
    test_links();
    test_beam();
    test_errors();
    char cmd[320];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    CHECK(system(cmd) == 0);
    return test_summary();
}
