/* drive_lockstep.c: the two lockstep simulators and the exact log (see drive.h). */
#include "drive.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

int drive_lockstep_init(drive_lockstep *ls, const sim_model *m)
{
    memset(ls, 0, sizeof *ls);
    size_t N = m->fil.n_links;
    ls->m = m;
    ls->meas = sim_data_new(m);
    ls->ideal = sim_data_new(m);
    ls->x = calloc(3 * (N + 1), sizeof(double));
    if (!ls->meas || !ls->ideal || !ls->x || sim_reset(ls->meas, 0.0, NULL) != SIM_OK ||
        sim_reset(ls->ideal, 0.0, NULL) != SIM_OK) {
        drive_lockstep_free(ls);
        return -1;
    }
    ls->y = ls->x + N + 1;
    ls->dalpha = ls->y + N + 1;
    return 0;
}

void drive_lockstep_free(drive_lockstep *ls)
{
    sim_data_free(ls->meas);
    sim_data_free(ls->ideal);
    free(ls->x);
    memset(ls, 0, sizeof *ls);
}

/* Tip position and actuator torque of one simulator at its current state. */
static void observe(drive_lockstep *ls, sim_data *d, double tip[2], double *torque, double *th)
{
    size_t N = ls->m->fil.n_links;
    double th0, dth0;
    sim_base(d, &th0, &dth0);
    fil_positions(&ls->m->fil, th0, sim_alpha(d), ls->x, ls->y);
    tip[0] = ls->x[N];
    tip[1] = ls->y[N];
    fil_out out;
    memset(&out, 0, sizeof out);
    out.dalpha = ls->dalpha;
    sim_solve_now(d, &out);
    *torque = out.M_act;
    if (th)
        *th = th0;
}

sim_status drive_lockstep_step(drive_lockstep *ls, const drive_input *in, drive_pred *out,
                               const char **err_out)
{
    double meas[2] = { in->theta_meas, in->omega_meas };
    /* The measured run: a Hermite segment from the last measurement to this one. The first
     * measurement restarts at its own time with a zero-length segment, so the base starts on
     * the measured shaft rather than on the profile. */
    if (!ls->started) {
        if (sim_reset(ls->meas, in->t, NULL) != SIM_OK) {
            *err_out = sim_data_error(ls->meas);
            return SIM_ERR_SOLVER;
        }
        ls->started = 1;
    }
    sim_step1(ls->meas, in->t, meas);
    sim_status st = sim_step2(ls->meas, in->t);
    if (st != SIM_OK) {
        *err_out = sim_data_error(ls->meas);
        return st;
    }
    /* The ideal run: the scene's profile (meas NULL) to the same time. */
    sim_step1(ls->ideal, in->t, NULL);
    st = sim_step2(ls->ideal, in->t);
    if (st != SIM_OK) {
        *err_out = sim_data_error(ls->ideal);
        return st;
    }
    observe(ls, ls->meas, out->tip_meas, &out->torque_meas, NULL);
    observe(ls, ls->ideal, out->tip_cmd, &out->torque_cmd, &out->theta_ideal);
    return SIM_OK;
}

/* ---- the log ---- */

int drive_log_header(FILE *f, const cJSON *scene, double rate_hz)
{
    char *txt = cJSON_PrintUnformatted(scene);
    if (!txt)
        return -1;
    int ok = fprintf(f, "cilium-drive-log 2\nscene %s\nrate %a\n", txt, rate_hz) > 0;
    cJSON_free(txt);
    return ok && fflush(f) == 0 ? 0 : -1;
}

int drive_log_tick(FILE *f, const drive_input *in)
{
    /* hex floats: exact, and strtod reads them back to the same bits */
    return fprintf(f, "tick %ld %a %a %a %a %a %a\n", in->k, in->t, in->t_read, in->theta_cmd,
                   in->theta_meas, in->omega_meas, in->load_nm) > 0
               ? 0
               : -1;
}

/* One line into buf (without its LF, a CR kept), at most cap - 1 bytes: 1 a line, 0 end of
 * file, -1 a read error, -2 too long, -3 a NUL byte inside. */
static int read_line(FILE *f, char *buf, size_t cap, size_t *len)
{
    size_t n = 0;
    int c;
    while ((c = getc_unlocked(f)) != EOF && c != '\n') {
        if (c == 0)
            return -3;
        if (n + 1 >= cap)
            return -2;
        buf[n++] = (char)c;
    }
    buf[n] = 0;
    *len = n;
    if (c == EOF)
        return ferror(f) ? -1 : n ? 1 : 0;
    return 1;
}

