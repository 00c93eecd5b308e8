/* cmd_sweep.c: `cilium sweep` (see cmd_sweep.h). Parses the grid, loads and validates every
 * point's scene up front (serially: cJSON's parser keeps a global error pointer), runs the points
 * not yet done in parallel, each into its own directory with its own tree, model and data, then
 * writes sweep.csv and the maps from the points' records, serially. */
#include "cmd_sweep.h"

#include "cli_log.h"
#include "cmd_sim.h"
#include "sweep_label.h"
#include "out.h"
#include "periodic_report.h"
#include "plot.h"
#include "scene.h"
#include "sweep_continuation.h"

#include <cjson/cJSON.h>
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <plplot/plplot.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <dirent.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#ifdef _OPENMP
#include <omp.h>
#endif

#define MAX_SETS     64
#define MAX_AXES     8
#define MAX_METRICS  64
#define MAX_MAPS     16
#define RATIO_KEY    "filament.stiffness.ratio"
#define SPEC_VERSION 1

static void usage(FILE *f)
{
    fprintf(f,
            "usage: cilium sweep SCENE --grid key.path=VALUES [--grid ...] [--set key.path=v]...\n"
            "                    [--out DIR] [--metric NAME]... [--map NAME]... [--threads N]\n"
            "                    [--max-points K] [--title TEXT] [--force] [--quiet | --verbose]\n"
            "                    [--no-continuation]\n"
            "  runs every point of the Cartesian grid as `cilium sim` would, into\n"
            "  DIR/points/<index>/ (default DIR: sweep), in parallel; writes DIR/sweep.csv\n"
            "  (index, grid values, status, metrics, wall_s) and DIR/map-<NAME>.png (a heat map\n"
            "  over the first two grid keys, a line plot for one key; a key whose values\n"
            "  are log-spaced gets a logarithmic axis). sweep.csv's ill_posed column is 1\n"
            "  at a point whose law is ill-posed (tanh-secant above E_L/E_R = 11.016).\n"
            "  VALUES: v1,v2,...  lin:a:b:n  log:a:b:n.  filament.stiffness.ratio=R means\n"
            "  E_L = R x E_R. --metric: a key of summary.metrics, or a dotted path in the\n"
            "  summary (run.periods_run, stats.steps); default every number in metrics. An\n"
            "  unknown metric is refused (exit 2).\n"
            "  --map: metrics to plot, one PNG each (default K, else the first column). A DIR\n"
            "  holding the same sweep is resumed (points with a record are not rerun); another\n"
            "  sweep's DIR is refused, and so is a DIR holding other files unless --force.\n"
            "  --max-points: run at most K points now (resume later). --quiet: no progress;\n"
            "  --verbose: a line per point.\n"
            "  run.mode periodic: the points run in the grid's snake order, each orbit the\n"
            "  Newton guess of the next point (continuation; one chain per thread);\n"
            "  --no-continuation: every point from its own spin-up.\n"
            "  Exit 0 all points ran, 1 some failed, 2 bad usage, grid or scene.\n");
}

/* ---- the grid ---------------------------------------------------------------------------- */

typedef struct {
    char key[160];
    int n;
    char **text; /* [n] values as passed to the scene (strings, numbers as text) */
    double *num; /* [n] numbers (NAN for strings) */
    int numeric; /* every value a number */
    int log;     /* log-spaced: a log: range, or a positive list more even in log than linear */
} axis;

/* Shortest decimal text that reads back as v exactly. */
static void fmt_exact(char *buf, size_t len, double v)
{
    for (int p = 1; p <= 17; p++) {
        snprintf(buf, len, "%.*g", p, v);
        if (strtod(buf, NULL) == v || isnan(v))
            return;
    }
}

/* dir/name into buf (cap bytes); -1 when it does not fit. */
static int pjoin(char *buf, size_t cap, const char *dir, const char *name)
{
    int n = snprintf(buf, cap, "%s/%s", dir, name);
    return n < 0 || (size_t)n >= cap ? -1 : 0;
}

static int parse_double(const char *s, double *v)
{
    char *end;
    errno = 0;
    *v = strtod(s, &end);
    return end != s && *end == 0 && errno != ERANGE && isfinite(*v);
}

/* Coefficient of variation of successive differences (spread of the spacing). */
static double spacing_cv(const double *x, int n)
{
    double m = 0, s = 0;
    for (int i = 1; i < n; i++)
        m += x[i] - x[i - 1];
    m /= n - 1;
    for (int i = 1; i < n; i++)
        s += (x[i] - x[i - 1] - m) * (x[i] - x[i - 1] - m);
    return m != 0 ? sqrt(s / (n - 1)) / fabs(m) : INFINITY;
}

static void axis_free(axis *a)
{
    for (int i = 0; a->text && i < a->n; i++)
        free(a->text[i]);
    free(a->text);
    free(a->num);
    memset(a, 0, sizeof *a);
}

static int axis_alloc(axis *a, int n)
{
    a->n = n;
    a->text = calloc((size_t)n, sizeof *a->text);
    a->num = calloc((size_t)n, sizeof *a->num);
    return a->text && a->num ? 0 : -1;
}

/* "key=VALUES" into a; on error a message naming the argument. */
static int axis_parse(axis *a, const char *arg, char *err, size_t errlen)
{
    memset(a, 0, sizeof *a);
    const char *eq = strchr(arg, '=');
    if (!eq || eq == arg || (size_t)(eq - arg) >= sizeof a->key) {
        snprintf(err, errlen, "--grid %s: wants key.path=VALUES", arg);
        return -1;
    }
    memcpy(a->key, arg, (size_t)(eq - arg));
    a->key[eq - arg] = 0;
    const char *v = eq + 1;
    if (!*v) {
        snprintf(err, errlen, "--grid %s: empty list of values", arg);
        return -1;
    }
    if (!strncmp(v, "lin:", 4) || !strncmp(v, "log:", 4)) {
        int lg = v[1] == 'o';
        char buf[256], *f[4], *save = NULL;
        snprintf(buf, sizeof buf, "%s", v + 4);
        int nf = 0;
        for (char *t = strtok_r(buf, ":", &save); t && nf < 4; t = strtok_r(NULL, ":", &save))
            f[nf++] = t;
        double lo, hi, dn;
        if (nf != 3 || strtok_r(NULL, ":", &save) || !parse_double(f[0], &lo) ||
            !parse_double(f[1], &hi) || !parse_double(f[2], &dn)) {
            snprintf(err, errlen, "--grid %s: a range is %s:a:b:n with numbers a, b, n", arg,
                     lg ? "log" : "lin");
            return -1;
        }
        if (dn != floor(dn) || dn < 2 || dn > 100000) {
            snprintf(err, errlen, "--grid %s: n must be an integer in [2, 100000] (got %s)", arg,
                     f[2]);
            return -1;
        }
        if (lg && (lo <= 0 || hi <= 0)) {
            snprintf(err, errlen, "--grid %s: a log range needs a > 0 and b > 0", arg);
            return -1;
        }
        int n = (int)dn;
        if (axis_alloc(a, n))
            goto nomem;
        for (int i = 0; i < n; i++) {
            double s = (double)i / (n - 1), x;
            if (i == 0)
                x = lo;
            else if (i == n - 1)
                x = hi;
            else
                x = lg ? pow(10.0, log10(lo) + s * (log10(hi) - log10(lo))) : lo + s * (hi - lo);
            char t[32];
            fmt_exact(t, sizeof t, x);
            a->num[i] = strtod(t, NULL);
            if (!(a->text[i] = strdup(t)))
                goto nomem;
        }
        a->numeric = 1;
        a->log = lg;
        return 0;
    }
    int n = 1;
    for (const char *c = v; *c; c++)
        n += *c == ',';
    if (axis_alloc(a, n))
        goto nomem;
    a->numeric = 1;
    const char *s = v;
    for (int i = 0; i < n; i++) {
        const char *e = strchr(s, ',');
        size_t len = e ? (size_t)(e - s) : strlen(s);
        if (len == 0) {
            snprintf(err, errlen, "--grid %s: empty value (item %d of the list)", arg, i + 1);
            axis_free(a);
            return -1;
        }
        if (!(a->text[i] = strndup(s, len)))
            goto nomem;
        if (!parse_double(a->text[i], &a->num[i])) {
            a->num[i] = NAN;
            a->numeric = 0;
        }
        s = e ? e + 1 : s + len;
    }
    if (a->numeric && n == 2 && a->num[0] > 0 && a->num[1] > 0) {
        /* two values a decade or more apart: a log axis (a linear one would put a cell edge
         * below zero) */
        double r = a->num[1] / a->num[0];
        a->log = r >= 10 || r <= 0.1;
    }
    if (a->numeric && n >= 3) {
        int pos = 1;
        for (int i = 0; i < n; i++)
            pos = pos && a->num[i] > 0;
        if (pos) {
            double lg[64];
            int m = n < 64 ? n : 64;
            for (int i = 0; i < m; i++)
                lg[i] = log10(a->num[i]);
            a->log = spacing_cv(lg, m) < spacing_cv(a->num, m);
        }
    }
    return 0;
nomem:
    axis_free(a);
    snprintf(err, errlen, "--grid %s: out of memory", arg);
    return -1;
}

