/* cmd_sim_test.h: `cilium sim` driven in-process by tests (cmd_sim with an argv): a scene
 * written into a test's folder, a run with up to two --set overrides into a subfolder, and
 * the run's summary.json read back. Header-only, after test.h; the caller owns dir (a
 * mkdtemp folder) and deletes the cJSON it gets. */
#ifndef CILIUM_CMD_SIM_TEST_H
#define CILIUM_CMD_SIM_TEST_H

#include "cmd_sim.h"
#include "test.h"

#include <cjson/cJSON.h>
#include <stdio.h>
#include <stdlib.h>

/* Write text into dir/name. */
static inline void cst_write_file(const char *dir, const char *name, const char *text)
{
    char p[512];
    snprintf(p, sizeof p, "%s/%s", dir, name);
    FILE *f = fopen(p, "w");
    CHECK(f != NULL);
    if (!f)
        return;
    fputs(text, f);
    fclose(f);
}

/* cilium sim dir/scene [--set set1] [--set set2] --out dir/out; its exit status. */
static inline int cst_run(const char *dir, const char *scene, const char *set1, const char *set2,
                          const char *out)
{
    char sp[512], op[512];
    snprintf(sp, sizeof sp, "%s/%s", dir, scene);
    snprintf(op, sizeof op, "%s/%s", dir, out);
    char *argv[10];
    int argc = 0;
    argv[argc++] = "sim";
    argv[argc++] = sp;
    argv[argc++] = "--out";
    argv[argc++] = op;
    if (set1) {
        argv[argc++] = "--set";
        argv[argc++] = (char *)set1;
    }
    if (set2) {
        argv[argc++] = "--set";
        argv[argc++] = (char *)set2;
    }
    argv[argc] = NULL;
    return cmd_sim(argc, argv);
}

/* dir/out/summary.json parsed, or NULL. */
static inline cJSON *cst_summary(const char *dir, const char *out)
{
    char p[512];
    snprintf(p, sizeof p, "%s/%s/summary.json", dir, out);
    char *text = test_read_file(p, NULL);
    cJSON *j = text ? cJSON_Parse(text) : NULL;
    free(text);
    return j;
}

#endif
