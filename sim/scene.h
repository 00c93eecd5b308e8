/* scene.h: scene files (DESIGN.md section 4): cJSON trees merged as defaults, then the file's
 * values, then `--set key.path=value` overrides, then one validation that names the offending
 * key path; and the sim_model built from a valid "links" scene.
 *
 * Keys (defaults in scene.c, documented in README "## Simulator"): units, model, name,
 * filament {links, length, link_lengths, radius, stiffness {law, E, E_L, E_R, eps},
 * limits {min_deg, max_deg, method, stiffness, tol}}, fluid {drag_ratio, c_n, viscosity,
 * coefficients}, actuation {profile, amplitude, period, phase, centre, ramp_periods},
 * solver {rtol, atol, linear, bandwidth, max_steps, hmax}, run {periods, samples_per_period,
 * until_periodic, periodic_tol, mode (spinup | periodic; optional, default spinup)},
 * outputs [...]. Beam-only keys (filament.grid, filament.order,
 * any key under "beam") are accepted and left in the tree when model is "beam".
 *
 * Contract: the caller owns the cJSON tree (cJSON_Delete) and the sim_model
 * (sim_model_free); errors are returned as messages "FILE: key.path: what (got ...)" in a
 * caller buffer; nothing is printed. */
#ifndef CILIUM_SCENE_H
#define CILIUM_SCENE_H

#include "sim.h"

#include <cjson/cJSON.h>
#include <stddef.h>

/* Outputs a scene may ask for (bit flags). */
enum {
    SCENE_OUT_TIP = 1 << 0,
    SCENE_OUT_SHAPE = 1 << 1,
    SCENE_OUT_CURVATURE = 1 << 2,
    SCENE_OUT_K = 1 << 3,
    SCENE_OUT_PIN_FORCE = 1 << 4,
    SCENE_OUT_PLOTS = 1 << 5,
    SCENE_OUT_ENERGY = 1 << 6,
};

typedef enum { SCENE_MODEL_LINKS = 0, SCENE_MODEL_BEAM = 1 } scene_model_kind;

typedef struct {
    scene_model_kind model;
    int si; /* units "si" */
    unsigned outputs;
    int secant_ill_posed; /* tanh-secant with E_L/E_R above FIL_LAW_SECANT_RATIO_LIMIT */
    int periodic;         /* run.mode "periodic" (default "spinup"): the orbit by Newton */
} scene_info;

/* Read FILE, merge over the defaults, apply the overrides ("key.path=value"; value a number,
 * true/false, null, a JSON array/object, else a string), validate. Returns the tree, or NULL
 * with the message in err. name is used in messages (usually the path). */
cJSON *scene_load(const char *path, const char *const *overrides, size_t n_overrides, char *err,
                  size_t errlen);

/* Same from a JSON text (tests). */
cJSON *scene_parse(const char *name, const char *text, const char *const *overrides,
                   size_t n_overrides, char *err, size_t errlen);

/* Validate the merged tree (every known key, type and range; unknown keys rejected);
 * fills info. Returns 0 or -1 with the message. Called by scene_load/scene_parse. */
int scene_validate(const char *name, const cJSON *tree, scene_info *info, char *err, size_t errlen);

/* Build the model of a valid "links" scene. Returns 0 or -1 (no memory). */
int scene_build(const cJSON *tree, sim_model *m, scene_info *info);

/* Set a number at key.path in the tree (objects created as needed): used for the symmetric
 * reference run (E_L = E_R). Returns 0 or -1. */
int scene_set_number(cJSON *tree, const char *path, double v);

#endif
