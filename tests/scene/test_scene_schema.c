/* test_scene_schema.c: the one scene schema (sim/scene_schema.c) and what the loader refuses
 * because of it.
 * - The table is consistent: each default lies in its row's range and choices, each row with
 *   a model's default applies to some scene of that model, parents come before children.
 * - Keys the scene's model, units or law do not use are refused with their path (a beam
 *   scene with the links' drive, joint or drag keys; E_L under the uniform law; viscosity in
 *   a dimensionless scene), and so are the other silent misreadings of the first wave:
 *   link_lengths beside a disagreeing links or length, bytes after the object, rtol >= 1,
 *   underflowing numbers, fractional periods, too few samples, stops that exclude the straight
 *   start, a coarse event tolerance, fat links under slender-body drag, files past the size
 *   bound, directories, nesting past cJSON's limit.
 * - The effective scene (the tree the loader returns, echoed in summary.json) holds only the
 *   keys that apply, and loading its printed form again gives the same tree and a run with
 *   bit-identical results. */
#include "scene.h"
#include "scene_schema.h"
#include "test.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static void schema_consistent(void)
{
    for (unsigned i = 0; i < scene_schema_count; i++) {
        const scene_key *k = &scene_schema[i];
        /* the parent of a dotted path is an object row that comes earlier */
        const char *dot = strrchr(k->path, '.');
        if (dot) {
            char parent[128];
            snprintf(parent, sizeof parent, "%.*s", (int)(dot - k->path), k->path);
            const scene_key *p = scene_schema_find(parent);
            CHECK(p && p->type == SCENE_T_OBJECT && p < k);
        }
        CHECK(scene_schema_find(k->path) == k); /* no path twice */
        for (int beam = 0; beam < 2; beam++) {
            const scene_default *d = beam ? &k->dflt_beam : &k->dflt_links;
            if (!d->has)
                continue;
            unsigned model = beam ? SCENE_C_BEAM : SCENE_C_LINKS;
            /* some context of this model uses the key */
            CHECK(!(k->when & SCENE_C_MODEL) || (k->when & model));
            if (k->type == SCENE_T_NUMBER || k->type == SCENE_T_INTEGER) {
                double x = d->number;
                int ok = 1;
                if (k->range & SCENE_R_LO)
                    ok &= (k->range & SCENE_R_LO_OPEN) ? x > k->lo : x >= k->lo;
                if (k->range & SCENE_R_HI)
                    ok &= (k->range & SCENE_R_HI_OPEN) ? x < k->hi : x <= k->hi;
                if (k->type == SCENE_T_INTEGER)
                    ok &= x == floor(x);
                if (!ok)
                    fprintf(stderr, "  %s: default %g outside its range\n", k->path, x);
                CHECK(ok);
            }
            if (k->type == SCENE_T_STRING && k->choices) {
                int found = 0;
                for (int c = 0; k->choices[c]; c++)
                    found |= !strcmp(k->choices[c], d->text);
                CHECK(found);
            }
        }
    }
    /* a scene of nothing at all is valid for each model: the defaults make it whole */
    char err[512];
    cJSON *t = scene_parse("empty.json", "{}", NULL, 0, err, sizeof err);
    CHECK(t != NULL);
    cJSON_Delete(t);
    t = scene_parse("empty.json", "{\"model\":\"beam\"}", NULL, 0, err, sizeof err);
    CHECK(t != NULL);
    cJSON_Delete(t);
}

/* text (with optional overrides) must be refused with a message naming path. */
static void refused(const char *what, const char *text, const char *set, const char *path)
{
    char err[512] = "";
    const char *sets[1] = { set };
    cJSON *t = scene_parse("s.json", text, sets, set ? 1 : 0, err, sizeof err);
    char want[300];
    snprintf(want, sizeof want, "s.json: %s", path);
    int ok = t == NULL && !strncmp(err, want, strlen(want));
    printf("  %-58s -> %s\n", what, t ? "(accepted)" : err);
    if (!ok)
        fprintf(stderr, "  %s: wanted \"%s...\"\n", what, want);
    CHECK(ok);
    cJSON_Delete(t);
}

