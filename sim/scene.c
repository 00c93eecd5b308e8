/* scene.c: scene loading, overrides, validation and the model they build (see scene.h). */
#include "scene.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Defaults: every key a links scene may omit. Laws' parameters E_L, E_R have none. */
static const char scene_defaults[] =
    "{\"units\":\"dimensionless\",\"model\":\"links\","
    "\"filament\":{\"links\":40,\"length\":1.0,"
    "\"stiffness\":{\"law\":\"uniform\",\"E\":1.6e-3,\"eps\":0.1}},"
    "\"fluid\":{\"drag_ratio\":2.0,\"c_n\":1.0},"
    "\"actuation\":{\"profile\":\"sine\",\"amplitude\":1.5707963267948966,"
    "\"period\":6.283185307179586,\"phase\":0.0,\"centre\":0.0,\"ramp_periods\":0.0},"
    "\"solver\":{\"rtol\":1e-8,\"atol\":1e-10,\"linear\":\"auto\",\"bandwidth\":2,"
    "\"max_steps\":100000,\"hmax\":0.0},"
    "\"run\":{\"periods\":10,\"samples_per_period\":200,\"until_periodic\":false,"
    "\"periodic_tol\":1e-6},"
    "\"outputs\":[\"tip\"]}";

/* A beam scene's defaults where they differ from the links scene's: beam_params_default's
 * (sim/beam.c; tests/scene/test_scene_beam_defaults keeps the two in step), merged over the
 * defaults above when the file (or a --set) says "model": "beam". */
static const char scene_beam_defaults[] =
    "{\"filament\":{\"stiffness\":{\"law\":\"uniform\",\"E\":1e-4}},"
    "\"actuation\":{\"amplitude\":0.1},\"solver\":{\"max_steps\":200000},"
    "\"run\":{\"periods\":20,\"periodic_tol\":1e-8},"
    "\"outputs\":[\"tip\",\"envelope\",\"decay_length\"]}";

/* Whether the file or an override sets model to "beam" (the last word wins, as set_path). */
static int wants_beam(const cJSON *file, const char *const *overrides, size_t n_overrides)
{
    const cJSON *mdl = cJSON_GetObjectItemCaseSensitive(file, "model");
    int beam = cJSON_IsString(mdl) && !strcmp(mdl->valuestring, "beam");
    for (size_t i = 0; i < n_overrides; i++)
        if (!strncmp(overrides[i], "model=", 6))
            beam = !strcmp(overrides[i] + 6, "beam") || !strcmp(overrides[i] + 6, "\"beam\"");
    return beam;
}

/* Known key paths ("*" after a prefix: any subtree, left to the beam solver). */
static const char *const known_links[] = { "units",
                                           "model",
                                           "name",
                                           "comment",
                                           "filament",
                                           "filament.links",
                                           "filament.length",
                                           "filament.link_lengths",
                                           "filament.radius",
                                           "filament.stiffness",
                                           "filament.stiffness.law",
                                           "filament.stiffness.E",
                                           "filament.stiffness.E_L",
                                           "filament.stiffness.E_R",
                                           "filament.stiffness.eps",
                                           "filament.limits",
                                           "filament.limits.min_deg",
                                           "filament.limits.max_deg",
                                           "filament.limits.method",
                                           "filament.limits.stiffness",
                                           "filament.limits.tol",
                                           "fluid",
                                           "fluid.drag_ratio",
                                           "fluid.c_n",
                                           "fluid.viscosity",
                                           "fluid.coefficients",
                                           "fluid.density",
                                           "actuation",
                                           "actuation.profile",
                                           "actuation.amplitude",
                                           "actuation.period",
                                           "actuation.phase",
                                           "actuation.centre",
                                           "actuation.ramp_periods",
                                           "solver",
                                           "solver.rtol",
                                           "solver.atol",
                                           "solver.linear",
                                           "solver.bandwidth",
                                           "solver.max_steps",
                                           "solver.hmax",
                                           "run",
                                           "run.periods",
                                           "run.samples_per_period",
                                           "run.until_periodic",
                                           "run.periodic_tol",
                                           "outputs",
                                           NULL };
static const char *const known_beam_only[] = { "filament.grid", "filament.order", "beam",
                                               "solver.jacobian_every", NULL };