/* ---- options ------------------------------------------------------------------------------ */

typedef struct {
    const char *scene;
    const char *dir;
    const char *sets[MAX_SETS];
    int nsets;
    axis axes[MAX_AXES];
    int naxes;
    const char *metrics[MAX_METRICS];
    int nmetrics;
    const char *maps[MAX_MAPS];
    int nmaps;
    int threads;
    long max_points;
    const char *title;
    long npoints;
    int force, verbosity;
    int si; /* the base scene's units are "si" (the maps' axis units) */
    int no_continuation;
} sweep_opts;

/* The metrics a point's summary.metrics may hold (cmd_sim.c's N-link ones, beam_report.c's):
 * a bare --metric or --map name must be one of them (or NAME_i of an array one). */
static const char *const known_metrics[] = { "tip_amplitude",
                                             "K",
                                             "K_max",
                                             "s_max",
                                             "pin_force_mean",
                                             "pin_force_mean_sym",
                                             "pin_force_ratio",
                                             "pump_force",
                                             "pump_flux",
                                             "pump_efficiency",
                                             "pump_power",
                                             "pump_flux_per_cilium",
                                             "pump_efficiency_per_cilium",
                                             "tracer_drift_max",
                                             "reynolds_oscillatory",
                                             "decay_length",
                                             "decay_length_l2",
                                             "decay_length_0",
                                             "decay_length_ratio",
                                             "decay_length_0_l2",
                                             "decay_length_ratio_l2",
                                             "decay_length_ratio_harmonic_estimate",
                                             "curvature_min",
                                             "curvature_max",
                                             NULL };

/* A --metric/--map name that can exist: a known metric (or NAME_<digit>), or a dotted path into
 * the record's summary parts (metrics., run., stats.). */
static int metric_name_ok(const char *name)
{
    if (strchr(name, '.'))
        return !strncmp(name, "metrics.", 8) || !strncmp(name, "run.", 4) ||
               !strncmp(name, "stats.", 6);
    size_t n = strlen(name);
    for (size_t i = 0; known_metrics[i]; i++) {
        size_t k = strlen(known_metrics[i]);
        if (!strcmp(name, known_metrics[i]))
            return 1;
        if (n == k + 2 && !strncmp(name, known_metrics[i], k) && name[k] == '_' &&
            name[k + 1] >= '0' && name[k + 1] <= '9')
            return 1;
    }
    return 0;
}

static void known_metrics_list(FILE *f)
{
    for (size_t i = 0; known_metrics[i]; i++)
        fprintf(f, "%s%s", i ? ", " : "", known_metrics[i]);
}

/* Index -> value index along each axis (the first key varies slowest). */
static void point_coords(const sweep_opts *o, long index, int *c)
{
    for (int k = o->naxes - 1; k >= 0; k--) {
        c[k] = (int)(index % o->axes[k].n);
        index /= o->axes[k].n;
    }
}

/* ---- small file helpers ------------------------------------------------------------------- */

static char *read_text(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    size_t cap = 1 << 14, len = 0;
    char *buf = malloc(cap);
    while (buf) {
        size_t r = fread(buf + len, 1, cap - len - 1, f);
        len += r;
        if (len + 1 < cap)
            break;
        char *nb = realloc(buf, cap *= 2);
        if (!nb) {
            free(buf);
            buf = NULL;
        } else
            buf = nb;
    }
    fclose(f);
    if (buf)
        buf[len] = 0;
    return buf;
}

/* Write text to path through a temporary file and rename (a reader never sees half a file).
 * Returns 0, or -1 with err naming the file and the cause. */
static int write_atomic(const char *path, const char *text, char *err, size_t errlen)
{
    char tmp[4200];
    if (snprintf(tmp, sizeof tmp, "%s.tmp", path) >= (int)sizeof tmp) {
        snprintf(err, errlen, "%.1000s.tmp: path too long", path);
        return -1;
    }
    FILE *f = fopen(tmp, "w");
    if (!f) {
        snprintf(err, errlen, "%.1000s: %s", tmp, strerror(errno));
        return -1;
    }
    errno = 0;
    int ok = fputs(text, f) >= 0 && fflush(f) == 0 && !ferror(f);
    int e = errno;
    if (fclose(f) && ok)
        ok = 0, e = errno;
    if (!ok) {
        snprintf(err, errlen, "%.1000s: write failed: %s", tmp, e ? strerror(e) : "I/O error");
        remove(tmp);
        return -1;
    }
    if (rename(tmp, path)) {
        snprintf(err, errlen, "%.500s: cannot rename to %.500s: %s", tmp, path, strerror(errno));
        remove(tmp);
        return -1;
    }
    return 0;
}

/* cJSON_Parse is not reentrant (a global error pointer): one parse at a time. */
static cJSON *parse_locked(const char *text)
{
    cJSON *j;
#ifdef _OPENMP
#pragma omp critical(sweep_cjson_parse)
#endif
    j = cJSON_Parse(text);
    return j;
}