static const char beam[] = "{\"model\":\"beam\",\"filament\":{\"grid\":41}}";
static const char rig[] = "{\"units\":\"si\",\"filament\":{\"link_lengths\":[0.012,0.016,0.016,"
                          "0.016],\"radius\":0.002,\"stiffness\":{\"law\":\"hinge\",\"E\":0},"
                          "\"limits\":{\"min_deg\":-90,\"max_deg\":0}},\"fluid\":"
                          "{\"viscosity\":1.4},\"actuation\":{\"period\":10},"
                          "\"run\":{\"periods\":1,\"samples_per_period\":50}}";

static void irrelevant_keys(void)
{
    /* a beam scene with the links model's keys: each ran bit-identically before, ignored */
    refused("beam + actuation.phase", beam, "actuation.phase=1", "actuation.phase: not used");
    refused("beam + actuation.centre", beam, "actuation.centre=0.1", "actuation.centre: not used");
    refused("beam + actuation.ramp_periods", beam, "actuation.ramp_periods=1",
            "actuation.ramp_periods: not used");
    refused("beam + filament.links", beam, "filament.links=10", "filament.links: not used");
    refused("beam + fluid.drag_ratio", beam, "fluid.drag_ratio=2", "fluid: not used");
    refused("beam + filament.limits", beam, "filament.limits={\"min_deg\":-90,\"max_deg\":0}",
            "filament.limits: not used");
    /* a law's parameters under another law; SI keys in a dimensionless scene */
    refused("E_L under the uniform law", "{}", "filament.stiffness.E_L=1",
            "filament.stiffness.E_L: not used by this scene: only for law tanh-secant or law "
            "tanh-tangent");
    refused("E under a tanh law",
            "{\"filament\":{\"stiffness\":{\"law\":\"tanh-secant\",\"E\":1,\"E_L\":1,"
            "\"E_R\":0.1}}}",
            NULL, "filament.stiffness.E: not used");
    refused("viscosity in a dimensionless scene", "{}", "fluid.viscosity=1",
            "fluid.viscosity: not used by this scene: only for \"si\" scenes");
    refused("c_n in an SI scene", rig, "fluid.c_n=1", "fluid.c_n: not used");
    refused("drag_ratio beside slender-body coefficients", rig, "fluid.drag_ratio=2",
            "fluid.drag_ratio: not used");
    refused("penalty stiffness with event stops", rig, "filament.limits.stiffness=1",
            "filament.limits.stiffness: not used");
    refused("bandwidth without the band solver", "{}", "solver.bandwidth=3",
            "solver.bandwidth: not used");
    refused("an unknown key", "{\"fluid\":{\"drag\":2}}", NULL, "fluid.drag: unknown key");
    refused("an unknown --set key", "{}", "run.period=3", "run.period: unknown key");
}

