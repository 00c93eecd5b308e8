/* test_flow_outputs: `cilium sim` with the outputs flow, tracers and pumping (in-process):
 * the files listed in summary.json, one header name per CSV column and the rows the grid and
 * the seeds imply, the one-way coupling stated under rft, the flux computed two ways agreeing
 * above a wall, a one-way boundary stated as such; the sampling indicator of the flux (the
 * means over the even and the odd samples: they average to the flux; for the hinged beat, whose
 * rates jump, they differ, less with more samples, and a warning says so; a symmetric elastic
 * beat, whose mean flux is zero, gives no warning); and the refusals of the flow keys (exit 2,
 * the key path in the message). */
#include "cmd_sim_test.h"

#include <string.h>
#include <unistd.h>

static const char *const dim_scene =
    "{\"filament\":{\"links\":8,\"stiffness\":{\"law\":\"uniform\",\"E\":0.05}},"
    "\"run\":{\"periods\":2,\"samples_per_period\":32},"
    "\"flow\":{\"grid\":[11,9],\"frames\":2},"
    "\"tracers\":{\"line\":[0.5,0.5,0,1.5,0.5,0],\"count\":3,\"beats\":2},"
    "\"outputs\":[\"tip\",\"flow\",\"tracers\",\"animation\"]}";

static const char *const wall_scene =
    "{\"units\":\"si\",\"filament\":{\"link_lengths\":[0.012,0.016,0.016,0.016],"
    "\"radius\":0.002,\"stiffness\":{\"law\":\"hinge\",\"E\":0.0},\"limits\":{\"min_deg\":-90,"
    "\"max_deg\":0}},\"fluid\":{\"viscosity\":1.4,\"model\":\"stokeslets\",\"wall\":{\"point\":"
    "[0,-0.002],\"normal\":[0,1]}},\"actuation\":{\"amplitude\":1.2,\"centre\":"
    "1.5707963267948966,\"period\":10},\"solver\":{\"rtol\":1e-7,\"atol\":1e-9},\"run\":{"
    "\"periods\":2,\"samples_per_period\":16},\"outputs\":[\"tip\",\"pumping\"]}";

/* Lines of dir/out/name, and whether each has as many fields as the header (-1: no file). */
static long csv_rows(const char *dir, const char *out, const char *name, int *cols)
{
    char p[512];
    snprintf(p, sizeof p, "%s/%s/%s", dir, out, name);
    char *text = test_read_file(p, NULL);
    if (!text)
        return -1;
    long rows = -1;
    int hc = -1, ok = 1;
    for (char *line = strtok(text, "\n"); line; line = strtok(NULL, "\n")) {
        int c = 1;
        for (char *q = line; *q; q++)
            c += *q == ',';
        if (hc < 0)
            hc = c;
        else if (c != hc)
            ok = 0;
        rows++;
    }
    free(text);
    *cols = ok ? hc : -1;
    return rows;
}

static const cJSON *get(const cJSON *j, const char *a, const char *b)
{
    const cJSON *n = cJSON_GetObjectItemCaseSensitive(j, a);
    return b ? cJSON_GetObjectItemCaseSensitive(n, b) : n;
}

static int listed(const cJSON *sum, const char *name)
{
    const cJSON *f = get(sum, "files", NULL);
    for (const cJSON *e = f ? f->child : NULL; e; e = e->next)
        if (cJSON_IsString(e) && !strcmp(e->valuestring, name))
            return 1;
    return 0;
}