static const char *const output_names[] = { "tip",       "shape", "curvature", "K",
                                            "pin_force", "plots", "energy",    NULL };

typedef struct {
    const char *name;
    char *err;
    size_t errlen;
} vctx;

static int fail(vctx *v, const char *path, const char *fmt, ...)
{
    char msg[256];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    snprintf(v->err, v->errlen, "%s: %s: %s", v->name, path, msg);
    return -1;
}

#define SCENE_PI 3.14159265358979323846

/* Split a dotted path in place: the segments, NUL-terminated, up to max; returns the count
 * (0 for an empty segment, which no key path has). */
static int split_path(char *buf, char **seg, int max)
{
    int n = 0;
    for (char *p = buf; n < max;) {
        seg[n++] = p;
        char *dot = strchr(p, '.');
        if (!dot)
            break;
        *dot = 0;
        p = dot + 1;
    }
    for (int i = 0; i < n; i++)
        if (!seg[i][0])
            return 0;
    return n;
}

/* Item at a dotted path (objects only), or NULL. */
static cJSON *get_path(const cJSON *tree, const char *path)
{
    char buf[256], *seg[16];
    snprintf(buf, sizeof buf, "%s", path);
    int n = split_path(buf, seg, 16);
    const cJSON *node = n ? tree : NULL;
    for (int i = 0; i < n && node; i++)
        node = cJSON_IsObject(node) ? cJSON_GetObjectItemCaseSensitive(node, seg[i]) : NULL;
    return (cJSON *)node;
}

/* Deep merge src into dst: objects merge key by key, anything else replaces. */
static int merge(cJSON *dst, const cJSON *src)
{
    for (const cJSON *s = src->child; s; s = s->next) {
        cJSON *d = cJSON_GetObjectItemCaseSensitive(dst, s->string);
        if (d && cJSON_IsObject(d) && cJSON_IsObject(s)) {
            if (merge(d, s))
                return -1;
            continue;
        }
        cJSON *c = cJSON_Duplicate(s, 1);
        if (!c)
            return -1;
        if (d)
            cJSON_ReplaceItemInObjectCaseSensitive(dst, s->string, c);
        else
            cJSON_AddItemToObject(dst, s->string, c);
    }
    return 0;
}

/* Value of an override: number, true/false/null, JSON array or object, else a string. */
static cJSON *parse_value(const char *text)
{
    if (!strcmp(text, "true"))
        return cJSON_CreateBool(1);
    if (!strcmp(text, "false"))
        return cJSON_CreateBool(0);
    if (!strcmp(text, "null"))
        return cJSON_CreateNull();
    if (text[0] == '[' || text[0] == '{')
        return cJSON_Parse(text);
    char *end;
    errno = 0;
    double v = strtod(text, &end);
    if (end != text && *end == 0)
        return cJSON_CreateNumber(v); /* also "nan", "inf": validation rejects them */
    return cJSON_CreateString(text);
}

/* Put item at the dotted path, creating objects on the way. Takes ownership of item. */
static int set_path(cJSON *tree, const char *path, cJSON *item)
{
    char buf[256], *seg[16];
    snprintf(buf, sizeof buf, "%s", path);
    int n = split_path(buf, seg, 16);
    cJSON *node = tree;
    for (int i = 0; i < n; i++) {
        if (!cJSON_IsObject(node))
            break;
        cJSON *child = cJSON_GetObjectItemCaseSensitive(node, seg[i]);
        if (i == n - 1) {
            if (child)
                cJSON_ReplaceItemInObjectCaseSensitive(node, seg[i], item);
            else
                cJSON_AddItemToObject(node, seg[i], item);
            return 0;
        }
        if (!child) {
            child = cJSON_CreateObject();
            cJSON_AddItemToObject(node, seg[i], child);
        }
        node = child;
    }
    cJSON_Delete(item);
    return -1;
}

int scene_set_number(cJSON *tree, const char *path, double v)
{
    cJSON *n = cJSON_CreateNumber(v);
    return n ? set_path(tree, path, n) : -1;
}

static int in_list(const char *const *list, const char *path)
{
    for (size_t i = 0; list[i]; i++) {
        size_t n = strlen(list[i]);
        if (!strcmp(list[i], path))
            return 1;
        /* beam-only entries cover their subtree */
        if (list == known_beam_only && !strncmp(list[i], path, n) && path[n] == '.')
            return 1;
    }
    return 0;
}