static void misreadings(void)
{
    refused("link_lengths beside links that disagree", rig, "filament.links=40",
            "filament.links: disagrees with filament.link_lengths");
    refused("link_lengths beside a length that disagrees", rig, "filament.length=0.07",
            "filament.length: disagrees with filament.link_lengths");
    refused("bytes after the object", "{} trailing", NULL, "(json) line 1, column 4: bytes after");
    refused("a comment after the object", "{}\n// note\n", NULL, "(json) line 2, column 1");
    char nul[] = "{}\0{}";
    {
        char err[512] = "";
        cJSON *t = scene_parse_length("s.json", nul, sizeof nul - 1, NULL, 0, err, sizeof err);
        printf("  %-58s -> %s\n", "a NUL and a second object", t ? "(accepted)" : err);
        CHECK(t == NULL && strstr(err, "bytes after the scene's object") && strstr(err, "a NUL"));
        cJSON_Delete(t);
    }
    refused("solver.rtol = 10", "{}", "solver.rtol=10", "solver.rtol: must be in (0, 0.1]");
    refused("solver.rtol = 1", "{}", "solver.rtol=1", "solver.rtol: must be in (0, 0.1]");
    refused("E = 1e-400 in the file",
            "{\"filament\":{\"stiffness\":{\"law\":\"tanh-secant\",\"E_L\":1,\"E_R\":1e-400}}}",
            NULL, "(json) line 1, column 61: 1e-400 underflows");
    refused("E = 1e-400 by --set", "{}", "filament.stiffness.E=1e-400",
            "filament.stiffness.E: 1e-400 underflows");
    refused("run.periods = 0.5", "{}", "run.periods=0.5", "run.periods: must be a whole number");
    refused("samples_per_period = 1", "{}", "run.samples_per_period=1",
            "run.samples_per_period: must be in [8,");
    refused("an event tolerance not small against the stops", rig, "filament.limits.tol=0.01",
            "filament.limits.tol: must be small against the stop range");
    refused("stops that exclude the straight start", rig, "filament.limits.max_deg=-10",
            "filament.limits.max_deg: the joints start straight");
    refused("stops that exclude the straight start (min)",
            "{\"filament\":{\"limits\":{\"min_deg\":5,\"max_deg\":90}}}", NULL,
            "filament.limits.min_deg: the joints start straight");
    refused("a link radius not small against its link", rig, "filament.radius=0.0155",
            "filament.radius: 0.0155 m is not small against link 1");
    refused("min_deg above max_deg", rig, "filament.limits.min_deg=10", "filament.limits.max_deg");
    /* nesting past cJSON's limit is named as such */
    size_t deep = 2 * CJSON_NESTING_LIMIT + 10;
    char *text = malloc(2 * deep + 1);
    if (text) {
        for (size_t i = 0; i < deep; i++) {
            text[i] = '[';
            text[2 * deep - 1 - i] = ']';
        }
        text[2 * deep] = 0;
        refused("nesting past cJSON's limit", text, NULL, "(json) line 1, column 1001: nested");
        free(text);
    }
}

static void files(void)
{
    char err[512] = "";
    cJSON *t = scene_load("/dev/zero", NULL, 0, err, sizeof err);
    printf("  %-58s -> %s\n", "/dev/zero", err);
    CHECK(t == NULL && strstr(err, "/dev/zero: larger than 1048576 bytes"));
    t = scene_load("/tmp", NULL, 0, err, sizeof err);
    printf("  %-58s -> %s\n", "a directory", err);
    CHECK(t == NULL && strstr(err, "/tmp: is a directory"));
    t = scene_load("/nonexistent/scene.json", NULL, 0, err, sizeof err);
    CHECK(t == NULL && strstr(err, "cannot open: No such file"));
}

/* The model of a tree (0 on success). */
static int model_of(const cJSON *t, sim_model *m)
{
    scene_info info;
    return scene_build(t, m, &info);
}

static int same_model(const sim_model *a, const sim_model *b)
{
    size_t n = a->fil.n_links;
    int same = n == b->fil.n_links && !memcmp(a->h, b->h, n * sizeof(double)) &&
               !memcmp(a->c_n, b->c_n, n * sizeof(double)) &&
               !memcmp(a->c_t, b->c_t, n * sizeof(double));
    same &= !memcmp(&a->fil.law, &b->fil.law, sizeof a->fil.law);
    same &= a->fil.limits == b->fil.limits && a->fil.alpha_min == b->fil.alpha_min &&
            a->fil.alpha_max == b->fil.alpha_max && a->fil.k_pen == b->fil.k_pen;
    same &= !memcmp(&a->drive, &b->drive, sizeof a->drive);
    same &= a->rtol == b->rtol && a->atol == b->atol && a->linsol == b->linsol &&
            a->bandwidth == b->bandwidth && a->max_steps == b->max_steps && a->hmax == b->hmax &&
            a->event_tol == b->event_tol && a->periods == b->periods &&
            a->samples_per_period == b->samples_per_period &&
            a->until_periodic == b->until_periodic && a->periodic_tol == b->periodic_tol;
    return same;
}