int main(void)
{
    char dir[] = "/tmp/test_flow_outputs.XXXXXX";
    if (!CHECK(mkdtemp(dir) != NULL))
        return test_summary();
    cst_write_file(dir, "dim.json", dim_scene);
    cst_write_file(dir, "wall.json", wall_scene);

    /* rft, dimensionless: flow and tracers */
    CHECK_EQ(cst_run(dir, "dim.json", NULL, NULL, "o1"), 0);
    cJSON *s = cst_summary(dir, "o1");
    if (CHECK(s != NULL)) {
        static const char *const files[] = { "flow.csv",     "flow_mean.csv",     "flow.png",
                                             "tracers.csv",  "tracers_drift.csv", "tracers.png",
                                             "animation.gif" };
        for (size_t i = 0; i < sizeof files / sizeof files[0]; i++)
            CHECK(listed(s, files[i]));
        const cJSON *c = get(s, "flow", "coupling");
        CHECK(cJSON_IsString(c) && strstr(c->valuestring, "one-way"));
        CHECK(cJSON_IsNumber(get(s, "tracers", "drift_per_beat_max")));
        CHECK(cJSON_IsNumber(get(s, "metrics", "tracer_drift_max")));
        CHECK(cJSON_IsNumber(get(s, "tracers", "drift_half_samples_diff")));
        cJSON_Delete(s);
    }
    int cols;
    CHECK_EQ(csv_rows(dir, "o1", "flow_mean.csv", &cols), 11 * 9);
    CHECK_EQ(cols, 7);
    CHECK_EQ(csv_rows(dir, "o1", "flow.csv", &cols), 2 * 11 * 9);
    CHECK_EQ(cols, 7);
    CHECK_EQ(csv_rows(dir, "o1", "tracers.csv", &cols), 2 * 32 + 1);
    CHECK_EQ(cols, 1 + 3 * 3);
    CHECK_EQ(csv_rows(dir, "o1", "tracers_drift.csv", &cols), 3);
    CHECK_EQ(cols, 11);

    /* a one-way free surface, another plane */
    CHECK_EQ(cst_run(dir, "dim.json",
                     "flow={\"boundary\":\"free_surface\",\"depth\":0.3,"
                     "\"plane\":\"xz\",\"grid\":[5,4]}",
                     NULL, "o2"),
             0);
    s = cst_summary(dir, "o2");
    if (CHECK(s != NULL)) {
        const cJSON *b = get(s, "flow", "boundary");
        CHECK(cJSON_IsString(b) && !strcmp(b->valuestring, "free_surface"));
        CHECK(cJSON_IsString(get(s, "flow", "boundary_coupling")));
        cJSON_Delete(s);
    }

    /* Stokeslets above a wall: the flux two ways */
    CHECK_EQ(cst_run(dir, "wall.json", NULL, NULL, "o3"), 0);
    s = cst_summary(dir, "o3");
    if (CHECK(s != NULL)) {
        const cJSON *ck = get(s, "pumping", "flux_check");
        const cJSON *rd = cJSON_GetObjectItemCaseSensitive(ck, "relative_difference");
        CHECK(cJSON_IsNumber(rd) && rd->valuedouble < 1e-8);
        if (cJSON_IsNumber(rd))
            printf("pumping: flux two ways, relative difference %.2g\n", rd->valuedouble);
        const cJSON *e = get(s, "pumping", "efficiency"), *p = get(s, "pumping", "power_mean");
        CHECK(cJSON_IsNumber(e) && e->valuedouble > 0);
        CHECK(cJSON_IsNumber(p) && p->valuedouble > 0);
        const cJSON *c = get(s, "flow", "coupling");
        CHECK(cJSON_IsString(c) && strstr(c->valuestring, "consistent"));
        cJSON_Delete(s);
    }

    /* the flux's sampling indicator: 16 and 256 samples a period of the hinged beat */
    double spread[2] = { NAN, NAN };
    int warned[2] = { 0, 0 };
    const char *spp[2] = { NULL, "run.samples_per_period=256" };
    for (int k = 0; k < 2; k++) {
        char out[8];
        snprintf(out, sizeof out, "o4%d", k);
        CHECK_EQ(cst_run(dir, "wall.json", spp[k], NULL, out), 0);
        s = cst_summary(dir, out);
        if (!CHECK(s != NULL))
            continue;
        const cJSON *q = get(s, "pumping", "flux"), *sp = get(s, "pumping", "flux_sampling");
        const cJSON *ev = cJSON_GetObjectItemCaseSensitive(sp, "even_samples"),
                    *od = cJSON_GetObjectItemCaseSensitive(sp, "odd_samples"),
                    *rs = cJSON_GetObjectItemCaseSensitive(sp, "relative_spread");
        if (CHECK(cJSON_IsNumber(q) && cJSON_IsNumber(ev) && cJSON_IsNumber(od) &&
                  cJSON_IsNumber(rs))) {
            CHECK(fabs(0.5 * (ev->valuedouble + od->valuedouble) - q->valuedouble) <
                  1e-12 * fabs(q->valuedouble));
            spread[k] = rs->valuedouble;
        }
        const cJSON *w;
        cJSON_ArrayForEach(w, cJSON_GetObjectItemCaseSensitive(s, "warnings"))
        {
            if (cJSON_IsString(w) && strstr(w->valuestring, "pumping") &&
                strstr(w->valuestring, "run.samples_per_period"))
                warned[k] = 1;
        }
        cJSON_Delete(s);
    }
    printf("pumping: even and odd samples' flux apart by %.3g (16 samples), %.3g (256)\n",
           spread[0], spread[1]);
    CHECK(spread[0] > 0.5 && warned[0]);
    CHECK(spread[1] < spread[0] / 8);
    /* a symmetric elastic beat about the wall's normal pumps nothing: no warning */
    CHECK_EQ(cst_run(dir, "wall.json", "filament.stiffness={\"law\":\"uniform\",\"E\":0.0005}",
                     "filament.limits=null", "o5"),
             0);
    s = cst_summary(dir, "o5");
    if (CHECK(s != NULL)) {
        int w5 = 0;
        const cJSON *w;
        cJSON_ArrayForEach(w, cJSON_GetObjectItemCaseSensitive(s, "warnings"))
        {
            if (cJSON_IsString(w) && strstr(w->valuestring, "pumping"))
                w5 = 1;
        }
        const cJSON *q = get(s, "pumping", "flux"),
                    *ma = cJSON_GetObjectItemCaseSensitive(get(s, "pumping", "flux_sampling"),
                                                           "mean_abs_flux");
        CHECK(cJSON_IsNumber(q) && cJSON_IsNumber(ma) &&
              fabs(q->valuedouble) < 1e-6 * ma->valuedouble);
        CHECK(!w5);
        cJSON_Delete(s);
    }

    /* refusals: exit 2 (the messages name the key; printed on stderr) */
    CHECK_EQ(cst_run(dir, "dim.json", "outputs=[\"tip\"]", NULL, "r1"), 2);
    CHECK_EQ(cst_run(dir, "dim.json", "outputs=[\"tip\",\"flow\"]", NULL, "r2"), 2);
    CHECK_EQ(
        cst_run(dir, "dim.json", "outputs=[\"tip\",\"flow\",\"tracers\",\"pumping\"]", NULL, "r3"),
        2);
    CHECK_EQ(cst_run(dir, "dim.json", "tracers.points=[1,2,3,4]", NULL, "r4"), 2);
    CHECK_EQ(cst_run(dir, "dim.json", "flow.boundary=\"wall\"", NULL, "r5"), 2);
    CHECK_EQ(cst_run(dir, "wall.json", "flow={\"boundary\":\"wall\",\"depth\":0.1}", NULL, "r6"),
             2);
    CHECK_EQ(cst_run(dir, "dim.json", "flow.grid=[3]", NULL, "r7"), 2);
    CHECK_EQ(cst_run(dir, "dim.json", "outputs=[\"flow\",\"animation\"]", "tracers=null", "r8"), 2);
    CHECK_EQ(cst_run(dir, "dim.json", "tracers={\"grid\":[0,1,0,1,0],\"count\":2000}", NULL, "r9"),
             2);
    /* the output budget counts the flow's CSV files: 2000 x 2000 points x 32 frames */
    CHECK_EQ(cst_run(dir, "dim.json", "flow={\"grid\":[2000,2000],\"frames\":100}", NULL, "r10"),
             2);
    char cmd[600];
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    CHECK(system(cmd) == 0);
    return test_summary();
}