/* Every key of every object is known (a "comment" is allowed anywhere). */
static int check_keys(vctx *v, const cJSON *obj, const char *prefix, int beam)
{
    for (const cJSON *c = obj->child; c; c = c->next) {
        char path[256];
        if (prefix[0])
            snprintf(path, sizeof path, "%s.%s", prefix, c->string);
        else
            snprintf(path, sizeof path, "%s", c->string);
        if (!strcmp(c->string, "comment"))
            continue;
        if (in_list(known_beam_only, path)) {
            if (!beam)
                return fail(v, path, "only for model \"beam\"");
            continue;
        }
        if (!in_list(known_links, path))
            return fail(v, path, "unknown key");
        if (cJSON_IsObject(c) && check_keys(v, c, path, beam))
            return -1;
    }
    return 0;
}

/* Typed getters: present (after the defaults) and of the right type, finite numbers. */
static int get_num(vctx *v, const cJSON *t, const char *path, double *out)
{
    const cJSON *n = get_path(t, path);
    if (!n)
        return fail(v, path, "missing");
    if (!cJSON_IsNumber(n))
        return fail(v, path, "must be a number");
    if (!isfinite(n->valuedouble))
        return fail(v, path, "must be finite (got %g)", n->valuedouble);
    *out = n->valuedouble;
    return 0;
}

static int get_pos(vctx *v, const cJSON *t, const char *path, double *out)
{
    if (get_num(v, t, path, out))
        return -1;
    if (!(*out > 0.0))
        return fail(v, path, "must be > 0 (got %g)", *out);
    return 0;
}

static int get_nonneg(vctx *v, const cJSON *t, const char *path, double *out)
{
    if (get_num(v, t, path, out))
        return -1;
    if (*out < 0.0)
        return fail(v, path, "must be >= 0 (got %g)", *out);
    return 0;
}

static int get_int(vctx *v, const cJSON *t, const char *path, long lo, long hi, long *out)
{
    double x = 0.0;
    if (get_num(v, t, path, &x))
        return -1;
    if (x != floor(x))
        return fail(v, path, "must be an integer (got %g)", x);
    if (x < (double)lo || x > (double)hi)
        return fail(v, path, "must be in [%ld, %ld] (got %g)", lo, hi, x);
    *out = (long)x;
    return 0;
}

static int get_str(vctx *v, const cJSON *t, const char *path, const char *const *choices,
                   int *index)
{
    const cJSON *n = get_path(t, path);
    if (!n)
        return fail(v, path, "missing");
    if (!cJSON_IsString(n))
        return fail(v, path, "must be a string");
    for (int i = 0; choices[i]; i++)
        if (!strcmp(n->valuestring, choices[i])) {
            *index = i;
            return 0;
        }
    char list[160] = "";
    for (int i = 0; choices[i]; i++) {
        strncat(list, i ? ", " : "", sizeof list - strlen(list) - 1);
        strncat(list, choices[i], sizeof list - strlen(list) - 1);
    }
    return fail(v, path, "unknown value \"%s\" (one of: %s)", n->valuestring, list);
}

static int get_bool(vctx *v, const cJSON *t, const char *path, int *out)
{
    const cJSON *n = get_path(t, path);
    if (!n)
        return fail(v, path, "missing");
    if (!cJSON_IsBool(n))
        return fail(v, path, "must be true or false");
    *out = cJSON_IsTrue(n) ? 1 : 0;
    return 0;
}

static const char *const units_names[] = { "dimensionless", "si", NULL };
static const char *const model_names[] = { "links", "beam", NULL };
static const char *const law_names[] = { "uniform", "tanh-secant", "tanh-tangent", "hinge", NULL };
static const char *const method_names[] = { "events", "penalty", NULL };
static const char *const coef_names[] = { "slender", "ratio", NULL };
static const char *const profile_names[] = { "sine", NULL };
static const char *const linear_names[] = { "auto", "dense", "band", "elastic", NULL };

