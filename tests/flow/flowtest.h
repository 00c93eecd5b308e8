/* flowtest.h: helpers of tests/flow (header-only, static): the rig's scene as a model, a run
 * recorded into a flow table, a fluid of given blobs (free space, or the model's wall), the
 * largest difference of two arrays. */
#ifndef CILIUM_FLOWTEST_H
#define CILIUM_FLOWTEST_H

#include "flow.h"
#include "scene.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define FT_PI 3.14159265358979323846

/* The rig (scenes/rig.json) with overrides ("key=value"); 0 or -1. */
static inline int ft_model(sim_model *m, const char *const *ov, size_t n)
{
    static const char *const rig =
        "{\"units\":\"si\",\"model\":\"links\",\"filament\":{\"link_lengths\":[0.012,0.016,"
        "0.016,0.016],\"radius\":0.002,\"stiffness\":{\"law\":\"hinge\",\"E\":0.0},"
        "\"limits\":{\"min_deg\":-90,\"max_deg\":0,\"method\":\"events\"}},\"fluid\":{"
        "\"viscosity\":1.4,\"coefficients\":\"slender\"},\"actuation\":{\"profile\":\"sine\","
        "\"amplitude\":1.5707963267948966,\"period\":10.0},\"solver\":{\"rtol\":1e-7,"
        "\"atol\":1e-9},\"run\":{\"periods\":2,\"samples_per_period\":40}}";
    char err[512];
    cJSON *t = scene_parse("rig.json", rig, ov, n, err, sizeof err);
    if (!t) {
        fprintf(stderr, "%s\n", err);
        return -1;
    }
    scene_info info;
    int rc = scene_build(t, m, &info);
    cJSON_Delete(t);
    return rc;
}

/* Run m and keep its last complete period's forces (eps, sub) in tb (allocated); 0 or -1. */
static inline int ft_record(const sim_model *m, double eps, int sub, flow_table *tb)
{
    flow_recorder r;
    if (flow_recorder_init(&r, m, eps, sub))
        return -1;
    sim_data *d = sim_data_new(m);
    sim_observer ob = { flow_recorder_sample, flow_recorder_end_period, &r };
    sim_run_info ri;
    int rc = d && sim_run(d, &ob, &ri) == SIM_OK && !r.failed && r.complete > 0 ? 0 : -1;
    if (rc)
        fprintf(stderr, "ft_record: %s %s\n", d ? sim_data_error(d) : "no memory", r.err);
    sim_data_free(d);
    if (!rc) {
        *tb = r.last;
        r.last.y = NULL; /* handed over */
    }
    flow_recorder_free(&r);
    return rc;
}

/* Free space: blobs of size eps in viscosity mu. */
static inline flow_fluid ft_free_fluid(double eps, double mu)
{
    flow_fluid fl;
    memset(&fl, 0, sizeof fl);
    fl.eps = eps;
    fl.mu = mu;
    return fl;
}

/* The model's blobs and viscosity, in free space. */
static inline flow_fluid ft_model_fluid(const sim_model *m)
{
    return ft_free_fluid(m->hydro.eps, m->hydro.mu);
}

/* The model's blobs and viscosity above its no-slip wall. */
static inline flow_fluid ft_wall_fluid(const sim_model *m)
{
    flow_fluid fl = ft_model_fluid(m);
    fl.kind = FLOW_B_WALL;
    fl.plane = m->hydro.wall;
    return fl;
}

/* max_i |a_i - b_i| */
static inline double ft_maxdiff(const double *a, const double *b, size_t n)
{
    double m = 0.0;
    for (size_t i = 0; i < n; i++)
        m = fmax(m, fabs(a[i] - b[i]));
    return m;
}

#endif
