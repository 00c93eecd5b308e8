/* kymo_known.c: renders `cilium sim`'s kymograph from known curvatures (the rig's three joints
 * held at kappa = -100, 0 and -50 1/m for a whole period) into DIR/kymograph.png, for
 * check_kymograph.py to read back: the data lie in [-100, 0] while the colour bar spans
 * -100..+100, so a plot that stretched its colours over the data's min..max paints kappa = 0
 * in the bar's colour at +100. Usage: kymo_known DIR. */
#include "plot.h"
#include "scene.h"
#include "sim.h"

#include <cjson/cJSON.h>
#include <stdio.h>
#include <stdlib.h>

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: kymo_known DIR\n");
        return 2;
    }
    char err[512];
    cJSON *tree = scene_load(CILIUM_SOURCE_DIR "/scenes/rig.json", NULL, 0, err, sizeof err);
    sim_model m;
    scene_info info;
    if (!tree || scene_build(tree, &m, &info)) {
        fprintf(stderr, "kymo_known: %s\n", tree ? "scene_build failed" : err);
        cJSON_Delete(tree);
        return 1;
    }
    cJSON_Delete(tree);
    size_t N = m.fil.n_links;
    if (N != 4) {
        fprintf(stderr, "kymo_known: the rig has %zu links, expected 4\n", N);
        sim_model_free(&m);
        return 1;
    }
    const double kappa[3] = { -100.0, 0.0, -50.0 }; /* 1/m, joints base to tip */
    plot_series *p = plot_series_new(&m);
    double x[5] = { 0 }, y[5] = { 0 }, alpha[3];
    for (size_t i = 0; i < 3; i++)
        alpha[i] = kappa[i] * fil_joint_length(&m.fil, i);
    for (int s = 0; s < m.samples_per_period; s++) {
        for (size_t k = 1; k <= N; k++)
            x[k] = x[k - 1] + m.h[k - 1]; /* any shape: only the kymograph is read back */
        plot_series_add(p, &m, m.drive.period * s / m.samples_per_period, x, y, alpha);
    }
    plot_series_set_si(p, 1);
    int rc = plot_series_write(p, &m, argv[1], err, sizeof err);
    if (rc)
        fprintf(stderr, "kymo_known: %s\n", err);
    plot_series_free(p);
    sim_model_free(&m);
    return rc ? 1 : 0;
}