int scene_validate(const char *name, const cJSON *t, scene_info *info, char *err, size_t errlen)
{
    vctx v = { name, err, errlen };
    vctx *V = &v;
    int k;
    double x = 0.0, y = 0.0;
    long n;
    memset(info, 0, sizeof *info);
    if (!cJSON_IsObject(t))
        return fail(V, "(top)", "must be an object");
    if (get_str(V, t, "model", model_names, &k))
        return -1;
    info->model = (scene_model_kind)k;
    if (check_keys(V, t, "", info->model == SCENE_MODEL_BEAM))
        return -1;
    if (get_str(V, t, "units", units_names, &k))
        return -1;
    info->si = k == 1;
    const cJSON *nm = get_path(t, "name");
    if (nm && !cJSON_IsString(nm))
        return fail(V, "name", "must be a string");

    /* filament geometry */
    if (get_int(V, t, "filament.links", 1, 1000000, &n) || get_pos(V, t, "filament.length", &x))
        return -1;
    const cJSON *ll = get_path(t, "filament.link_lengths");
    if (ll) {
        if (!cJSON_IsArray(ll) || cJSON_GetArraySize(ll) < 1)
            return fail(V, "filament.link_lengths", "must be a non-empty array of lengths");
        int i = 0;
        for (const cJSON *e = ll->child; e; e = e->next, i++) {
            char p[64];
            snprintf(p, sizeof p, "filament.link_lengths[%d]", i);
            if (!cJSON_IsNumber(e))
                return fail(V, p, "must be a number");
            if (!isfinite(e->valuedouble) || !(e->valuedouble > 0.0))
                return fail(V, p, "must be a length > 0 (got %g)", e->valuedouble);
        }
    }
    if (info->si && get_pos(V, t, "filament.radius", &x))
        return -1;

    /* stiffness law */
    if (get_str(V, t, "filament.stiffness.law", law_names, &k))
        return -1;
    int law = k;
    if (get_pos(V, t, "filament.stiffness.eps", &x))
        return -1;
    if (law == 0 || law == 3) {
        if (get_nonneg(V, t, "filament.stiffness.E", &x))
            return -1;
    } else {
        double eL, eR;
        if (get_pos(V, t, "filament.stiffness.E_R", &eR) ||
            get_pos(V, t, "filament.stiffness.E_L", &eL))
            return -1;
        if (eL < eR)
            return fail(V, "filament.stiffness.E_L", "must be >= E_R (got %g < %g)", eL, eR);
        info->secant_ill_posed = law == 1 && eL / eR > FIL_LAW_SECANT_RATIO_LIMIT;
    }

    /* joint limits */
    const cJSON *lim = get_path(t, "filament.limits");
    if (law == 3 && !lim)
        return fail(V, "filament.limits", "required by law \"hinge\"");
    if (lim) {
        if (!cJSON_IsObject(lim))
            return fail(V, "filament.limits", "must be an object");
        if (get_num(V, t, "filament.limits.min_deg", &x) ||
            get_num(V, t, "filament.limits.max_deg", &y))
            return -1;
        if (!(x < y))
            return fail(V, "filament.limits.max_deg", "must be > min_deg (got %g <= %g)", y, x);
        if (x < -180.0 || y > 180.0)
            return fail(V, x < -180.0 ? "filament.limits.min_deg" : "filament.limits.max_deg",
                        "must be within [-180, 180] (got %g)", x < -180.0 ? x : y);
        if (get_path(t, "filament.limits.method") &&
            get_str(V, t, "filament.limits.method", method_names, &k))
            return -1;
        if (get_path(t, "filament.limits.stiffness") &&
            get_pos(V, t, "filament.limits.stiffness", &x))
            return -1;
        if (get_path(t, "filament.limits.tol") && get_pos(V, t, "filament.limits.tol", &x))
            return -1;
    }

    /* fluid */
    if (get_pos(V, t, "fluid.drag_ratio", &x) || get_pos(V, t, "fluid.c_n", &x))
        return -1;
    if (info->si) {
        if (get_pos(V, t, "fluid.viscosity", &x))
            return -1;
        if (get_path(t, "fluid.coefficients") &&
            get_str(V, t, "fluid.coefficients", coef_names, &k))
            return -1;
    }
    if (get_path(t, "fluid.density") && get_pos(V, t, "fluid.density", &x))
        return -1;

    /* actuation */
    if (get_str(V, t, "actuation.profile", profile_names, &k) ||
        get_nonneg(V, t, "actuation.amplitude", &x) || get_pos(V, t, "actuation.period", &x) ||
        get_num(V, t, "actuation.phase", &x) || get_num(V, t, "actuation.centre", &x) ||
        get_nonneg(V, t, "actuation.ramp_periods", &x))
        return -1;
    /* finite is not enough: the drive's angle and rate A 2 pi / T must stay representable
     * (a denormal period makes 2 pi / T infinite, a huge amplitude overflows the drag), and
     * sin of a huge phase has no digits left. Bounds far beyond any cilium drive. */
    {
        double A = get_path(t, "actuation.amplitude")->valuedouble;
        double T = get_path(t, "actuation.period")->valuedouble;
        double ph = get_path(t, "actuation.phase")->valuedouble;
        double c0 = get_path(t, "actuation.centre")->valuedouble;
        if (A > 1e3)
            return fail(V, "actuation.amplitude", "must be <= 1000 rad (got %g)", A);
        if (T < 1e-9 || T > 1e9)
            return fail(V, "actuation.period", "must be within [1e-9, 1e9] (got %g)", T);
        if (fabs(ph) > 1e3)
            return fail(V, "actuation.phase", "must be within [-1000, 1000] rad (got %g)", ph);
        if (fabs(c0) > 1e3)
            return fail(V, "actuation.centre", "must be within [-1000, 1000] rad (got %g)", c0);
    }

    /* solver */
    if (get_pos(V, t, "solver.rtol", &x) || get_pos(V, t, "solver.atol", &x) ||
        get_str(V, t, "solver.linear", linear_names, &k) ||
        get_int(V, t, "solver.bandwidth", 0, 1000000, &n) ||
        get_int(V, t, "solver.max_steps", 1, 1000000000, &n) || get_nonneg(V, t, "solver.hmax", &x))
        return -1;

    /* run */
    if (get_pos(V, t, "run.periods", &x) ||
        get_int(V, t, "run.samples_per_period", 1, 1000000, &n) ||
        get_bool(V, t, "run.until_periodic", &k) || get_pos(V, t, "run.periodic_tol", &x))
        return -1;

    /* outputs (a beam scene's are the beam solver's: beam_params_from_json checks them) */
    const cJSON *outs = get_path(t, "outputs");
    if (!cJSON_IsArray(outs))
        return fail(V, "outputs", "must be an array of names");
    if (info->model == SCENE_MODEL_BEAM)
        return 0;
    int i = 0;
    for (const cJSON *e = outs->child; e; e = e->next, i++) {
        char p[64];
        snprintf(p, sizeof p, "outputs[%d]", i);
        if (!cJSON_IsString(e))
            return fail(V, p, "must be a string");
        int found = -1;
        for (int j = 0; output_names[j]; j++)
            if (!strcmp(e->valuestring, output_names[j]))
                found = j;
        if (found < 0)
            return fail(V, p, "unknown output \"%s\"", e->valuestring);
        info->outputs |= 1u << found;
    }
    return 0;
}