static cJSON *read_json(const char *path)
{
    char *t = read_text(path);
    cJSON *j = t ? parse_locked(t) : NULL;
    free(t);
    return j;
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* ---- points --------------------------------------------------------------------------------- */

/* The --set list of one point: the user's --set first, then the grid values (ratio as E_L). */
static int point_overrides(const sweep_opts *o, long index, double E_R_base, char **ov, int *nov,
                           char *err, size_t errlen)
{
    int c[MAX_AXES];
    point_coords(o, index, c);
    int n = 0;
    for (int i = 0; i < o->nsets; i++)
        ov[n++] = strdup(o->sets[i]);
    double E_R = E_R_base, ratio = NAN;
    for (int k = 0; k < o->naxes; k++) {
        const axis *a = &o->axes[k];
        if (!strcmp(a->key, RATIO_KEY)) {
            ratio = a->num[c[k]];
            continue;
        }
        if (!strcmp(a->key, "filament.stiffness.E_R") && a->numeric)
            E_R = a->num[c[k]];
        size_t len = strlen(a->key) + strlen(a->text[c[k]]) + 2;
        if ((ov[n] = malloc(len)))
            snprintf(ov[n], len, "%s=%s", a->key, a->text[c[k]]);
        n++;
    }
    if (!isnan(ratio)) {
        if (isnan(E_R)) {
            snprintf(err, errlen, "--grid %s: needs a tanh law with filament.stiffness.E_R",
                     RATIO_KEY);
            *nov = n;
            return -1;
        }
        char t[64], v[200];
        fmt_exact(t, sizeof t, ratio * E_R);
        snprintf(v, sizeof v, "filament.stiffness.E_L=%s", t);
        ov[n++] = strdup(v);
    }
    *nov = n;
    for (int i = 0; i < n; i++)
        if (!ov[i]) {
            snprintf(err, errlen, "out of memory");
            return -1;
        }
    return 0;
}

/* Remove "plots" from the scene's outputs (PLplot must not run in the parallel region). */
static void drop_plots(cJSON *tree)
{
    cJSON *outs = cJSON_GetObjectItemCaseSensitive(tree, "outputs");
    for (int i = cJSON_GetArraySize(outs) - 1; i >= 0; i--) {
        cJSON *e = cJSON_GetArrayItem(outs, i);
        if (cJSON_IsString(e) && !strcmp(e->valuestring, "plots"))
            cJSON_DeleteItemFromArray(outs, i);
    }
}

static const char *status_name(int rc)
{
    return rc == 0 ? "ok" : rc == 2 ? "bad-input" : "failed";
}

/* Run one point into pdir and write its record, DIR/points/<i>/point.json: index, rc, status,
 * wall_s and the summary's metrics, run and stats. The record is what marks a point done. */
static cJSON *run_point(cJSON *tree, long index, const char *pdir, periodic_seed *seed)
{
    char path[4200], name[64];
    mkdir(pdir, 0777);
    pjoin(path, sizeof path, pdir, "log.txt");
    FILE *log = fopen(path, "w+");
    snprintf(name, sizeof name, "point %ld", index);
    double t0 = now_s();
    int rc = cmd_sim_run_tree_seeded(log ? log : stderr, name, tree, pdir, seed);
    double wall = now_s() - t0;
    char first[1200] = ""; /* the log's first line: what went wrong, for the terminal */
    if (log) {
        long sz = ftell(log);
        rewind(log);
        if (rc != 0 && fgets(first, sizeof first, log))
            first[strcspn(first, "\n")] = 0;
        fclose(log);
        if (sz == 0)
            remove(path);
    }
    cJSON *rec = cJSON_CreateObject();
    cJSON_AddNumberToObject(rec, "index", (double)index);
    cJSON_AddNumberToObject(rec, "rc", rc);
    cJSON_AddStringToObject(rec, "status", status_name(rc));
    cJSON_AddNumberToObject(rec, "wall_s", wall);
    pjoin(path, sizeof path, pdir, "summary.json");
    cJSON *sum = read_json(path);
    const char *parts[] = { "metrics", "run", "stats" };
    cJSON *sub = cJSON_AddObjectToObject(rec, "summary");
    for (size_t i = 0; i < 3; i++) {
        cJSON *p = cJSON_DetachItemFromObjectCaseSensitive(sum, parts[i]);
        cJSON_AddItemToObject(sub, parts[i], p ? p : cJSON_CreateObject());
    }
    cJSON_Delete(sum);
    char *txt = cJSON_Print(rec);
    pjoin(path, sizeof path, pdir, "point.json");
    char werr[1200];
    if (!txt || write_atomic(path, txt, werr, sizeof werr)) {
        cJSON_ReplaceItemInObject(rec, "status", cJSON_CreateString("no-record"));
        cJSON_ReplaceItemInObject(rec, "rc", cJSON_CreateNumber(1));
        snprintf(first, sizeof first, "%s", txt ? werr : "out of memory");
    }
    if (first[0])
        cJSON_AddStringToObject(rec, "error", first);
    cJSON_free(txt);
    return rec;
}

/* A point's record from an earlier run, if complete (index matches). */
static cJSON *load_record(const char *pdir, long index)
{
    char path[4200];
    pjoin(path, sizeof path, pdir, "point.json");
    cJSON *r = read_json(path);
    const cJSON *i = cJSON_GetObjectItemCaseSensitive(r, "index");
    if (!r || !cJSON_IsNumber(i) || (long)i->valuedouble != index ||
        !cJSON_IsObject(cJSON_GetObjectItemCaseSensitive(r, "summary"))) {
        cJSON_Delete(r);
        return NULL;
    }
    return r;
}

/* ---- progress ------------------------------------------------------------------------------- */

typedef struct {
    long total, done, ran, todo, failed;
    double t0;
    int tty, quiet;
} progress;

static void progress_show(progress *p, long index, int rc, double wall)
{
    if (p->quiet)
        return;
    double el = now_s() - p->t0;
    double eta = p->ran > 0 ? el / (double)p->ran * (double)(p->todo - p->ran) : 0.0;
    if (p->tty) {
        int w = 30, f = (int)((double)w * (double)p->done / (double)(p->total ? p->total : 1));
        char bar[64];
        for (int i = 0; i < w; i++)
            bar[i] = i < f ? '#' : '.';
        bar[w] = 0;
        fprintf(stderr, "\rsweep [%s] %ld/%ld points, %.0f s, ETA %.0f s%s   ", bar, p->done,
                p->total, el, eta, p->failed ? " (failures)" : "");
        if (p->ran == p->todo)
            fputc('\n', stderr);
    } else {
        fprintf(stderr, "sweep: %ld/%ld points done (point %ld %s, %.2f s), ETA %.0f s\n", p->done,
                p->total, index, status_name(rc), wall, eta);
    }
    fflush(stderr);
}

/* ---- the CSV and the maps ------------------------------------------------------------------ */

/* The value at a dotted path of a record's summary; a bare name is a key of metrics. */
static const cJSON *metric_item(const cJSON *rec, const char *name)
{
    const cJSON *s = cJSON_GetObjectItemCaseSensitive(rec, "summary");
    if (!strchr(name, '.'))
        return cJSON_GetObjectItemCaseSensitive(cJSON_GetObjectItemCaseSensitive(s, "metrics"),
                                                name);
    char buf[256], *save = NULL;
    snprintf(buf, sizeof buf, "%s", name);
    const cJSON *j = s;
    for (char *t = strtok_r(buf, ".", &save); t && j; t = strtok_r(NULL, ".", &save))
        j = cJSON_GetObjectItemCaseSensitive(j, t);
    return j;
}

static int small_numeric_array(const cJSON *j)
{
    int n = cJSON_GetArraySize(j);
    if (!cJSON_IsArray(j) || n < 1 || n > 4)
        return 0;
    for (const cJSON *e = j->child; e; e = e->next)
        if (!cJSON_IsNumber(e))
            return 0;
    return 1;
}

/* Columns: NAME, or NAME_i for a short numeric array. */
typedef struct {
    char name[160];
    char path[160];
    int elem; /* -1 scalar */
} column;

static int add_column(column *cols, int n, int cap, const char *path, int elem)
{
    char name[160];
    if (elem < 0)
        snprintf(name, sizeof name, "%s", path);
    else
        snprintf(name, sizeof name, "%s_%d", path, elem);
    for (int i = 0; i < n; i++)
        if (!strcmp(cols[i].name, name))
            return n;
    if (n == cap)
        return n;
    snprintf(cols[n].name, sizeof cols[n].name, "%s", name);
    snprintf(cols[n].path, sizeof cols[n].path, "%s", path);
    cols[n].elem = elem;
    return n + 1;
}

static double column_value(const cJSON *rec, const column *c)
{
    const cJSON *j = rec ? metric_item(rec, c->path) : NULL;
    if (c->elem >= 0)
        j = cJSON_IsArray(j) ? cJSON_GetArrayItem(j, c->elem) : NULL;
    return cJSON_IsNumber(j) ? j->valuedouble : NAN;
}

#define MAX_COLUMNS 256

/* The columns: --metric names (arrays expanded), else every number in metrics, in order of
 * first appearance over the points in index order (so the same whatever ran when). */
static int choose_columns(const sweep_opts *o, cJSON *const *recs, column *cols)
{
    int n = 0;
    for (long i = 0; i < o->npoints; i++) {
        if (!recs[i])
            continue;
        if (o->nmetrics) {
            for (int m = 0; m < o->nmetrics; m++) {
                const cJSON *j = metric_item(recs[i], o->metrics[m]);
                if (small_numeric_array(j))
                    for (int e = 0; e < cJSON_GetArraySize(j); e++)
                        n = add_column(cols, n, MAX_COLUMNS, o->metrics[m], e);
            }
            continue;
        }
        const cJSON *met = cJSON_GetObjectItemCaseSensitive(
            cJSON_GetObjectItemCaseSensitive(recs[i], "summary"), "metrics");
        for (const cJSON *e = met ? met->child : NULL; e; e = e->next) {
            if (cJSON_IsNumber(e))
                n = add_column(cols, n, MAX_COLUMNS, e->string, -1);
            else if (small_numeric_array(e))
                for (int k = 0; k < cJSON_GetArraySize(e); k++)
                    n = add_column(cols, n, MAX_COLUMNS, e->string, k);
        }
    }
    /* --metric names that are scalars (or missing everywhere) keep their place */
    if (o->nmetrics) {
        column tmp[MAX_COLUMNS];
        int m2 = 0;
        for (int m = 0; m < o->nmetrics; m++) {
            int any_array = 0;
            for (int i = 0; i < n; i++)
                if (!strcmp(cols[i].path, o->metrics[m])) {
                    tmp[m2++] = cols[i];
                    any_array = 1;
                }
            if (!any_array)
                m2 = add_column(tmp, m2, MAX_COLUMNS, o->metrics[m], -1);
        }
        memcpy(cols, tmp, (size_t)m2 * sizeof *cols);
        n = m2;
    }
    return n;
}

static void csv_number(FILE *f, double v)
{
    char t[40];
    if (isnan(v))
        snprintf(t, sizeof t, "nan");
    else
        fmt_exact(t, sizeof t, v);
    fprintf(f, ",%s", t);
}

static int write_csv(const sweep_opts *o, cJSON *const *recs, const unsigned char *ill,
                     const column *cols, int ncols, char *err, size_t errlen)
{
    char path[4200];
    pjoin(path, sizeof path, o->dir, "sweep.csv");
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    if (!f) {
        snprintf(err, errlen, "%.1000s: out of memory", path);
        return -1;
    }
    fprintf(f, "index");
    for (int k = 0; k < o->naxes; k++)
        fprintf(f, ",%s", o->axes[k].key);
    fprintf(f, ",status,ill_posed");
    for (int c = 0; c < ncols; c++)
        fprintf(f, ",%s", cols[c].name);
    fprintf(f, ",wall_s\n");
    for (long i = 0; i < o->npoints; i++) {
        if (!recs[i])
            continue;
        int c[MAX_AXES];
        point_coords(o, i, c);
        fprintf(f, "%ld", i);
        for (int k = 0; k < o->naxes; k++)
            fprintf(f, ",%s", o->axes[k].text[c[k]]);
        const cJSON *st = cJSON_GetObjectItemCaseSensitive(recs[i], "status");
        fprintf(f, ",%s,%d", cJSON_IsString(st) ? st->valuestring : "unknown", ill[i] ? 1 : 0);
        for (int k = 0; k < ncols; k++)
            csv_number(f, column_value(recs[i], &cols[k]));
        const cJSON *w = cJSON_GetObjectItemCaseSensitive(recs[i], "wall_s");
        csv_number(f, cJSON_IsNumber(w) ? w->valuedouble : NAN);
        fputc('\n', f);
    }
    fclose(f);
    int rc = buf ? write_atomic(path, buf, err, errlen) : -1;
    if (!buf)
        snprintf(err, errlen, "%.1000s: out of memory", path);
    free(buf);
    return rc;
}

/* Axis labels, quantity and unit (sweep_label.h): a grid key's, a metric's. */
typedef struct {
    char s[96];
} label_text;

static label_text key_label(const sweep_opts *o, const axis *a)
{
    label_text l;
    sweep_key_label(a->key, o->si, l.s, sizeof l.s);
    return l;
}

static label_text metric_label(const sweep_opts *o, const column *c)
{
    label_text l;
    sweep_metric_label(c->name, o->si, l.s, sizeof l.s);
    return l;
}

static void plot_start(plot_page *pg, const char *path)
{
    plot_page_open(pg, path, 800, 600);
}

/* End a map's page: written and checked (a failure reported, naming the file). */
static int plot_finish(plot_page *pg)
{
    char err[OUT_PATH_MAX + 200];
    if (plot_page_close(pg, err, sizeof err)) {
        fprintf(stderr, "cilium sweep: %s\n", err);
        return -1;
    }
    return 0;
}

/* Cell edges of a grid axis in plot coordinates (log10 when log): midpoints, ends mirrored. */
static void cell_edges(const axis *a, double *e)
{
    int n = a->n;
    if (n == 1) {
        double x = a->log ? log10(a->num[0]) : a->num[0];
        double h = a->log || x == 0 ? 0.5 : 0.5 * fabs(x);
        e[0] = x - h;
        e[1] = x + h;
        return;
    }
    for (int i = 1; i < n; i++)
        e[i] = a->log ? 0.5 * (log10(a->num[i - 1]) + log10(a->num[i]))
                      : 0.5 * (a->num[i - 1] + a->num[i]);
    double x0 = a->log ? log10(a->num[0]) : a->num[0];
    double xn = a->log ? log10(a->num[n - 1]) : a->num[n - 1];
    e[0] = x0 - (e[1] - x0);
    e[n] = xn + (xn - e[n - 1]);
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Heat maps of col over the first two keys, one per combination of the other keys. */
static int plot_heatmaps(const sweep_opts *o, cJSON *const *recs, const column *col)
{
    const axis *ax = &o->axes[0], *ay = &o->axes[1];
    if (!ax->numeric || !ay->numeric) {
        fprintf(stderr, "cilium sweep: map %s: the first two grid keys must be numeric\n",
                col->name);
        return -1;
    }
    long per = (long)ax->n * ay->n, nslices = o->npoints / per;
    int rc = 0;
    double *ex = malloc((size_t)(ax->n + ay->n + 2) * sizeof(double)), *ey = ex + ax->n + 1;
    if (!ex)
        return -1;
    cell_edges(ax, ex);
    cell_edges(ay, ey);
    for (long sl = 0; sl < nslices; sl++) {
        double lo = INFINITY, hi = -INFINITY;
        for (long p = 0; p < per; p++) {
            double v = column_value(recs[sl * per + p], col);
            if (isfinite(v)) {
                lo = fmin(lo, v);
                hi = fmax(hi, v);
            }
        }
        char path[4200], suffix[32] = "";
        if (nslices > 1)
            snprintf(suffix, sizeof suffix, "-%ld", sl);
        char file[256];
        snprintf(file, sizeof file, "map-%.150s%s.png", col->name, suffix);
        pjoin(path, sizeof path, o->dir, file);
        /* values far from 1 are shown as v / 10^e (cells and bar), said in the bar's label */
        int e10 = plot_scale_exponent(fmax(fabs(lo), fabs(hi)));
        double sc = pow(10.0, -e10);
        plot_page pg;
        plot_start(&pg, path);
        static const double pos[] = { 0.0, 0.5, 1.0 }, r[] = { 1.0, 0.99, 0.75 },
                            g[] = { 1.0, 0.60, 0.20 }, b[] = { 0.80, 0.24, 0.15 };
        plscmap1l(1, 3, pos, r, g, b, NULL);
        pladv(0);
        plschr(0, 0.9);
        plvpor(0.12, 0.72, 0.12, 0.88); /* room for the colour bar and its label */
        plwind(ex[0], ex[ax->n], ey[0], ey[ay->n]);
        int fine = ax->n <= 12 && ay->n <= 12;
        /* the cells' numbers: smaller as the columns narrow (a viewport of 0.6 of 800 pixels) */
        double cell_chr = fmin(0.9, 0.9 * 6.0 / (double)ax->n);
        for (int i = 0; i < ax->n; i++)
            for (int j = 0; j < ay->n; j++) {
                double v = column_value(recs[sl * per + (long)i * ay->n + j], col);
                double px[4] = { ex[i], ex[i + 1], ex[i + 1], ex[i] };
                double py[4] = { ey[j], ey[j], ey[j + 1], ey[j + 1] };
                if (isfinite(v)) {
                    plcol1(hi > lo ? (v - lo) / (hi - lo) : 0.5);
                    plfill(4, px, py);
                }
                if (fine) {
                    char t[32];
                    if (isfinite(v))
                        snprintf(t, sizeof t, "%.3g", v * sc);
                    else
                        snprintf(t, sizeof t, "n/a");
                    plcol0(15);
                    plschr(0, cell_chr);
                    plptex(0.5 * (ex[i] + ex[i + 1]), 0.5 * (ey[j] + ey[j + 1]), 1, 0, 0.5, t);
                    plschr(0, 0.9);
                }
            }
        plcol0(15);
        plbox(ax->log ? "bcnstl" : "bcnst", 0, 0, ay->log ? "bcnstvl" : "bcnstv", 0, 0);
        char title[512];
        int c0[MAX_AXES];
        point_coords(o, sl * per, c0);
        int off = snprintf(title, sizeof title, "%s%s%s", o->title ? o->title : col->name,
                           o->title ? ": " : "", o->title ? col->name : "");
        for (int k = 2; k < o->naxes && off < (int)sizeof title; k++)
            off += snprintf(title + off, sizeof title - (size_t)off, ", %s = %s",
                            key_label(o, &o->axes[k]).s, o->axes[k].text[c0[k]]);
        pllab(key_label(o, ax).s, key_label(o, ay).s, title);
        char bar[300];
        if (e10)
            snprintf(bar, sizeof bar, "%s, in 10#u%d#d", metric_label(o, col).s, e10);
        else
            snprintf(bar, sizeof bar, "%s", metric_label(o, col).s);
        plot_colorbar(lo * sc, hi * sc, bar);
        if (plot_finish(&pg))
            rc = -1;
    }
    free(ex);
    return rc;
}

/* One key: a metric against it (one PNG per metric: an axis never mixes metrics). */
static int plot_lines(const sweep_opts *o, cJSON *const *recs, const column *cols)
{
    const int ncols = 1;
    const axis *a = &o->axes[0];
    if (!a->numeric) {
        fprintf(stderr, "cilium sweep: plot: the grid key must be numeric\n");
        return -1;
    }
    int n = a->n;
    double *x = malloc(3 * (size_t)n * sizeof(double)), *y = x + n, *srt = y + n;
    if (!x)
        return -1;
    double lo = INFINITY, hi = -INFINITY;
    for (int c = 0; c < ncols; c++)
        for (int i = 0; i < n; i++) {
            double v = column_value(recs[i], &cols[c]);
            if (isfinite(v)) {
                lo = fmin(lo, v);
                hi = fmax(hi, v);
            }
        }
    if (!(hi >= lo)) {
        free(x);
        return -1;
    }
    double pad = hi > lo ? 0.05 * (hi - lo) : 0.05 * fabs(hi) + 1e-12;
    for (int i = 0; i < n; i++)
        srt[i] = a->log ? log10(a->num[i]) : a->num[i];
    qsort(srt, (size_t)n, sizeof *srt, cmp_double);
    double xpad = 0.03 * (srt[n - 1] - srt[0]) + (n == 1 ? 0.5 : 0);
    char path[4200];
    char file[256];
    snprintf(file, sizeof file, "map-%.150s.png", cols[0].name);
    pjoin(path, sizeof path, o->dir, file);
    plot_page pg;
    plot_start(&pg, path);
    plschr(0, 0.9);
    double head = ncols > 1 ? 0.08 * (double)ncols * (hi - lo + 2 * pad) : 0.0; /* legend room */
    plenv(srt[0] - xpad, srt[n - 1] + xpad, lo - pad, hi + pad + head, 0, a->log ? 10 : 0);
    pllab(key_label(o, a).s, metric_label(o, &cols[0]).s, o->title ? o->title : cols[0].name);
    const char *names[MAX_MAPS];
    PLINT opts[MAX_MAPS], lcol[MAX_MAPS], lsty[MAX_MAPS], pcol[MAX_MAPS], pnum[MAX_MAPS];
    PLFLT lwid[MAX_MAPS], pscale[MAX_MAPS];
    const char *psym[MAX_MAPS];
    PLINT tcol[MAX_MAPS];
    for (int c = 0; c < ncols && c < MAX_MAPS; c++) {
        int m = 0;
        for (int i = 0; i < n; i++) {
            double v = column_value(recs[i], &cols[c]);
            if (isfinite(v)) {
                x[m] = a->log ? log10(a->num[i]) : a->num[i];
                y[m++] = v;
            }
        }
        static const PLINT palette[] = { 15, 1, 9, 3, 8, 13, 10, 12 };
        PLINT colour = palette[c % 8];
        plcol0(colour);
        plline(m, x, y);
        plstring(m, x, y, "#(728)");
        names[c] = cols[c].name;
        opts[c] = PL_LEGEND_LINE | PL_LEGEND_SYMBOL;
        lcol[c] = pcol[c] = colour;
        tcol[c] = 15;
        lsty[c] = 1;
        lwid[c] = 1.0;
        pnum[c] = 3;
        pscale[c] = 1.0;
        psym[c] = "#(728)";
    }
    if (ncols > 1) {
        PLFLT lw, lh;
        plcol0(15);
        pllegend(&lw, &lh, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX,
                 PL_POSITION_TOP | PL_POSITION_LEFT | PL_POSITION_INSIDE, 0.02, 0.02, 0.1, 0, 15, 1,
                 0, 0, ncols, opts, 1.0, 0.8, 2.0, 0.0, tcol, names, NULL, NULL, NULL, NULL, lcol,
                 lsty, lwid, pcol, pscale, pnum, psym);
    }
    free(x);
    return plot_finish(&pg);
}

/* ---- the spec (resume check) --------------------------------------------------------------- */

static cJSON *make_spec(const sweep_opts *o, const cJSON *base)
{
    cJSON *s = cJSON_CreateObject();
    cJSON_AddNumberToObject(s, "version", SPEC_VERSION);
    cJSON_AddItemToObject(s, "base_scene", cJSON_Duplicate(base, 1));
    cJSON *sets = cJSON_AddArrayToObject(s, "sets");
    for (int i = 0; i < o->nsets; i++)
        cJSON_AddItemToArray(sets, cJSON_CreateString(o->sets[i]));
    cJSON *g = cJSON_AddArrayToObject(s, "grid");
    for (int k = 0; k < o->naxes; k++) {
        cJSON *a = cJSON_CreateObject();
        cJSON_AddStringToObject(a, "key", o->axes[k].key);
        cJSON *v = cJSON_AddArrayToObject(a, "values");
        for (int i = 0; i < o->axes[k].n; i++)
            cJSON_AddItemToArray(v, cJSON_CreateString(o->axes[k].text[i]));
        cJSON_AddItemToArray(g, a);
    }
    return s;
}

/* What differs between two specs, for the refusal message. */
static const char *spec_diff(const cJSON *a, const cJSON *b)
{
    static const char *const parts[] = { "version", "grid", "sets", "base_scene" };
    static const char *const say[] = { "format version", "grid (keys or values)", "--set overrides",
                                       "scene (file contents or defaults)" };
    for (size_t i = 0; i < 4; i++)
        if (!cJSON_Compare(cJSON_GetObjectItemCaseSensitive(a, parts[i]),
                           cJSON_GetObjectItemCaseSensitive(b, parts[i]), 1))
            return say[i];
    return NULL;
}

/* Create DIR and DIR/points and DIR/sweep.json, or check that DIR holds the same sweep. */
static int check_dir(const sweep_opts *o, const cJSON *spec, char *err, size_t errlen)
{
    char path[4200];
    /* room for points/<index>/ and the longest file a point writes */
    if (strlen(o->dir) + 16 + OUT_NAME_ROOM >= OUT_PATH_MAX) {
        snprintf(err, errlen,
                 "--out %.80s...: path of %zu characters; the points' files inside it would not "
                 "fit in %d (use a shorter --out)",
                 o->dir, strlen(o->dir), OUT_PATH_MAX);
        return 2;
    }
    if (mkdir(o->dir, 0777) && errno != EEXIST) {
        snprintf(err, errlen, "--out %s: %s", o->dir, strerror(errno));
        return errno == ENAMETOOLONG ? 2 : 1;
    }
    pjoin(path, sizeof path, o->dir, "sweep.json");
    struct stat st;
    if (stat(path, &st) != 0 && !o->force) {
        /* not a sweep's DIR: it must be empty (an earlier run's files would sit beside ours) */
        DIR *d = opendir(o->dir);
        int n = 0;
        for (struct dirent *e = d ? readdir(d) : NULL; e; e = readdir(d))
            n += strcmp(e->d_name, ".") && strcmp(e->d_name, "..");
        if (d)
            closedir(d);
        if (n) {
            snprintf(err, errlen,
                     "--out %s holds %d file(s) but no sweep.json (not a sweep's directory); "
                     "use --force to write into it anyway, or another --out",
                     o->dir, n);
            return 2;
        }
    }
    pjoin(path, sizeof path, o->dir, "points");
    if (mkdir(path, 0777) && errno != EEXIST) {
        snprintf(err, errlen, "%.1000s: %s", path, strerror(errno));
        return 1;
    }
    pjoin(path, sizeof path, o->dir, "sweep.json");
    char *old = read_text(path);
    if (old) {
        cJSON *os = parse_locked(old);
        free(old);
        const char *d = os ? spec_diff(os, spec) : "sweep.json (unreadable)";
        cJSON_Delete(os);
        if (d) {
            snprintf(err, errlen,
                     "--out %s holds a different sweep (its %s differ from this one's); "
                     "use another --out, or remove %s to start over",
                     o->dir, d, o->dir);
            return 2;
        }
        return 0;
    }
    char *txt = cJSON_Print(spec);
    int rc = txt ? write_atomic(path, txt, err, errlen) : -1;
    if (!txt)
        snprintf(err, errlen, "%.1000s: out of memory", path);
    cJSON_free(txt);
    return rc ? 1 : 0;
}

/* ---- the command ---------------------------------------------------------------------------- */

static int parse_args(int argc, char **argv, sweep_opts *o)
{
    static const struct option opts[] = { { "grid", required_argument, NULL, 'g' },
                                          { "set", required_argument, NULL, 's' },
                                          { "out", required_argument, NULL, 'o' },
                                          { "metric", required_argument, NULL, 'm' },
                                          { "map", required_argument, NULL, 'p' },
                                          { "threads", required_argument, NULL, 'j' },
                                          { "max-points", required_argument, NULL, 'k' },
                                          { "title", required_argument, NULL, 't' },
                                          { "force", no_argument, NULL, 'f' },
                                          CLI_LOG_OPTIONS,
                                          { "no-continuation", no_argument, NULL, 'C' },
                                          { "help", no_argument, NULL, 'h' },
                                          { NULL, 0, NULL, 0 } };
    memset(o, 0, sizeof *o);
    o->dir = "sweep";
    o->max_points = -1;
    char err[600];
    int c;
    optind = 1;
    while ((c = getopt_long(argc, argv, "g:s:o:m:p:j:k:t:fqvh", opts, NULL)) != -1) {
        char *end;
        switch (c) {
        case 'g':
            if (o->naxes == MAX_AXES) {
                fprintf(stderr, "cilium sweep: --grid %s: at most %d grid keys\n", optarg,
                        MAX_AXES);
                return 2;
            }
            if (axis_parse(&o->axes[o->naxes], optarg, err, sizeof err)) {
                fprintf(stderr, "cilium sweep: %s\n", err);
                return 2;
            }
            for (int k = 0; k < o->naxes; k++)
                if (!strcmp(o->axes[k].key, o->axes[o->naxes].key)) {
                    fprintf(stderr, "cilium sweep: --grid %s: key given twice\n", optarg);
                    axis_free(&o->axes[o->naxes]);
                    return 2;
                }
            o->naxes++;
            break;
        case 's':
            if (o->nsets == MAX_SETS) {
                fprintf(stderr, "cilium sweep: too many --set (max %d)\n", MAX_SETS);
                return 2;
            }
            o->sets[o->nsets++] = optarg;
            break;
        case 'o':
            o->dir = optarg;
            break;
        case 'm':
            if (o->nmetrics == MAX_METRICS) {
                fprintf(stderr, "cilium sweep: too many --metric (max %d)\n", MAX_METRICS);
                return 2;
            }
            if (!metric_name_ok(optarg)) {
                fprintf(stderr, "cilium sweep: --metric %s: not a metric (one of: ", optarg);
                known_metrics_list(stderr);
                fprintf(stderr, "; or a path metrics.NAME, run.KEY, stats.KEY)\n");
                return 2;
            }
            o->metrics[o->nmetrics++] = optarg;
            break;
        case 'p':
            if (o->nmaps == MAX_MAPS) {
                fprintf(stderr, "cilium sweep: too many --map (max %d)\n", MAX_MAPS);
                return 2;
            }
            if (!metric_name_ok(optarg)) {
                fprintf(stderr, "cilium sweep: --map %s: not a metric (one of: ", optarg);
                known_metrics_list(stderr);
                fprintf(stderr, "; or a path metrics.NAME, run.KEY, stats.KEY)\n");
                return 2;
            }
            o->maps[o->nmaps++] = optarg;
            break;
        case 'j':
            o->threads = (int)strtol(optarg, &end, 10);
            if (*end || o->threads < 1 || o->threads > 1024) {
                fprintf(stderr, "cilium sweep: --threads %s: wants an integer in [1, 1024]\n",
                        optarg);
                return 2;
            }
            break;
        case 'k':
            o->max_points = strtol(optarg, &end, 10);
            if (*end || o->max_points < 0) {
                fprintf(stderr, "cilium sweep: --max-points %s: wants an integer >= 0\n", optarg);
                return 2;
            }
            break;
        case 't':
            o->title = optarg;
            break;
        case 'f':
            o->force = 1;
            break;
        case 'C':
            o->no_continuation = 1;
            break;
        case 'h':
            usage(stdout);
            return -1;
        default:
            if (cli_log_option(c, &o->verbosity)) /* -q, -v too */
                break;
            usage(stderr);
            return 2;
        }
    }
    if (optind != argc - 1) {
        usage(stderr);
        return 2;
    }
    if (o->naxes == 0) {
        fprintf(stderr, "cilium sweep: no --grid given\n");
        return 2;
    }
    o->scene = argv[optind];
    o->npoints = 1;
    for (int k = 0; k < o->naxes; k++) {
        if (!strcmp(o->axes[k].key, RATIO_KEY) && !o->axes[k].numeric) {
            fprintf(stderr, "cilium sweep: --grid %s: values must be numbers\n", RATIO_KEY);
            return 2;
        }
        if (o->npoints > 1000000 / o->axes[k].n) {
            fprintf(stderr, "cilium sweep: --grid %s: more than 10^6 points in all\n",
                    o->axes[k].key);
            return 2;
        }
        o->npoints *= o->axes[k].n;
    }
    return 0;
}

/* The records every rank ran, as one JSON array text. */
static char *records_text(cJSON *const *recs, const unsigned char *mine, long n)
{
    cJSON *arr = cJSON_CreateArray();
    for (long i = 0; i < n; i++)
        if (mine[i] && recs[i])
            cJSON_AddItemReferenceToArray(arr, recs[i]);
    char *t = cJSON_PrintUnformatted(arr);
    cJSON_Delete(arr);
    return t;
}

int cmd_sweep_run(int argc, char **argv, const sweep_comm *comm)
{
    sweep_opts o;
    int rank = comm ? comm->rank : 0, nranks = comm ? comm->size : 1;
    int rc = parse_args(argc, argv, &o);
    if (rc) {
        for (int k = 0; k < o.naxes; k++)
            axis_free(&o.axes[k]);
        return rc < 0 ? 0 : rc;
    }
    char err[1200];
    cJSON **trees = calloc((size_t)o.npoints, sizeof *trees);
    cJSON **recs = calloc((size_t)o.npoints, sizeof *recs);
    unsigned char *mine = calloc((size_t)o.npoints, 1);
    unsigned char *ill = calloc((size_t)o.npoints, 1); /* the point's law is ill-posed */
    int *todo = calloc((size_t)o.npoints + 1, sizeof *todo);
    int *chain = calloc((size_t)o.npoints + 2, sizeof *chain); /* chain starts in todo */
    int periodic = 0; /* some point runs in run.mode periodic: continuation */
    cJSON *base = NULL, *spec = NULL;
    if (!trees || !recs || !mine || !ill || !todo || !chain) {
        fprintf(stderr, "cilium sweep: out of memory\n");
        rc = 1;
        goto done;
    }

    /* the base scene (file + --set): E_R for the derived ratio, and the spec */
    base = scene_load(o.scene, o.sets, (size_t)o.nsets, err, sizeof err);
    if (!base) {
        fprintf(stderr, "cilium sweep: %s\n", err);
        rc = 2;
        goto done;
    }
    const cJSON *er = cJSON_GetObjectItemCaseSensitive(
        cJSON_GetObjectItemCaseSensitive(cJSON_GetObjectItemCaseSensitive(base, "filament"),
                                         "stiffness"),
        "E_R");
    double E_R_base = cJSON_IsNumber(er) ? er->valuedouble : NAN;
    const cJSON *units = cJSON_GetObjectItemCaseSensitive(base, "units");
    o.si = cJSON_IsString(units) && !strcmp(units->valuestring, "si");

    /* every point's scene, loaded and validated before anything runs */
    for (long i = 0; i < o.npoints; i++) {
        char *ov[MAX_SETS + MAX_AXES + 1];
        int nov = 0;
        int bad = point_overrides(&o, i, E_R_base, ov, &nov, err, sizeof err);
        if (!bad) {
            trees[i] = scene_load(o.scene, (const char *const *)ov, (size_t)nov, err, sizeof err);
            bad = !trees[i];
        }
        for (int k = 0; k < nov; k++)
            free(ov[k]);
        if (bad) {
            int c[MAX_AXES];
            point_coords(&o, i, c);
            fprintf(stderr, "cilium sweep: point %ld (", i);
            for (int k = 0; k < o.naxes; k++)
                fprintf(stderr, "%s--grid %s=%s", k ? ", " : "", o.axes[k].key,
                        o.axes[k].text[c[k]]);
            fprintf(stderr, "): %s\n", err);
            rc = 2;
            goto done;
        }
        drop_plots(trees[i]);
        scene_info si;
        char verr[512];
        int valid = scene_validate("point", trees[i], &si, verr, sizeof verr) == 0;
        ill[i] = valid && si.secant_ill_posed;
        periodic |= valid && si.periodic;
    }

    /* rank 0: create or check DIR, collect the records already there; the plan to all ranks */
    spec = make_spec(&o, base);
    int plan[2] = { 0, 0 }; /* status, number of points to run */
    if (rank == 0) {
        plan[0] = check_dir(&o, spec, err, sizeof err);
        if (plan[0])
            fprintf(stderr, "cilium sweep: %s\n", err);
        for (long i = 0; !plan[0] && i < o.npoints; i++) {
            char pdir[4000];
            snprintf(pdir, sizeof pdir, "%s/points/%ld", o.dir, i);
            recs[i] = load_record(pdir, i);
            if (!recs[i] && (o.max_points < 0 || plan[1] < o.max_points))
                todo[plan[1]++] = (int)i;
        }
    }
    if (comm) {
        comm->bcast_ints(comm->ctx, plan, 2);
        if (!plan[0])
            comm->bcast_ints(comm->ctx, todo, plan[1]);
    }
    if (plan[0]) {
        rc = plan[0];
        goto done;
    }
    long resumed = 0;
    for (long i = 0; i < o.npoints; i++)
        resumed += recs[i] != NULL;
    if (rank == 0 && resumed)
        fprintf(stderr, "cilium sweep: %s: %ld of %ld points already done, not rerun\n", o.dir,
                resumed, o.npoints);

    /* this rank's share: round-robin over the points to run; with continuation a contiguous
     * stretch of the snake order, cut into one chain per thread */
    int nmine = 0, nchains = 0;
    int nthreads = o.threads;
#ifdef _OPENMP
    if (nthreads == 0)
        nthreads = omp_get_max_threads();
#endif
    if (nthreads < 1)
        nthreads = 1;
    int dims[MAX_AXES];
    for (int k = 0; k < o.naxes; k++)
        dims[k] = o.axes[k].n;
    int continued =
        periodic && !o.no_continuation && sweep_snake_sort(todo, plan[1], dims, o.naxes) == 0;
    if (continued) {
        int a = (int)((long)plan[1] * rank / nranks),
            b = (int)((long)plan[1] * (rank + 1) / nranks);
        for (int k = a; k < b; k++)
            todo[nmine++] = todo[k];
        nchains = sweep_chains(nmine, nthreads, chain);
    } else {
        for (int k = rank; k < plan[1]; k += nranks)
            todo[nmine++] = todo[k];
        for (int k = 0; k <= nmine; k++)
            chain[k] = k; /* every point its own chain */
        nchains = nmine;
    }
    progress pg = { o.npoints,
                    resumed,
                    0,
                    nmine,
                    0,
                    now_s(),
                    isatty(2) && o.verbosity <= 0,
                    rank != 0 || o.verbosity < 0 };
    if (rank == 0 && nranks > 1)
        fprintf(stderr, "cilium sweep: %d points over %d ranks (progress: rank 0's share)\n",
                plan[1], nranks);
#ifdef _OPENMP
#pragma omp parallel for schedule(dynamic, 1) num_threads(nthreads)
#endif
    for (int ch = 0; ch < nchains; ch++) {
        periodic_seed seed = { { 0, 0 }, { NULL, NULL } };
        for (int k = chain[ch]; k < chain[ch + 1]; k++) {
            long i = todo[k];
            char pdir[4000];
            snprintf(pdir, sizeof pdir, "%s/points/%ld", o.dir, i);
            /* a point that is not the previous one's grid neighbour starts from its spin-up */
            if (k > chain[ch] && !sweep_neighbours(todo[k - 1], i, dims, o.naxes))
                periodic_seed_clear(&seed);
            cJSON *rec = run_point(trees[i], i, pdir, continued ? &seed : NULL);
            const cJSON *r = cJSON_GetObjectItemCaseSensitive(rec, "rc");
            const cJSON *w = cJSON_GetObjectItemCaseSensitive(rec, "wall_s");
            recs[i] = rec;
            mine[i] = 1;
#ifdef _OPENMP
#pragma omp critical(sweep_progress)
#endif
            {
                pg.done++;
                pg.ran++;
                pg.failed += r->valuedouble != 0;
                const cJSON *e = cJSON_GetObjectItemCaseSensitive(rec, "error");
                if (cJSON_IsString(e))
                    fprintf(stderr, "%scilium sweep: point %ld: %s\n", pg.tty ? "\n" : "", i,
                            e->valuestring);
                progress_show(&pg, i, (int)r->valuedouble, w->valuedouble);
            }
        }
        periodic_seed_clear(&seed);
    }

    /* rank 0 gathers the other ranks' records */
    if (comm && nranks > 1) {
        char *txt = records_text(recs, mine, o.npoints);
        char **all = comm->gather_text(comm->ctx, txt ? txt : "[]");
        cJSON_free(txt);
        if (rank != 0) {
            rc = 0;
            for (long i = 0; i < o.npoints; i++)
                if (mine[i] && cJSON_GetObjectItemCaseSensitive(recs[i], "rc")->valuedouble)
                    rc = 1;
            goto done;
        }
        for (int r = 1; all && r < nranks; r++) {
            cJSON *arr = cJSON_Parse(all[r] ? all[r] : "[]");
            for (cJSON *e = arr ? arr->child : NULL; e; e = e->next) {
                const cJSON *ix = cJSON_GetObjectItemCaseSensitive(e, "index");
                long i = cJSON_IsNumber(ix) ? (long)ix->valuedouble : -1;
                if (i >= 0 && i < o.npoints && !recs[i])
                    recs[i] = cJSON_Duplicate(e, 1);
            }
            cJSON_Delete(arr);
            free(all[r]);
        }
        if (all)
            free(all[0]);
        free(all);
    }

    /* the CSV and maps from every record */
    long have = 0, failed = 0;
    for (long i = 0; i < o.npoints; i++)
        if (recs[i]) {
            have++;
            const cJSON *r = cJSON_GetObjectItemCaseSensitive(recs[i], "rc");
            failed += !cJSON_IsNumber(r) || r->valuedouble != 0;
        }
    column cols[MAX_COLUMNS];
    int ncols = choose_columns(&o, recs, cols);
    rc = failed ? 1 : 0;
    /* a --metric no point that ran has: a name this scene never reports (exit 2) */
    for (int c = 0; c < ncols && have > failed; c++) {
        int any = 0;
        for (long i = 0; i < o.npoints && !any; i++) {
            const cJSON *v = recs[i] ? metric_item(recs[i], cols[c].path) : NULL;
            any = cJSON_IsNumber(v) || cJSON_IsArray(v);
        }
        if (!any && o.nmetrics) {
            fprintf(stderr,
                    "cilium sweep: --metric %s: no point's summary has it (does the scene's "
                    "outputs list ask for it?); its column is nan\n",
                    cols[c].name);
            rc = 2;
        }
    }
    if (write_csv(&o, recs, ill, cols, ncols, err, sizeof err)) {
        fprintf(stderr, "cilium sweep: %s\n", err);
        rc = 1;
    }
    if (have == o.npoints) {
        column maps[MAX_MAPS];
        int nm = 0;
        for (int m = 0; m < o.nmaps; m++)
            nm = add_column(maps, nm, MAX_MAPS, o.maps[m], -1);
        if (nm == 0) {
            for (int c = 0; c < ncols && nm == 0; c++)
                if (!strcmp(cols[c].name, "K"))
                    maps[nm++] = cols[c];
            if (nm == 0 && ncols > 0)
                maps[nm++] = cols[0];
        }
        for (int m = 0; m < nm; m++)
            for (int c = 0; c < ncols; c++)
                if (!strcmp(cols[c].name, maps[m].name))
                    maps[m] = cols[c];
        for (int m = 0; m < nm; m++) {
            int bad = 0;
            for (long i = 0; i < o.npoints; i++)
                bad |= isfinite(column_value(recs[i], &maps[m]));
            if (!bad) {
                fprintf(stderr, "cilium sweep: --map %s: no point has a value for it%s\n",
                        maps[m].name, o.nmaps ? "" : " (no plot)");
                if (o.nmaps && rc == 0)
                    rc = 2;
                continue;
            }
            if ((o.naxes == 1 ? plot_lines(&o, recs, &maps[m])
                              : plot_heatmaps(&o, recs, &maps[m])) &&
                rc == 0)
                rc = 1;
        }
    } else {
        fprintf(stderr,
                "cilium sweep: %ld of %ld points done (--max-points); rerun the same command "
                "to resume\n",
                have, o.npoints);
    }
    if (failed)
        fprintf(stderr,
                "cilium sweep: %ld point(s) failed: see status in %s/sweep.csv and "
                "points/<index>/log.txt\n",
                failed, o.dir);
    if (!pg.quiet)
        fprintf(stderr, "cilium sweep: %s/sweep.csv: %ld rows\n", o.dir, have);

done:
    for (long i = 0; trees && i < o.npoints; i++)
        cJSON_Delete(trees[i]);
    for (long i = 0; recs && i < o.npoints; i++)
        cJSON_Delete(recs[i]);
    free(trees);
    free(recs);
    free(mine);
    free(ill);
    free(todo);
    free(chain);
    cJSON_Delete(base);
    cJSON_Delete(spec);
    for (int k = 0; k < o.naxes; k++)
        axis_free(&o.axes[k]);
    return rc;
}

int cmd_sweep(int argc, char **argv)
{
    return cmd_sweep_run(argc, argv, NULL);
}
