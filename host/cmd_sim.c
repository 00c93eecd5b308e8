/* cmd_sim.c: `cilium sim` (see cmd_sim.h). Loads and validates the scene, dispatches on its
 * model (one point: the N-link simulator here, the beam solver in beam_report.c), runs it with
 * the observers the outputs need, and writes summary.json and the CSV series. */
#include "cmd_sim.h"

#include "beam_report.h"
#include "periodic_report.h"

#include "plot.h"
#include "scene.h"
#include "scene_schema.h"
#include "sim.h"

#include <cjson/cJSON.h>
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#define MAX_SETS 64

static void usage(FILE *f)
{
    fprintf(f, "usage: cilium sim SCENE [--set key.path=value]... [--out DIR]\n"
               "       cilium sim --keys   (every scene key: type, unit, default, range)\n"
               "  run a scene; writes DIR/summary.json (default DIR: out) and the CSV series\n"
               "  the scene's outputs ask for (tip, shape, curvature, pin_force, energy,\n"
               "  plots). Metrics: tip_amplitude, K, K_max, s_max, pin_force_mean,\n"
               "  pin_force_ratio. Exit 0 ok, 1 the run failed, 2 bad usage or scene.\n");
}

/* Observer of the main run: CSV series and the per-period analysis. */
typedef struct {
    const sim_model *m;
    unsigned outputs;
    FILE *tip, *shape, *curv, *pin, *energy;
    sim_analysis an;
    double *x, *y, *dalpha, *mom; /* [N+1], [N+1], [N-1], [N-1] */
    plot_series *plot;            /* samples kept for the plots, or NULL */
} run_obs;

static void obs_sample(void *ctx, sim_data *d, int period, int sample, double t)
{
    run_obs *o = ctx;
    const sim_model *m = o->m;
    size_t N = m->fil.n_links;
    const double *al = sim_alpha(d);
    double th, dth;
    sim_base(d, &th, &dth);
    if (o->outputs & (SCENE_OUT_TIP | SCENE_OUT_K | SCENE_OUT_PIN_FORCE))
        sim_analysis_sample(&o->an, d, period, sample < o->an.spp ? sample : 0, t);
    if (o->tip || o->shape || o->plot)
        fil_positions(&m->fil, th, al, o->x, o->y);
    if (o->tip)
        fprintf(o->tip, "%.10g,%.10g,%.10g\n", t, o->x[N], o->y[N]);
    if (o->shape) {
        fprintf(o->shape, "%.10g", t);
        for (size_t k = 0; k <= N; k++)
            fprintf(o->shape, ",%.10g,%.10g", o->x[k], o->y[k]);
        fputc('\n', o->shape);
    }
    if (o->curv) {
        fprintf(o->curv, "%.10g", t);
        for (size_t i = 0; i + 1 < N; i++)
            fprintf(o->curv, ",%.10g", al[i] / fil_joint_length(&m->fil, i));
        fputc('\n', o->curv);
    }
    if (o->pin || o->energy) {
        fil_out out = { o->dalpha, o->mom, NULL, { 0, 0 }, 0, 0, 0, 0 };
        sim_solve_now(d, &out);
        if (o->pin)
            fprintf(o->pin, "%.10g,%.10g,%.10g,%.10g,%.10g\n", t, out.F_pin[0], out.F_pin[1],
                    hypot(out.F_pin[0], out.F_pin[1]), out.M_act);
        if (o->energy)
            fprintf(o->energy, "%.10g,%.10g,%.10g,%.10g,%.10g\n", t, th, out.M_act * dth, out.D,
                    out.P_el);
    }
    if (o->plot)
        plot_series_add(o->plot, m, t, o->x, o->y, al);
}

static void obs_end_period(void *ctx, sim_data *d, int period)
{
    run_obs *o = ctx;
    sim_analysis_end_period(&o->an, d, period);
}

static FILE *open_csv(FILE *log, const char *dir, const char *name, const char *header, int *fail)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "w");
    if (!f) {
        fprintf(log, "cilium sim: %s: %s\n", path, strerror(errno));
        *fail = 1;
        return NULL;
    }
    fprintf(f, "%s\n", header);
    return f;
}

/* run.mode periodic: the symmetric reference starts on its own orbit too. */
typedef struct {
    FILE *log;
    cJSON *sum;
    int periodic;
    periodic_result pr;
} ref_start_ctx;