/* A key twice in one object of the file (cJSON keeps both; which one counts would depend on
 * the merge): rejected with its path. Arrays' objects are checked too. */
static int find_duplicate(vctx *v, const cJSON *obj, const char *prefix)
{
    int i = 0;
    /* the pairwise check is quadratic: no scene object has anywhere near 4096 keys */
    if (cJSON_IsObject(obj) && cJSON_GetArraySize(obj) > 4096)
        return fail(v, prefix[0] ? prefix : "(top)", "more than 4096 keys");
    for (const cJSON *c = obj->child; c; c = c->next, i++) {
        char path[256];
        if (cJSON_IsObject(obj) && c->string) {
            for (const cJSON *e = obj->child; e != c; e = e->next)
                if (e->string && !strcmp(e->string, c->string)) {
                    snprintf(path, sizeof path, "%s%s%s", prefix, prefix[0] ? "." : "", c->string);
                    return fail(v, path, "duplicate key");
                }
            snprintf(path, sizeof path, "%s%s%s", prefix, prefix[0] ? "." : "", c->string);
        } else {
            snprintf(path, sizeof path, "%s[%d]", prefix, i);
        }
        if ((cJSON_IsObject(c) || cJSON_IsArray(c)) && find_duplicate(v, c, path))
            return -1;
    }
    return 0;
}