/* A decimal count (0 .. DRIVE_LOG_TICKS_MAX) at *p, moving past it and one space. */
static int parse_count(char **p, long *v)
{
    char *e;
    errno = 0;
    if (**p < '0' || **p > '9')
        return -1;
    long x = strtol(*p, &e, 10);
    if (errno || x > DRIVE_LOG_TICKS_MAX || (*e != ' ' && *e != 0))
        return -1;
    *v = x;
    *p = *e == ' ' ? e + 1 : e;
    return 0;
}

typedef struct {
    const char *path;
    long lineno;
    char *err;
    size_t errlen;
} log_ctx;

static int log_fail(const log_ctx *c, const char *what)
{
    snprintf(c->err, c->errlen, "%s:%ld: %s", c->path, c->lineno, what);
    return -1;
}

/* The six doubles of a tick line, each finite and within its range. */
static int parse_tick(const log_ctx *c, char *p, long k, double rate, drive_input *di)
{
    static const char *names[6] = { "t",          "t_read",     "theta_cmd",
                                    "theta_meas", "omega_meas", "load_nm" };
    double v[6];
    char msg[300];
    for (int f = 0; f < 6; f++) {
        char *e;
        errno = 0;
        v[f] = strtod(p, &e);
        if (e == p || (*e != ' ' && *e != 0)) {
            snprintf(msg, sizeof msg, "tick %ld: field %d (%s): not a number", k, f + 2, names[f]);
            return log_fail(c, msg);
        }
        p = *e == ' ' ? e + 1 : e;
    }
    if (*p) {
        snprintf(msg, sizeof msg, "tick %ld: more than the 7 fields (K and six numbers)", k);
        return log_fail(c, msg);
    }
    const double pi = 3.14159265358979323846, tol = 1e-9;
    double lo[6] = { 0,         v[0] - 1.0,           -pi - tol,
                     -pi - tol, -DRIVE_LOG_OMEGA_MAX, -DRIVE_LOG_LOAD_MAX - tol };
    double hi[6] = { DRIVE_LOG_T_MAX, v[0] + 60.0,         pi + tol,
                     pi + tol,        DRIVE_LOG_OMEGA_MAX, DRIVE_LOG_LOAD_MAX + tol };
    for (int f = 0; f < 6; f++) {
        if (!isfinite(v[f]) || !(v[f] >= lo[f] && v[f] <= hi[f])) {
            snprintf(msg, sizeof msg, "tick %ld: field %d (%s) = %.17g: want %s in [%.9g, %.9g]", k,
                     f + 2, names[f], v[f], isfinite(v[f]) ? "a value" : "a finite number", lo[f],
                     hi[f]);
            return log_fail(c, msg);
        }
    }
    /* the tick's time is its number over the rate (format 1 has neither) */
    if (rate > 0) {
        double tk = (double)k * (1.0 / rate);
        if (fabs(v[0] - tk) > 1e-9 * (1.0 + tk)) {
            snprintf(msg, sizeof msg, "tick %ld: t = %.17g is not tick %ld's time %.17g (%g Hz)", k,
                     v[0], k, tk, rate);
            return log_fail(c, msg);
        }
    }
    di->k = k;
    di->t = v[0];
    di->t_read = v[1];
    di->theta_cmd = v[2];
    di->theta_meas = v[3];
    di->omega_meas = v[4];
    di->load_nm = v[5];
    return 0;
}