/* One period of the model: the tip at its end. */
static void run_tip(const sim_model *m, double *x, double *y)
{
    sim_data *d = sim_data_new(m);
    *x = *y = NAN;
    if (!d)
        return;
    if (sim_reset(d, 0.0, NULL) == SIM_OK) {
        sim_step1(d, m->drive.period, NULL);
        if (sim_step2(d, m->drive.period) == SIM_OK) {
            double th, dth;
            sim_base(d, &th, &dth);
            size_t N = m->fil.n_links;
            double *px = calloc(2 * (N + 1), sizeof(double));
            if (px) {
                fil_positions(&m->fil, th, sim_alpha(d), px, px + N + 1);
                *x = px[N];
                *y = px[2 * N + 1];
                free(px);
            }
        }
    }
    sim_data_free(d);
}

static void echo_reloads(void)
{
    char err[512];
    cJSON *t = scene_parse("rig.json", rig, NULL, 0, err, sizeof err);
    CHECK(t != NULL);
    if (!t)
        return;
    /* the effective rig holds no links or length (derived from link_lengths), no
     * dimensionless drag, no law parameters of other laws */
    const cJSON *fil = cJSON_GetObjectItem(t, "filament");
    CHECK(cJSON_GetObjectItem(fil, "links") == NULL);
    CHECK(cJSON_GetObjectItem(fil, "length") == NULL);
    CHECK(cJSON_GetObjectItem(cJSON_GetObjectItem(t, "fluid"), "c_n") == NULL);
    CHECK(cJSON_GetObjectItem(cJSON_GetObjectItem(t, "fluid"), "drag_ratio") == NULL);
    CHECK(cJSON_GetObjectItem(cJSON_GetObjectItem(fil, "stiffness"), "eps") == NULL);
    CHECK(cJSON_GetObjectItem(cJSON_GetObjectItem(t, "fluid"), "coefficients") != NULL);
    char *txt = cJSON_PrintUnformatted(t);
    cJSON *t2 = txt ? scene_parse("echo.json", txt, NULL, 0, err, sizeof err) : NULL;
    CHECK(t2 != NULL);
    CHECK(t2 && cJSON_Compare(t, t2, 1));
    sim_model a, b;
    if (t2 && model_of(t, &a) == 0) {
        if (model_of(t2, &b) == 0) {
            CHECK(same_model(&a, &b));
            double x1, y1, x2, y2;
            run_tip(&a, &x1, &y1);
            run_tip(&b, &x2, &y2);
            printf("  echo of the rig: tip after one period (%.17g, %.17g) and (%.17g, %.17g)\n",
                   x1, y1, x2, y2);
            CHECK(isfinite(x1) && x1 == x2 && y1 == y2);
            sim_model_free(&b);
        }
        sim_model_free(&a);
    }
    cJSON_free(txt);
    cJSON_Delete(t2);
    cJSON_Delete(t);
    /* a beam scene's echo names no links keys */
    t = scene_parse("b.json", beam, NULL, 0, err, sizeof err);
    CHECK(t && cJSON_GetObjectItem(t, "fluid") == NULL);
    CHECK(t && !cJSON_GetObjectItem(cJSON_GetObjectItem(t, "actuation"), "phase"));
    beam_params p;
    CHECK(t && scene_build_beam(t, &p, err, sizeof err) == 0 && p.grid == 41);
    cJSON_Delete(t);
}

int main(void)
{
    schema_consistent();
    irrelevant_keys();
    misreadings();
    files();
    echo_reloads();
    return test_summary();
}
