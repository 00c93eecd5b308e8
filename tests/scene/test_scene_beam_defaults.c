/* A beam scene that omits a key gets the beam solver's documented default
 * (docs/scenes.md section "Keys"; beam_params_default), not the links scene's: through scene_parse,
 * a scene {"model": "beam"} must give the same beam_params as beam_params_default (A = 0.1, E =
 * 1e-4, 20 periods, periodic_tol 1e-8, outputs tip/envelope/decay_length); also with the model set
 * by --set; and a links scene keeps the links defaults. A --set that replaces a whole object keeps
 * the defaults of the keys it leaves out (eps = 0.1 of the tanh laws), as the file would. */
#include "beam.h"
#include "scene.h"
#include "test.h"

#include <string.h>

static void same_as_default(const char *text, const char *const *sets, size_t nsets)
{
    char err[512];
    cJSON *t = scene_parse("b.json", text, sets, nsets, err, sizeof err);
    CHECK(t != NULL);
    if (!t)
        return;
    beam_params p, d;
    beam_params_default(&d);
    beam_params_default(&p);
    CHECK_EQ(scene_build_beam(t, &p, err, sizeof err), 0);
    CHECK_NEAR(p.amplitude, d.amplitude, 0.0);
    CHECK_NEAR(p.period, d.period, 1e-15);
    CHECK_EQ((int)p.law.kind, (int)d.law.kind);
    CHECK_NEAR(p.law.E, d.law.E, 0.0);
    CHECK_EQ(p.periods, d.periods);
    CHECK_NEAR(p.periodic_tol, d.periodic_tol, 0.0);
    CHECK_NEAR(p.rtol, d.rtol, 0.0);
    CHECK_NEAR(p.atol, d.atol, 0.0);
    CHECK_EQ(p.samples_per_period, d.samples_per_period);
    CHECK_EQ((long)p.outputs, (long)d.outputs);
    CHECK_EQ(p.max_steps, d.max_steps);
    cJSON_Delete(t);
}

int main(void)
{
    same_as_default("{\"model\":\"beam\"}", NULL, 0);
    const char *set[] = { "model=beam" };
    same_as_default("{}", set, 1);
    /* a beam scene's own values still win */
    char err[512];
    cJSON *t = scene_parse("b.json", "{\"model\":\"beam\",\"actuation\":{\"amplitude\":0.05}}",
                           NULL, 0, err, sizeof err);
    CHECK(t != NULL);
    beam_params p;
    beam_params_default(&p);
    CHECK(t && scene_build_beam(t, &p, err, sizeof err) == 0);
    CHECK_NEAR(p.amplitude, 0.05, 0.0);
    cJSON_Delete(t);
    /* links defaults unchanged: A = pi/2, 10 periods */
    t = scene_parse("l.json", "{}", NULL, 0, err, sizeof err);
    sim_model m;
    scene_info info;
    CHECK(t && scene_build(t, &m, &info) == 0);
    if (t) {
        CHECK_NEAR(m.drive.amplitude, 1.5707963267948966, 1e-15);
        CHECK_NEAR(m.periods, 10.0, 0.0);
        sim_model_free(&m);
    }
    cJSON_Delete(t);
    /* --set filament.stiffness={...} without eps: eps is the default 0.1, on both models */
    const char *stiff[] = { "filament.stiffness={\"law\":\"tanh-secant\",\"E_L\":1e-3,"
                            "\"E_R\":1e-4}" };
    t = scene_parse("l.json", "{\"filament\":{\"stiffness\":{\"law\":\"uniform\",\"E\":1}}}", stiff,
                    1, err, sizeof err);
    CHECK(t != NULL);
    if (t) {
        CHECK(scene_build(t, &m, &info) == 0);
        CHECK_NEAR(m.fil.law.eps, 0.1, 0.0);
        CHECK_NEAR(m.fil.law.E_L, 1e-3, 0.0);
        sim_model_free(&m);
    }
    cJSON_Delete(t);
    t = scene_parse("b.json", "{\"model\":\"beam\"}", stiff, 1, err, sizeof err);
    beam_params_default(&p);
    CHECK(t && scene_build_beam(t, &p, err, sizeof err) == 0);
    CHECK_EQ((int)p.law.kind, (int)FIL_LAW_TANH_SECANT);
    CHECK_NEAR(p.law.eps, 0.1, 0.0);
    cJSON_Delete(t);
    return test_summary();
}