int drive_log_read(const char *path, cJSON **scene, drive_input **in, size_t *n, char *err,
                   size_t errlen)
{
    *scene = NULL;
    *in = NULL;
    *n = 0;
    struct stat st;
    if (stat(path, &st) == 0 && S_ISDIR(st.st_mode)) {
        snprintf(err, errlen, "%s: is a directory, not a drive log", path);
        return -1;
    }
    FILE *f = fopen(path, "r");
    if (!f) {
        snprintf(err, errlen, "%s: %s", path, strerror(errno));
        return -1;
    }
    char *line = malloc(DRIVE_LOG_LINE_MAX + 1);
    if (!line) {
        fclose(f);
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    log_ctx c = { path, 0, err, errlen };
    size_t cap = 0, len;
    int rc = 0, version = 0, stopped = 0, counted = 0, r;
    long next_k = 0, records = 0;
    double rate = 0;
    char msg[300];
    while (rc == 0 && (r = read_line(f, line, DRIVE_LOG_LINE_MAX + 1, &len)) != 0) {
        c.lineno++;
        if (r < 0) {
            rc = log_fail(&c, r == -1   ? strerror(errno)
                              : r == -2 ? "line longer than 1 MiB (not a drive log?)"
                                        : "NUL byte in the line (not a drive log?)");
            break;
        }
        if (len > 0 && line[len - 1] == '\r')
            line[--len] = 0;
        if (c.lineno == 1) {
            if (!strcmp(line, "cilium-drive-log 1"))
                version = 1;
            else if (!strcmp(line, "cilium-drive-log 2"))
                version = 2;
            else
                rc = log_fail(&c, "not a cilium drive log (want \"cilium-drive-log 2\")");
            continue;
        }
        if (stopped) {
            rc = log_fail(&c, "a record after the stop line");
            break;
        }
        if (++records > DRIVE_LOG_TICKS_MAX + 8) {
            rc = log_fail(&c, "too many records");
            break;
        }
        if (!strncmp(line, "scene ", 6)) {
            if (*scene || *n || next_k) {
                rc = log_fail(&c, "scene: a second scene line, or one after the ticks");
                break;
            }
            const char *end = NULL;
            *scene = cJSON_ParseWithOpts(line + 6, &end, 1);
            if (!*scene) {
                snprintf(msg, sizeof msg, "scene: invalid JSON near byte %ld",
                         end ? (long)(end - line) + 1 : 0L);
                rc = log_fail(&c, msg);
            }
            continue;
        }
        if (version == 2 && !strncmp(line, "rate ", 5)) {
            char *e;
            rate = strtod(line + 5, &e);
            if (e == line + 5 || *e || !(rate >= 1.0 && rate <= 2000.0) || *n || next_k)
                rc = log_fail(&c, "rate: want one number in [1, 2000] ticks/s before the ticks");
            continue;
        }
        if (!strncmp(line, "stop ", 5) || !strcmp(line, "stop")) {
            stopped = 1;
            if (version == 2 && !counted)
                rc = log_fail(&c, "stop without the ticks line before it");
            continue;
        }
        if (version == 1 && !line[0])
            continue;
        if (version == 2 && (!*scene || rate <= 0)) {
            rc = log_fail(&c, "a record before the scene and rate lines");
            break;
        }
        if (counted) {
            rc = log_fail(&c, "a record after the ticks line");
            break;
        }
        char *p;
        long k = next_k, cnt = 0;
        if (version == 2 && !strncmp(line, "ticks ", 6)) {
            p = line + 6;
            if (parse_count(&p, &cnt) || *p)
                rc = log_fail(&c, "ticks: want one count");
            else if (cnt != next_k) {
                snprintf(msg, sizeof msg,
                         "ticks %ld: the records account for %ld ticks (a line missing or extra)",
                         cnt, next_k);
                rc = log_fail(&c, msg);
            }
            counted = 1;
            continue;
        }
        if (version == 2 && (!strncmp(line, "miss ", 5) || !strncmp(line, "skip ", 5))) {
            int skip = line[0] == 's';
            p = line + 5;
            if (parse_count(&p, &k) || (skip && (parse_count(&p, &cnt) || cnt < 1)) || *p) {
                rc = log_fail(&c, skip ? "skip: want a tick number and a count of at least 1"
                                       : "miss: want a tick number");
                break;
            }
            if (k != next_k) {
                snprintf(msg, sizeof msg, "%s %ld: want tick %ld next (a line missing or extra)",
                         skip ? "skip" : "miss", k, next_k);
                rc = log_fail(&c, msg);
                break;
            }
            next_k = skip ? k + cnt : k + 1;
            continue;
        }
        if (strncmp(line, "tick ", 5) != 0) {
            rc = log_fail(&c, version == 2 ? "unknown record (want tick, miss, skip, ticks or stop)"
                                           : "unknown record (want tick, scene or stop)");
            break;
        }
        p = line + 5;
        if (version == 2) {
            if (parse_count(&p, &k)) {
                rc = log_fail(&c, "tick: field 1 (K): want a tick number");
                break;
            }
            if (k != next_k) {
                snprintf(msg, sizeof msg, "tick %ld: want tick %ld next (a line missing or extra)",
                         k, next_k);
                rc = log_fail(&c, msg);
                break;
            }
        }
        drive_input di;
        if (parse_tick(&c, p, k, rate, &di)) {
            rc = -1;
            break;
        }
        if (*n && di.t <= (*in)[*n - 1].t) {
            snprintf(msg, sizeof msg, "tick: time %.17g not after the previous one", di.t);
            rc = log_fail(&c, msg);
            break;
        }
        if (*n == cap) {
            cap = cap ? 2 * cap : 1024;
            drive_input *ni = realloc(*in, cap * sizeof **in);
            if (!ni) {
                snprintf(err, errlen, "out of memory");
                rc = -1;
                break;
            }
            *in = ni;
        }
        (*in)[(*n)++] = di;
        next_k = k + 1;
    }
    if (rc == 0 && !version)
        rc = log_fail(&c, "empty: not a cilium drive log");
    if (rc == 0 && !*scene) {
        snprintf(err, errlen, "%s: no scene line", path);
        rc = -1;
    }
    free(line);
    fclose(f);
    if (rc) {
        cJSON_Delete(*scene);
        *scene = NULL;
        free(*in);
        *in = NULL;
        *n = 0;
    }
    return rc;
}