static int ref_start(void *ctx, sim_model *ref, double *t0, const double **alpha0, char *why,
                     size_t whylen)
{
    ref_start_ctx *c = ctx;
    if (!c->periodic)
        return 0;
    /* the reference's orbit; the reference then runs one period from it */
    if (periodic_report_links(c->log, ref, c->sum, "periodic_reference", &c->pr, t0)) {
        snprintf(why, whylen, "symmetric reference: %s", c->pr.msg);
        return -1;
    }
    *alpha0 = c->pr.orbit;
    return 0;
}

static void ref_end(void *ctx)
{
    ref_start_ctx *c = ctx;
    periodic_result_free(&c->pr);
}

static void add_stats(cJSON *js, sim_data *d, const sim_run_info *info)
{
    sim_stats s;
    sim_get_stats(d, &s);
    cJSON_AddNumberToObject(js, "steps", (double)s.steps);
    cJSON_AddNumberToObject(js, "rhs_evals", (double)s.rhs_evals);
    cJSON_AddNumberToObject(js, "jac_evals", (double)s.jac_evals);
    cJSON_AddNumberToObject(js, "lin_rhs_evals", (double)s.lin_rhs_evals);
    cJSON_AddNumberToObject(js, "root_evals", (double)s.root_evals);
    cJSON_AddNumberToObject(js, "err_test_fails", (double)s.err_test_fails);
    cJSON_AddNumberToObject(js, "nonlin_conv_fails", (double)s.nonlin_fails);
    cJSON_AddNumberToObject(js, "events", (double)s.events);
    cJSON_AddNumberToObject(js, "reinits", (double)s.reinits);
    cJSON_AddNumberToObject(js, "wall_s", info->wall_s);
}

static int write_json(FILE *log, const char *dir, cJSON *js)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/summary.json", dir);
    char *txt = cJSON_Print(js);
    FILE *f = txt ? fopen(path, "w") : NULL;
    int ok = f && fputs(txt, f) >= 0 && fputc('\n', f) != EOF;
    if (f && fclose(f))
        ok = 0;
    cJSON_free(txt);
    if (!ok)
        fprintf(log, "cilium sim: %s: cannot write\n", path);
    return ok ? 0 : -1;
}