cJSON *scene_parse(const char *name, const char *text, const char *const *overrides,
                   size_t n_overrides, char *err, size_t errlen)
{
    vctx v = { name, err, errlen };
    cJSON *file = cJSON_Parse(text);
    if (!file) {
        const char *at = cJSON_GetErrorPtr();
        long off = at && at >= text ? (long)(at - text) : -1;
        fail(&v, "(json)", "malformed JSON near byte %ld", off);
        return NULL;
    }
    if (!cJSON_IsObject(file)) {
        cJSON_Delete(file);
        fail(&v, "(top)", "must be an object");
        return NULL;
    }
    if (find_duplicate(&v, file, "")) {
        cJSON_Delete(file);
        return NULL;
    }
    /* The overrides go into the file's tree before the defaults fill what is missing, so a
     * --set that replaces a whole object (filament.stiffness={...}) keeps the defaults of the
     * keys it leaves out (eps), as the same object in the file would. */
    for (size_t i = 0; i < n_overrides; i++) {
        const char *eq = strchr(overrides[i], '=');
        char key[256];
        if (!eq || eq == overrides[i] || (size_t)(eq - overrides[i]) >= sizeof key) {
            fail(&v, overrides[i], "--set wants key.path=value");
            cJSON_Delete(file);
            return NULL;
        }
        memcpy(key, overrides[i], (size_t)(eq - overrides[i]));
        key[eq - overrides[i]] = 0;
        cJSON *val = parse_value(eq + 1);
        if (!val || set_path(file, key, val)) {
            fail(&v, key, "cannot set (value \"%s\")", eq + 1);
            cJSON_Delete(file);
            return NULL;
        }
    }
    cJSON *tree = cJSON_Parse(scene_defaults);
    cJSON *beam =
        wants_beam(file, overrides, n_overrides) ? cJSON_Parse(scene_beam_defaults) : NULL;
    int bad = !tree || (beam && merge(tree, beam));
    cJSON_Delete(beam);
    if (bad || merge(tree, file)) {
        cJSON_Delete(file);
        cJSON_Delete(tree);
        fail(&v, "(top)", "out of memory");
        return NULL;
    }
    cJSON_Delete(file);
    scene_info info;
    if (scene_validate(name, tree, &info, err, errlen)) {
        cJSON_Delete(tree);
        return NULL;
    }
    return tree;
}

cJSON *scene_load(const char *path, const char *const *overrides, size_t n_overrides, char *err,
                  size_t errlen)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        snprintf(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        return NULL;
    }
    size_t cap = 4096, len = 0;
    char *buf = malloc(cap);
    while (buf) {
        size_t r = fread(buf + len, 1, cap - len - 1, f);
        len += r;
        if (len + 1 < cap)
            break;
        char *nb = realloc(buf, cap *= 2);
        if (!nb)
            free(buf);
        buf = nb;
    }
    fclose(f);
    if (!buf) {
        snprintf(err, errlen, "%s: out of memory", path);
        return NULL;
    }
    buf[len] = 0;
    cJSON *t = scene_parse(path, buf, overrides, n_overrides, err, errlen);
    free(buf);
    return t;
}

static double num(const cJSON *t, const char *path, double dflt)
{
    const cJSON *n = get_path(t, path);
    return n && cJSON_IsNumber(n) ? n->valuedouble : dflt;
}

static const char *str(const cJSON *t, const char *path, const char *dflt)
{
    const cJSON *n = get_path(t, path);
    return n && cJSON_IsString(n) ? n->valuestring : dflt;
}

