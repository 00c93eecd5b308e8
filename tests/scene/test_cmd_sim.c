/* test_cmd_sim.c: `cilium sim` end to end through cmd_sim(): exit status 2 for a bad scene and
 * for a beam scene, 0 for a good one with summary.json holding the requested metrics, stats and
 * run info and the CSV series holding every output time, the secant warning above 11.016, and
 * exit 1 on a solver failure with the partial outputs and the failure in summary.json. */
#include "cmd_sim.h"
#include "cmd_sim_test.h"
#include "test.h"

#include <cjson/cJSON.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static char dir[256];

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

static double num(const cJSON *j, const char *a, const char *b)
{
    const cJSON *o = cJSON_GetObjectItem(j, a);
    const cJSON *v = o ? cJSON_GetObjectItem(o, b) : NULL;
    return v && cJSON_IsNumber(v) ? v->valuedouble : -1e300;
}

static long lines(const char *out, const char *name)
{
    char p[512];
    snprintf(p, sizeof p, "%s/%s/%s", dir, out, name);
    FILE *f = fopen(p, "r");
    if (!f)
        return -1;
    long n = 0;
    for (int c; (c = fgetc(f)) != EOF;)
        n += c == '\n';
    fclose(f);
    return n;
}

int main(void)
{
    snprintf(dir, sizeof dir, "/tmp/cilium_test_cmd_sim_XXXXXX");
    if (!mkdtemp(dir))
        return 1;
    write_file("good.json",
               "{\"filament\":{\"links\":8,\"stiffness\":{\"law\":\"tanh-tangent\",\"E_L\":1.6e-2,"
               "\"E_R\":1.6e-3}},\"solver\":{\"rtol\":1e-6,\"atol\":1e-8},"
               "\"run\":{\"periods\":2,\"samples_per_period\":20},"
               "\"outputs\":[\"tip\",\"shape\",\"curvature\",\"K\",\"pin_force\",\"energy\"]}");
    write_file("beam.json", "{\"model\":\"beam\",\"filament\":{\"grid\":41,\"stiffness\":"
                            "{\"law\":\"uniform\",\"E\":1e-3}},\"run\":{\"periods\":3},"
                            "\"outputs\":[\"tip\",\"decay_length\"]}");
    write_file("bad.json", "{\"filament\":{\"links\":-3}}");

    CHECK_EQ(run("bad.json", NULL, NULL, "o_bad"), 2);
    CHECK_EQ(run("missing.json", NULL, NULL, "o_bad"), 2);
    CHECK_EQ(run("beam.json", "filament.grid=4", NULL, "o_beam_bad"), 2);
    CHECK_EQ(run("beam.json", NULL, NULL, "o_beam"), 0);
    cJSON *b = summary("o_beam");
    CHECK(b != NULL);
    if (b) {
        /* the dispatch reached the beam solver: its metrics, not the N-link ones */
        CHECK(num(b, "metrics", "decay_length") > 0.0);
        CHECK(num(b, "metrics", "tip_amplitude") > 0.0);
        CHECK(num(b, "metrics", "K") == -1e300);
        cJSON_Delete(b);
    }
    CHECK_EQ(run("good.json", "filament.stiffness.E_L=1e-4", NULL, "o_bad"), 2);

    CHECK_EQ(run("good.json", NULL, NULL, "o_good"), 0);
    cJSON *s = summary("o_good");
    CHECK(s != NULL);
    if (s) {
        CHECK(num(s, "metrics", "K") > 0.0);
        CHECK(num(s, "metrics", "K_max") >= num(s, "metrics", "K"));
        double smax = num(s, "metrics", "s_max");
        CHECK(smax > 0.0 && smax <= 1.0);
        CHECK(num(s, "metrics", "pin_force_ratio") > 0.0);
        CHECK(num(s, "metrics", "tip_amplitude") > 0.0);
        CHECK(num(s, "stats", "steps") > 0 && num(s, "stats", "rhs_evals") > 0);
        CHECK(num(s, "run", "periods_run") == 2);
        CHECK(cJSON_GetArraySize(cJSON_GetObjectItem(s, "warnings")) == 0);
        CHECK(cJSON_GetObjectItem(s, "scene") != NULL);
    }
    cJSON_Delete(s);
    /* header + 2 periods x 20 samples + the end point */
    CHECK_EQ(lines("o_good", "tip.csv"), 42);
    CHECK_EQ(lines("o_good", "shape.csv"), 42);
    CHECK_EQ(lines("o_good", "curvature.csv"), 42);
    CHECK_EQ(lines("o_good", "pin_force.csv"), 42);
    CHECK_EQ(lines("o_good", "energy.csv"), 42);

    /* secant above the threshold: warned */
    CHECK_EQ(run("good.json", "filament.stiffness.law=tanh-secant", "filament.stiffness.E_L=0.16",
                 "o_sec"),
             0);
    s = summary("o_sec");
    CHECK(s && cJSON_GetArraySize(cJSON_GetObjectItem(s, "warnings")) == 1);
    cJSON_Delete(s);

    /* solver failure: exit 1, partial outputs, the failure recorded */
    CHECK_EQ(run("good.json", "solver.max_steps=3", NULL, "o_fail"), 1);
    s = summary("o_fail");
    CHECK(s != NULL);
    if (s) {
        const cJSON *st = cJSON_GetObjectItem(cJSON_GetObjectItem(s, "run"), "status");
        CHECK(st && !strcmp(st->valuestring, "failed"));
        CHECK(cJSON_GetObjectItem(cJSON_GetObjectItem(s, "run"), "error") != NULL);
    }
    cJSON_Delete(s);
    CHECK(lines("o_fail", "tip.csv") >= 1);
    char rm[300];
    snprintf(rm, sizeof rm, "rm -rf '%s'", dir);
    if (system(rm) != 0)
        fprintf(stderr, "could not remove %s\n", dir);
    return test_summary();
}