/* The N-link model: run, metrics, outputs. Returns the exit status. */
static int sim_links(FILE *log, const char *scene_path, cJSON *tree, const scene_info *info,
                     const char *dir)
{
    sim_model m;
    scene_info bi;
    if (scene_build(tree, &m, &bi)) {
        fprintf(log, "cilium sim: %s: out of memory\n", scene_path);
        return 1;
    }
    size_t N = m.fil.n_links;
    unsigned outs = info->outputs;
    cJSON *sum = cJSON_CreateObject();
    cJSON_AddItemToObject(sum, "scene", cJSON_Duplicate(tree, 1));
    cJSON *warn = cJSON_AddArrayToObject(sum, "warnings");
    if (info->secant_ill_posed) {
        char w[400];
        snprintf(w, sizeof w,
                 "tanh-secant law with E_L/E_R = %g > %.3f: dm/dkappa < 0 on a band of negative "
                 "curvature, each joint is bistable and the continuum limit is ill-posed; "
                 "results depend on N. Consider tanh-tangent or hinge.",
                 m.fil.law.E_L / m.fil.law.E_R, FIL_LAW_SECANT_RATIO_LIMIT);
        cJSON_AddItemToArray(warn, cJSON_CreateString(w));
    }

    run_obs o;
    memset(&o, 0, sizeof o);
    o.m = &m;
    o.outputs = outs;
    int fail = 0;
    if (outs & SCENE_OUT_TIP)
        o.tip = open_csv(log, dir, "tip.csv", "t,x,y", &fail);
    if (outs & SCENE_OUT_SHAPE)
        o.shape = open_csv(log, dir, "shape.csv", "t,x0,y0,...,xN,yN (joint positions)", &fail);
    if (outs & SCENE_OUT_CURVATURE)
        o.curv = open_csv(log, dir, "curvature.csv", "t,kappa_1..kappa_{N-1} (joints base to tip)",
                          &fail);
    if (outs & SCENE_OUT_PIN_FORCE)
        o.pin = open_csv(log, dir, "pin_force.csv", "t,Fx,Fy,|F|,M_act", &fail);
    if (outs & SCENE_OUT_ENERGY)
        o.energy = open_csv(log, dir, "energy.csv", "t,theta0,P_act,D,P_el", &fail);
    o.x = calloc(2 * (N + 1) + 2 * N, sizeof(double));
    if (fail || !o.x || sim_analysis_init(&o.an, &m)) {
        fprintf(log, "cilium sim: cannot set up outputs\n");
        FILE *fs[] = { o.tip, o.shape, o.curv, o.pin, o.energy };
        for (size_t i = 0; i < sizeof fs / sizeof fs[0]; i++)
            if (fs[i])
                fclose(fs[i]);
        sim_analysis_free(&o.an);
        free(o.x);
        cJSON_Delete(sum);
        sim_model_free(&m);
        return 1;
    }
    o.an.no_force = !(outs & (SCENE_OUT_PIN_FORCE | SCENE_OUT_K)); /* the tip alone: no solve */
    o.y = o.x + N + 1;
    o.dalpha = o.y + N + 1;
    o.mom = o.dalpha + N;
    if (outs & SCENE_OUT_PLOTS)
        o.plot = plot_series_new(&m);

    /* run.mode periodic: the orbit first (it sets the model to one period from the orbit),
     * then the run, whose data copies the model as it then is */
    periodic_result pr;
    memset(&pr, 0, sizeof pr);
    double t0 = 0.0;
    int pfail = info->periodic && periodic_report_links(log, &m, sum, "periodic", &pr, &t0);
    sim_data *d = sim_data_new(&m);
    sim_observer ob = { obs_sample, obs_end_period, &o };
    sim_run_info ri;
    memset(&ri, 0, sizeof ri);
    sim_status st = pfail ? SIM_ERR_SOLVER
                    : d   ? sim_run_from(d, t0, pr.orbit, &ob, &ri)
                          : SIM_ERR_NOMEM;
    FILE *files[] = { o.tip, o.shape, o.curv, o.pin, o.energy };
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++)
        if (files[i])
            fclose(files[i]);

    cJSON *run = cJSON_AddObjectToObject(sum, "run");
    cJSON_AddNumberToObject(run, "periods_run", ri.periods_run);
    cJSON_AddBoolToObject(run, "stopped_periodic", ri.stopped_periodic);
    if (isfinite(ri.periodic_diff))
        cJSON_AddNumberToObject(run, "periodic_diff", ri.periodic_diff);
    cJSON_AddNumberToObject(run, "t_end", ri.t_end);
    cJSON_AddStringToObject(run, "status", st == SIM_OK ? "ok" : "failed");
    if (st != SIM_OK)
        cJSON_AddStringToObject(run, "error",
                                pfail ? pr.msg
                                : d   ? sim_data_error(d)
                                      : "out of memory");
    cJSON *stats = cJSON_AddObjectToObject(sum, "stats");
    if (d)
        add_stats(stats, d, &ri);

    cJSON *met = cJSON_AddObjectToObject(sum, "metrics");
    int rc = st == SIM_OK ? 0 : 1;
    /* the oscillatory Reynolds number rho L^2 / (mu T), when the scene gives the density
     * (the Stokes model itself does not use it) */
    const cJSON *rho = cJSON_GetObjectItemCaseSensitive(
        cJSON_GetObjectItemCaseSensitive(tree, "fluid"), "density");
    const cJSON *mu = cJSON_GetObjectItemCaseSensitive(
        cJSON_GetObjectItemCaseSensitive(tree, "fluid"), "viscosity");
    if (cJSON_IsNumber(rho) && cJSON_IsNumber(mu)) {
        double L = 0.0;
        for (size_t k = 0; k < N; k++)
            L += m.h[k];
        cJSON_AddNumberToObject(met, "reynolds_oscillatory",
                                rho->valuedouble * L * L / (mu->valuedouble * m.drive.period));
    }
    if (st == SIM_OK && o.an.complete > 0) {
        /* metrics only for what the outputs ask (the analysis observer runs only then) */
        if (outs & SCENE_OUT_TIP)
            cJSON_AddNumberToObject(met, "tip_amplitude", o.an.tip_amplitude);
        if (outs & (SCENE_OUT_PIN_FORCE | SCENE_OUT_K))
            cJSON_AddNumberToObject(met, "pin_force_mean", o.an.pin_force_mean);
        if (outs & SCENE_OUT_PIN_FORCE)
            cJSON_AddItemToObject(met, "pump_force", cJSON_CreateDoubleArray(o.an.pump_force, 2));
        if (outs & SCENE_OUT_K) {
            /* the symmetric reference: the analysis stage in sim/ (sim_reference.c) */
            sim_reference ref;
            ref_start_ctx refctx = { log, sum, info->periodic, { 0 } };
            switch (sim_reference_run_from(&m, &o.an, ref_start, ref_end, &refctx, &ref)) {
            case SIM_REF_FAILED:
                fprintf(log, "cilium sim: %s\n", ref.error);
                rc = 1;
                break;
            case SIM_REF_NONE:
                cJSON_AddItemToArray(warn, cJSON_CreateString(ref.error));
                break;
            case SIM_REF_NO_K:
            case SIM_REF_OK:
                if (ref.status == SIM_REF_OK) {
                    cJSON_AddNumberToObject(met, "K", ref.K);
                    cJSON_AddNumberToObject(met, "K_max", ref.K_max);
                    cJSON_AddNumberToObject(met, "s_max", ref.s_max);
                } else {
                    cJSON_AddItemToArray(warn, cJSON_CreateString(ref.error));
                }
                cJSON_AddNumberToObject(met, "pin_force_mean_sym", ref.pin_force_mean_sym);
                cJSON_AddNumberToObject(met, "pin_force_ratio", ref.pin_force_ratio);
                cJSON *rs = cJSON_AddObjectToObject(stats, "reference");
                cJSON_AddNumberToObject(rs, "wall_s", ref.info.wall_s);
                cJSON_AddNumberToObject(rs, "periods_run", ref.info.periods_run);
                break;
            }
        }
    }
    if (st != SIM_OK)
        fprintf(log, "cilium sim: %s: run failed: %s (partial outputs in %s)\n", scene_path,
                pfail ? pr.msg
                : d   ? sim_data_error(d)
                      : "out of memory",
                dir);
    if (o.plot && st == SIM_OK) {
        char perr[256];
        if (plot_series_write(o.plot, &m, dir, perr, sizeof perr)) {
            char w[300];
            snprintf(w, sizeof w, "plots: %s", perr);
            cJSON_AddItemToArray(warn, cJSON_CreateString(w));
            fprintf(log, "cilium sim: %s\n", w);
        }
    }
    if (write_json(log, dir, sum))
        rc = 1;
    cJSON_Delete(sum);
    plot_series_free(o.plot);
    sim_data_free(d);
    sim_analysis_free(&o.an);
    free(o.x);
    periodic_result_free(&pr);
    sim_model_free(&m);
    return rc;
}