int scene_build(const cJSON *t, sim_model *m, scene_info *info)
{
    char err[8];
    if (scene_validate("", t, info, err, sizeof err))
        return -1;
    const cJSON *ll = get_path(t, "filament.link_lengths");
    size_t N = ll ? (size_t)cJSON_GetArraySize(ll) : (size_t)num(t, "filament.links", 1);
    if (sim_model_init(m, N))
        return -1;
    double L = num(t, "filament.length", 1.0);
    size_t k = 0;
    if (ll)
        for (const cJSON *e = ll->child; e; e = e->next)
            m->h[k++] = e->valuedouble;
    else
        for (k = 0; k < N; k++)
            m->h[k] = L / (double)N;

    /* drag: dimensionless c_n and ratio; SI slender-body coefficients per link (MODEL.md 2) */
    double ratio = num(t, "fluid.drag_ratio", 2.0);
    for (k = 0; k < N; k++) {
        if (info->si) {
            double mu = num(t, "fluid.viscosity", 1.0), a = num(t, "filament.radius", 1e-3);
            double lg = log(2.0 * m->h[k] / a);
            m->c_n[k] = 4.0 * SCENE_PI * mu / (lg + 0.5);
            if (!strcmp(str(t, "fluid.coefficients", "slender"), "slender"))
                m->c_t[k] = 2.0 * SCENE_PI * mu / (lg - 0.5);
            else
                m->c_t[k] = m->c_n[k] / ratio;
        } else {
            m->c_n[k] = num(t, "fluid.c_n", 1.0);
            m->c_t[k] = m->c_n[k] / ratio;
        }
    }

    /* law */
    const char *law = str(t, "filament.stiffness.law", "uniform");
    fil_law *fl = &m->fil.law;
    fl->eps = num(t, "filament.stiffness.eps", 0.1);
    fl->E = num(t, "filament.stiffness.E", 0.0);
    fl->E_L = num(t, "filament.stiffness.E_L", 0.0);
    fl->E_R = num(t, "filament.stiffness.E_R", 0.0);
    if (!strcmp(law, "tanh-secant"))
        fl->kind = FIL_LAW_TANH_SECANT;
    else if (!strcmp(law, "tanh-tangent"))
        fl->kind = FIL_LAW_TANH_TANGENT;
    else
        fl->kind = FIL_LAW_UNIFORM; /* uniform, hinge (uniform inside the range) */

    /* limits */
    if (get_path(t, "filament.limits")) {
        const char *meth = str(t, "filament.limits.method", "events");
        m->fil.limits = !strcmp(meth, "penalty") ? FIL_LIMITS_PENALTY : FIL_LIMITS_EVENTS;
        m->fil.alpha_min = num(t, "filament.limits.min_deg", 0.0) * SCENE_PI / 180.0;
        m->fil.alpha_max = num(t, "filament.limits.max_deg", 90.0) * SCENE_PI / 180.0;
        m->event_tol = num(t, "filament.limits.tol", 1e-9);
        /* default penalty stiffness: 1e4 times the drag torque scale c_n L^3 of the filament
         * per unit rate (a moment per rad) */
        double Ltot = 0.0;
        for (k = 0; k < N; k++)
            Ltot += m->h[k];
        double scale = m->c_n[0] * Ltot * Ltot * Ltot / m->drive.period;
        m->fil.k_pen = num(t, "filament.limits.stiffness", 1e4 * scale);
    }
    fil_model_prepare(&m->fil);

    /* actuation */
    m->drive.amplitude = num(t, "actuation.amplitude", 0.0);
    m->drive.period = num(t, "actuation.period", 2 * SCENE_PI);
    m->drive.phase = num(t, "actuation.phase", 0.0);
    m->drive.centre = num(t, "actuation.centre", 0.0);
    m->drive.ramp_periods = num(t, "actuation.ramp_periods", 0.0);

    /* solver, run */
    m->rtol = num(t, "solver.rtol", 1e-8);
    m->atol = num(t, "solver.atol", 1e-10);
    const char *lin = str(t, "solver.linear", "auto");
    m->linsol = !strcmp(lin, "band")      ? SIM_LINSOL_BAND
                : !strcmp(lin, "dense")   ? SIM_LINSOL_DENSE
                : !strcmp(lin, "elastic") ? SIM_LINSOL_ELASTIC
                                          : SIM_LINSOL_AUTO;
    m->bandwidth = (int)num(t, "solver.bandwidth", 2);
    m->max_steps = (long)num(t, "solver.max_steps", 100000);
    m->hmax = num(t, "solver.hmax", 0.0);
    m->periods = num(t, "run.periods", 10);
    m->samples_per_period = (int)num(t, "run.samples_per_period", 200);
    m->until_periodic = cJSON_IsTrue(get_path(t, "run.until_periodic"));
    m->periodic_tol = num(t, "run.periodic_tol", 1e-6);
    return 0;
}
