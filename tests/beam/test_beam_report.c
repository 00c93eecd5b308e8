/* beam_report_write: a short run with every output writes summary.json (parsed back: the
 * metrics equal the result's, warnings and run info present), the CSVs (row counts) and two
 * PNGs (PNG signature); an ill-posed case carries its warning into summary.json. */
#include "beam_report.h"
#include "test.h"

#include <cjson/cJSON.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static size_t count_lines(const char *s)
{
    size_t n = 0;
    for (; s && *s; s++)
        n += *s == '\n';
    return n;
}

static void run_and_write(const char *dir, double ratio, int plots, beam_result *r, cJSON **sum)
{
    beam_params p;
    beam_params_default(&p);
    p.law.kind = FIL_LAW_TANH_SECANT;
    p.law.E_R = 1e-3;
    p.law.E_L = ratio * 1e-3;
    p.grid = 41;
    p.periods = 2;
    p.samples_per_period = 32;
    p.rtol = 1e-6;
    p.atol = 1e-9;
    p.outputs = BEAM_OUT_TIP | BEAM_OUT_ENVELOPE | BEAM_OUT_DECAY_LENGTH |
                BEAM_OUT_DECAY_LENGTH_RATIO | BEAM_OUT_SNAPSHOTS | (plots ? BEAM_OUT_PLOTS : 0);
    char err[256];
    CHECK(beam_run(&p, NULL, r, err, sizeof err) == 0);
    int rc = beam_report_write(dir, &p, r, NULL, err, sizeof err);
    if (rc)
        fprintf(stderr, "beam_report_write: %s\n", err);
    CHECK(rc == 0);
    char path[512];
    snprintf(path, sizeof path, "%s/summary.json", dir);
    char *text = test_read_file(path, NULL);
    CHECK(text != NULL);
    *sum = cJSON_Parse(text);
    CHECK(*sum != NULL);
    free(text);
}

int main(void)
{
    char dir[] = "/tmp/beam_report_XXXXXX";
    CHECK(mkdtemp(dir) != NULL);
    beam_result r;
    cJSON *sum;
    run_and_write(dir, 5.0, 1, &r, &sum);
    const cJSON *m = cJSON_GetObjectItem(sum, "metrics");
    CHECK_NEAR(cJSON_GetObjectItem(m, "decay_length")->valuedouble, r.decay_length, 0);
    CHECK_NEAR(cJSON_GetObjectItem(m, "decay_length_ratio")->valuedouble, r.decay_length_ratio, 0);
    CHECK_NEAR(cJSON_GetObjectItem(m, "tip_amplitude")->valuedouble, r.tip_amplitude, 0);
    const cJSON *env = cJSON_GetObjectItem(m, "envelope");
    CHECK(cJSON_GetArraySize(cJSON_GetObjectItem(env, "x")) == 41);
    CHECK(cJSON_GetArraySize(cJSON_GetObjectItem(env, "amplitude")) == 41);
    const cJSON *st = cJSON_GetObjectItem(sum, "stats");
    CHECK_EQ(cJSON_GetObjectItem(st, "steps")->valuedouble, r.steps);
    CHECK(cJSON_GetObjectItem(st, "rhs_evals") && cJSON_GetObjectItem(st, "jac_evals"));
    CHECK(cJSON_GetObjectItem(st, "wall_s") != NULL);
    const cJSON *run = cJSON_GetObjectItem(sum, "run");
    CHECK_EQ(cJSON_GetObjectItem(run, "periods_run")->valuedouble, 2);
    CHECK(cJSON_IsFalse(cJSON_GetObjectItem(run, "converged")));
    CHECK(cJSON_GetArraySize(cJSON_GetObjectItem(sum, "warnings")) == 0);
    cJSON_Delete(sum);

    char path[512];
    snprintf(path, sizeof path, "%s/tip.csv", dir);
    char *t = test_read_file(path, NULL);
    CHECK_EQ(count_lines(t), 1 + 2 * 32 + 1);
    free(t);
    snprintf(path, sizeof path, "%s/envelope.csv", dir);
    t = test_read_file(path, NULL);
    CHECK_EQ(count_lines(t), 1 + 41);
    free(t);
    snprintf(path, sizeof path, "%s/snapshots.csv", dir);
    t = test_read_file(path, NULL);
    CHECK_EQ(count_lines(t), 1 + 33 * 41);
    free(t);
    const char *pngs[2] = { "beat.png", "centred.png" };
    for (int k = 0; k < 2; k++) {
        snprintf(path, sizeof path, "%s/%s", dir, pngs[k]);
        size_t len = 0;
        t = test_read_file(path, &len);
        CHECK(t && len > 1000 && memcmp(t, "\x89PNG\r\n\x1a\n", 8) == 0);
        free(t);
        unlink(path);
    }
    beam_result_free(&r);

    /* Ill-posed: the warning reaches the summary. */
    run_and_write(dir, 30.0, 0, &r, &sum);
    const cJSON *w = cJSON_GetObjectItem(sum, "warnings");
    CHECK(cJSON_GetArraySize(w) >= 1 &&
          strstr(cJSON_GetArrayItem(w, 0)->valuestring, "ill-posed") != NULL);
    cJSON_Delete(sum);
    beam_result_free(&r);

    const char *files[4] = { "summary.json", "tip.csv", "envelope.csv", "snapshots.csv" };
    for (int k = 0; k < 4; k++) {
        snprintf(path, sizeof path, "%s/%s", dir, files[k]);
        unlink(path);
    }
    CHECK(rmdir(dir) == 0);

    /* The whole scene path (what `cilium sim` calls): the paper's uniform scene; a bad one. */
    {
        char spath[1024], sdir[] = "/tmp/beam_scene_XXXXXX";
        CHECK(mkdtemp(sdir) != NULL);
        snprintf(spath, sizeof spath, "%s/scenes/paper/beam-uniform.json", CILIUM_SOURCE_DIR);
        char *stext = test_read_file(spath, NULL);
        cJSON *scene = stext ? cJSON_Parse(stext) : NULL;
        free(stext);
        CHECK(scene != NULL);
        char serr[256] = "";
        int nw = -1;
        CHECK_EQ(beam_report_run_scene(scene, sdir, &nw, serr, sizeof serr), 0);
        CHECK_EQ(nw, 0);
        const char *outs[6] = { "summary.json",  "tip.csv",  "envelope.csv",
                                "snapshots.csv", "beat.png", "centred.png" };
        for (int k = 0; k < 6; k++) {
            snprintf(spath, sizeof spath, "%s/%s", sdir, outs[k]);
            CHECK(access(spath, R_OK) == 0);
            unlink(spath);
        }
        CHECK(rmdir(sdir) == 0);
        cJSON_ReplaceItemInObject(cJSON_GetObjectItem(scene, "filament"), "grid",
                                  cJSON_CreateNumber(3));
        CHECK_EQ(beam_report_run_scene(scene, "/tmp", NULL, serr, sizeof serr), 2);
        CHECK(strstr(serr, "filament.grid") != NULL);
        cJSON_Delete(scene);
    }

    /* An unwritable directory is an error naming it. */
    char err[256] = "";
    beam_params p;
    beam_params_default(&p);
    beam_result empty;
    memset(&empty, 0, sizeof empty);
    CHECK(beam_report_write("/proc/no/such/dir", &p, &empty, NULL, err, sizeof err) == -1);
    CHECK(strstr(err, "/proc/no/such/dir") != NULL);
    return test_summary();
}