int cmd_sim_run_tree(FILE *log, const char *name, cJSON *tree, const char *dir)
{
    char err[512];
    scene_info info;
    if (scene_validate(name, tree, &info, err, sizeof err)) {
        fprintf(log, "cilium sim: %s\n", err);
        return 2;
    }
    if (mkdir(dir, 0777) && errno != EEXIST) {
        fprintf(log, "cilium sim: %s: %s\n", dir, strerror(errno));
        return 1;
    }
    int rc;
    /* the one dispatch point on the model */
    switch (info.model) {
    case SCENE_MODEL_LINKS:
        rc = sim_links(log, name, tree, &info, dir);
        break;
    case SCENE_MODEL_BEAM:
        rc = info.periodic ? periodic_report_beam_scene(tree, dir, err, sizeof err)
                           : beam_report_run_scene(tree, dir, NULL, err, sizeof err);
        if (rc != 0)
            fprintf(log, "cilium sim: %s: %s\n", name, err);
        break;
    default:
        fprintf(log, "cilium sim: %s: unknown model\n", name);
        rc = 2;
        break;
    }
    return rc;
}

int cmd_sim(int argc, char **argv)
{
    static const struct option opts[] = { { "set", required_argument, NULL, 's' },
                                          { "out", required_argument, NULL, 'o' },
                                          { "help", no_argument, NULL, 'h' },
                                          { "keys", no_argument, NULL, 'k' },
                                          { NULL, 0, NULL, 0 } };
    const char *sets[MAX_SETS];
    size_t nsets = 0;
    const char *dir = "out";
    int c;
    optind = 1;
    while ((c = getopt_long(argc, argv, "s:o:hk", opts, NULL)) != -1) {
        switch (c) {
        case 's':
            if (nsets == MAX_SETS) {
                fprintf(stderr, "cilium sim: too many --set (max %d)\n", MAX_SETS);
                return 2;
            }
            sets[nsets++] = optarg;
            break;
        case 'o':
            dir = optarg;
            break;
        case 'h':
            usage(stdout);
            return 0;
        case 'k':
            /* the scene schema as docs/scene-keys.md's table */
            scene_schema_print(stdout);
            return fflush(stdout) || ferror(stdout) ? 1 : 0;
        default:
            usage(stderr);
            return 2;
        }
    }
    if (optind != argc - 1) {
        usage(stderr);
        return 2;
    }
    const char *path = argv[optind];
    char err[512];
    cJSON *tree = scene_load(path, sets, nsets, err, sizeof err);
    if (!tree) {
        fprintf(stderr, "cilium sim: %s\n", err);
        return 2;
    }
    int rc = cmd_sim_run_tree(stderr, path, tree, dir);
    cJSON_Delete(tree);
    return rc;
}
