/* Fuzz target for the scene loader (libFuzzer's LLVMFuzzerTestOneInput): the input is a scene
 * text, optionally followed by a NUL and one --set override; scene_parse must either accept it
 * (then scene_build builds a model) or reject it with a message naming a key path, never crash
 * or leak. A beam scene goes on to scene_build_beam (which must accept it or name the
 * key path) and, for a modest grid, beam_model_new. Hostile values (NaN/Inf and denormals
 * through the override, huge N, negatives, deep nesting, duplicate keys, wrong types) are in
 * the seed corpus. Under clang with the sanitizers it is a libFuzzer binary run for a few seconds
 * from the seed corpus; elsewhere a small main() replays the corpus (files or directories). */
#include "beam.h"
#include "scene.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size > 1 << 16)
        return 0;
    char *buf = malloc(size + 1);
    if (!buf)
        return 0;
    memcpy(buf, data, size);
    buf[size] = 0;
    size_t tlen = strlen(buf);
    const char *set = tlen < size ? buf + tlen + 1 : NULL;
    char err[512];
    cJSON *t = scene_parse("fuzz.json", buf, &set, set ? 1 : 0, err, sizeof err);
    if (t) {
        scene_info info;
        sim_model m;
        /* a model is built only for modest sizes: the loader allows up to 1e6 links */
        const cJSON *f = cJSON_GetObjectItem(t, "filament");
        const cJSON *n = f ? cJSON_GetObjectItem(f, "links") : NULL;
        const cJSON *mdl = cJSON_GetObjectItem(t, "model");
        if (cJSON_IsString(mdl) && !strcmp(mdl->valuestring, "beam")) {
            beam_params p;
            beam_params_default(&p);
            if (scene_build_beam(t, &p, err, sizeof err) == 0) {
                if (p.grid <= 10000) {
                    beam_model *bm = beam_model_new(&p, err, sizeof err);
                    beam_model_free(bm);
                }
            } else if (!err[0] || err[0] == ' ') {
                abort(); /* a beam rejection names its key path */
            }
        } else if (n && cJSON_IsNumber(n) && n->valuedouble <= 10000 &&
                   scene_build(t, &m, &info) == 0) {
            sim_model_free(&m);
        }
        cJSON_Delete(t);
    } else if (strncmp(err, "fuzz.json: ", 11) != 0) {
        abort(); /* every rejection names the scene and a key path */
    }
    free(buf);
    return 0;
}

#ifndef CILIUM_LIBFUZZER
/* Replay: each argument is an input file or a directory of them. */
#include "fuzz_replay.h"

int main(int argc, char **argv)
{
    return fuzz_replay_main("fuzz_scene", argc, argv);
}
#endif
