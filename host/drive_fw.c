/* drive_fw.c: `cilium drive --via firmware`: the firmware is the bus master (README "Firmware",
 * host-link line protocol); the host configures it (set ...), starts it, and feeds each
 * telemetry line (T k t_ms now_ms angle_urad goal position velocity load timeouts crc late) to
 * the same lockstep simulators and outputs as the direct drive. The tick clock is the board's;
 * the host cannot load the servo (it is behind the firmware). */
#include "drive.h"

#include "bus_host.h"
#include "drive_signal.h"
#include "scene.h"
#include "xl430.h"

#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#define DEG      (180.0 / 3.14159265358979323846)
#define STALL_NM 1.5

typedef struct {
    bus_host *h;
    char buf[2048];
    size_t len;
} link_t;

/* Next line (without LF, CR dropped) into out, waiting up to timeout_ms; 1 got, 0 timeout,
 * -1 transport error. */
static int link_line(link_t *l, char *out, size_t cap, int timeout_ms)
{
    uint64_t deadline = bus_host_now_us() + (uint64_t)timeout_ms * 1000u;
    for (;;) {
        char *nl = memchr(l->buf, '\n', l->len);
        if (nl) {
            size_t n = (size_t)(nl - l->buf);
            size_t k = n < cap - 1 ? n : cap - 1;
            memcpy(out, l->buf, k);
            out[k] = 0;
            if (k && out[k - 1] == '\r')
                out[k - 1] = 0;
            memmove(l->buf, nl + 1, l->len - n - 1);
            l->len -= n + 1;
            return 1;
        }
        if (l->len == sizeof l->buf)
            l->len = 0; /* an overlong line: drop it */
        size_t got = 0;
        int rc = l->h->transport.read(l->h->transport.ctx, (uint8_t *)l->buf + l->len,
                                      sizeof l->buf - l->len, &got, deadline);
        if (rc < 0)
            return -1;
        l->len += got;
        if (!got && bus_host_now_us() >= deadline)
            return 0;
        if (drive_signal_stop())
            return 0;
    }
}

static int link_send(link_t *l, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static int link_send(link_t *l, const char *fmt, ...)
{
    char line[160];
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(line, sizeof line - 1, fmt, ap);
    va_end(ap);
    if (n < 0 || (size_t)n >= sizeof line - 1)
        return -1;
    line[n++] = '\n';
    return l->h->transport.write(l->h->transport.ctx, (const uint8_t *)line, (size_t)n);
}

/* Send a command and wait for its OK/ERR reply (other lines skipped); 0 OK, -1 otherwise with
 * the reply in why. */
static int link_cmd(link_t *l, char *why, size_t wl, const char *fmt, const char *a, double v)
{
    char line[300];
    int rc = a ? link_send(l, fmt, a, v) : link_send(l, "%s", fmt);
    if (rc)
        return -1;
    for (int tries = 0; tries < 50; tries++) {
        int r = link_line(l, line, sizeof line, 2000);
        if (r <= 0) {
            snprintf(why, wl, "%s", r < 0 ? "host link lost" : "no reply");
            return -1;
        }
        if (!strncmp(line, "OK", 2))
            return 0;
        if (!strncmp(line, "ERR", 3)) {
            snprintf(why, wl, "%s", line);
            return -1;
        }
    }
    snprintf(why, wl, "no OK/ERR reply");
    return -1;
}

/* value of key=... in a line, or NULL */
static const char *field(const char *line, const char *key, char *out, size_t cap)
{
    size_t kl = strlen(key);
    for (const char *p = line; (p = strstr(p, key)) != NULL; p++) {
        if ((p == line || p[-1] == ' ') && p[kl] == '=') {
            const char *v = p + kl + 1;
            size_t n = strcspn(v, " ");
            n = n < cap - 1 ? n : cap - 1;
            memcpy(out, v, n);
            out[n] = 0;
            return out;
        }
    }
    return NULL;
}

int drive_run_firmware(const drive_opts *o, const char *scene_name, const cJSON *tree,
                       drive_result *res)
{
    char err[640];
    sim_model m;
    scene_info info;
    drive_stdio_guard();
    if (scene_validate(scene_name, tree, &info, err, sizeof err) ||
        info.model != SCENE_MODEL_LINKS) {
        fprintf(stderr, "cilium drive: %s\n",
                info.model != SCENE_MODEL_LINKS ? "not a links scene" : err);
        return 2;
    }
    if (scene_build(tree, &m, &info)) {
        fprintf(stderr, "cilium drive: out of memory\n");
        return 1;
    }
    double dt = 1.0 / o->rate_hz;
    long dt_ms = lround(dt * 1000.0);
    if (dt_ms < 1 || fabs((double)dt_ms - dt * 1000.0) > 1e-9) {
        fprintf(stderr,
                "cilium drive: --via firmware: --rate %g: the firmware's period is whole "
                "ms (1000/HZ must be an integer)\n",
                o->rate_hz);
        sim_model_free(&m);
        return 2;
    }
    double T = m.drive.period;
    double periods = o->periods > 0 ? o->periods : m.periods;
    long nt = (long)floor(periods * T / dt + 1e-9) + 1;
    double lo = m.drive.centre - m.drive.amplitude, hi = m.drive.centre + m.drive.amplitude;
    drive_out out;
    drive_lockstep ls;
    if (drive_out_open(&out, &m, o->out_dir, tree, o->rate_hz, err, sizeof err)) {
        fprintf(stderr, "cilium drive: %s\n", err);
        sim_model_free(&m);
        return 1;
    }
    if (drive_lockstep_init(&ls, &m)) {
        drive_out_free(&out);
        sim_model_free(&m);
        return 1;
    }
    link_t l;
    memset(&l, 0, sizeof l);
    l.h = bus_host_open(o->port, 1000000, err, sizeof err);
    if (!l.h) {
        fprintf(stderr, "cilium drive: --via firmware: host link: %s\n", err);
        drive_lockstep_free(&ls);
        drive_out_free(&out);
        sim_model_free(&m);
        return 2;
    }
    drive_signals sigs;
    drive_signals_install(&sigs);

    const char *stopped_by = NULL;
    char detail[300] = "", why[300] = "";
    int torque_end = -1;
    long measured = 0, ticks = 0, late = 0, bus_err = 0, quit_waits = 0;
    double sim_wall = 0;
    /* configure: the profile, its clamp, the period, the servo */
    double pv_rad = 1.25 * m.drive.amplitude * (2 * 3.14159265358979323846 / T);
    long pv = lround(ceil(pv_rad / XL430_VELOCITY_UNIT_RAD_S));
    long pa =
        lround(ceil(0.25 * (double)pv * XL430_VELOCITY_UNIT_RAD_S / dt / XL430_ACCEL_UNIT_RAD_S2));
    struct {
        const char *k;
        double v;
    } sets[] = { { "amplitude", m.drive.amplitude },
                 { "period", T },
                 { "centre", m.drive.centre },
                 { "phase", m.drive.phase },
                 { "ramp", m.drive.ramp_periods },
                 { "min", lo - 1e-9 },
                 { "max", hi + 1e-9 },
                 { "dt_ms", (double)dt_ms },
                 { "cycles", (double)nt },
                 { "id", o->id },
                 { "baud", o->baud },
                 { "profile_velocity", (double)(pv < 1 ? 1 : pv) },
                 { "profile_acceleration", (double)(pa > 32767 ? 32767 : pa) } };
    if (link_cmd(&l, why, sizeof why, "ping", NULL, 0)) {
        stopped_by = "no firmware";
        snprintf(detail, sizeof detail, "ping: %s", why);
    }
    if (!stopped_by && link_cmd(&l, why, sizeof why, "set kind sine", NULL, 0)) {
        stopped_by = "firmware refused";
        snprintf(detail, sizeof detail, "%s", why);
    }
    for (size_t i = 0; !stopped_by && i < sizeof sets / sizeof sets[0]; i++) {
        /* plain decimals, at most 15 digits (the firmware's parser) */
        double x = sets[i].v;
        int whole = x == floor(x) && fabs(x) < 1e15;
        if (link_cmd(&l, why, sizeof why, whole ? "set %s %.0f" : "set %s %.9f", sets[i].k, x)) {
            stopped_by = "firmware refused";
            snprintf(detail, sizeof detail, "set %s: %s", sets[i].k, why);
        }
    }
    if (!stopped_by && link_cmd(&l, why, sizeof why, "start", NULL, 0)) {
        stopped_by = "firmware refused";
        snprintf(detail, sizeof detail, "start: %s", why);
    }
    int bringup_fails = 0, stopping = 0, quitting = 0;
    int tty = o->progress < 0 ? isatty(2) : o->progress;
    char line[300], v[64];
    while (!stopped_by) {
        if (drive_signal_stop() && !stopping) {
            link_send(&l, "stop");
            stopping = 1;
        }
        if (drive_signal_urgent() && !quitting) {
            /* a second signal: the firmware's quit switches torque off at once */
            link_send(&l, "quit");
            quitting = 1;
        }
        int r = link_line(&l, line, sizeof line, 5000);
        if (r < 0) {
            stopped_by = "port lost";
            snprintf(detail, sizeof detail, "host link: %s", strerror(errno));
            break;
        }
        if (r == 0) {
            if (drive_signal_stop() && !(quitting && ++quit_waits > 20))
                continue;
            stopped_by = "firmware silent";
            snprintf(detail, sizeof detail, "no line for 5 s");
            break;
        }
        if (!strncmp(line, "T ", 2)) {
            long k, t_ms, now_ms, aurad, goal, pos, vel, load, to, crc, lt;
            if (sscanf(line + 2, "%ld %ld %ld %ld %ld %ld %ld %ld %ld %ld %ld", &k, &t_ms, &now_ms,
                       &aurad, &goal, &pos, &vel, &load, &to, &crc, &lt) != 11)
                continue;
            drive_input in;
            in.k = k;
            in.t = (double)t_ms * 1e-3;
            in.t_read = (double)now_ms * 1e-3;
            in.theta_cmd = (double)aurad * 1e-6;
            in.theta_meas = xl430_ticks_to_rad((int32_t)pos);
            in.omega_meas = xl430_vel_to_rad_s((int32_t)vel);
            in.load_nm = xl430_load_to_fraction((int32_t)load) * STALL_NM;
            ticks = k + 1;
            late = lt;
            bus_err = to + crc;
            if (k < out.next_k || (measured && in.t <= out.rows.rows[out.rows.n - 1].in.t))
                continue;
            if (k > out.next_k) /* slots the board skipped (it fell behind) */
                drive_out_skip(&out, out.next_k, k - out.next_k);
            drive_pred p;
            const char *serr = NULL;
            struct timespec a, b;
            clock_gettime(CLOCK_MONOTONIC, &a);
            if (drive_lockstep_step(&ls, &in, &p, &serr) != SIM_OK) {
                stopped_by = "simulator failed";
                snprintf(detail, sizeof detail, "%s", serr ? serr : "");
                link_send(&l, "stop");
                break;
            }
            clock_gettime(CLOCK_MONOTONIC, &b);
            sim_wall += (double)(b.tv_sec - a.tv_sec) + 1e-9 * (double)(b.tv_nsec - a.tv_nsec);
            drive_out_tick(&out, &ls, &in, &p);
            measured++;
            if (o->progress && measured % 25 == 0)
                fprintf(stderr,
                        "%scilium drive: firmware tick %ld/%ld cmd=%+7.2f meas=%+7.2f deg%s",
                        tty ? "\r" : "", k + 1, nt, in.theta_cmd * DEG, in.theta_meas * DEG,
                        tty ? "" : "\n");
        } else if (!strncmp(line, "BRINGUP fail", 12) || !strncmp(line, "BRINGUP refused", 15)) {
            if (++bringup_fails >= 3 || line[8] == 'r') {
                link_send(&l, "stop");
                stopped_by = line[8] == 'r' ? "wrong model" : "no servo";
                snprintf(detail, sizeof detail, "%s", line);
            }
        } else if (quitting && !strncmp(line, "OK quit", 7)) {
            stopped_by = "signal";
            snprintf(detail, sizeof detail, "%s twice: %.200s",
                     drive_signal_name(drive_signal_stop()), line);
            torque_end = strstr(line, "torque=off") ? 0 : -1;
        } else if (!strncmp(line, "STOPPED", 7)) {
            stopped_by = drive_signal_stop() ? "signal" : "completed";
            snprintf(detail, sizeof detail, "%s", line);
            if (field(line, "torque", v, sizeof v))
                torque_end = !strcmp(v, "off") ? 0 : !strcmp(v, "on") ? 1 : -1;
        } else if (!strncmp(line, "FAULT", 5)) {
            field(line, "reason", v, sizeof v);
            stopped_by = !strcmp(v, "alert")     ? "servo error"
                         : !strcmp(v, "timeout") ? "servo not answering"
                                                 : "bus errors";
            snprintf(detail, sizeof detail, "%s", line);
            if (field(line, "torque", v, sizeof v))
                torque_end = !strcmp(v, "off") ? 0 : -1;
        }
    }
    if (o->progress && tty)
        fputc('\n', stderr);
    drive_out_close(&out, stopped_by);
    cJSON *sum = cJSON_CreateObject();
    cJSON_AddItemToObject(sum, "scene", cJSON_Duplicate(tree, 1));
    cJSON *warn = cJSON_AddArrayToObject(sum, "warnings");
    cJSON *po = cJSON_AddObjectToObject(sum, "port");
    cJSON_AddStringToObject(po, "port", o->port);
    cJSON_AddStringToObject(po, "via", "firmware (host link; the board is the bus master)");
    cJSON_AddNumberToObject(po, "rate_hz", o->rate_hz);
    cJSON_AddStringToObject(po, "load", "none (the servo is behind the firmware)");
    cJSON_AddStringToObject(sum, "stopped_by", stopped_by ? stopped_by : "unknown");
    cJSON_AddStringToObject(sum, "stop_detail", detail);
    drive_metrics(&out.rows, &m, cJSON_AddObjectToObject(sum, "metrics"), warn);
    cJSON *st = cJSON_AddObjectToObject(sum, "stats");
    cJSON_AddNumberToObject(st, "ticks", (double)ticks);
    cJSON_AddNumberToObject(st, "ticks_planned", (double)nt);
    cJSON_AddNumberToObject(st, "measured", (double)measured);
    cJSON_AddNumberToObject(st, "late_ticks", (double)late);
    cJSON_AddNumberToObject(st, "bus_errors", (double)bus_err);
    cJSON_AddNumberToObject(st, "sim_wall_s", sim_wall);
    cJSON_AddNumberToObject(st, "sim_share_of_tick", ticks ? sim_wall / ((double)ticks * dt) : 0);
    cJSON *sv = cJSON_AddObjectToObject(sum, "servo");
    cJSON_AddNumberToObject(sv, "torque_enable_end", torque_end);
    if (measured >= 2 && drive_out_plots(&out, err, sizeof err))
        cJSON_AddItemToArray(warn, cJSON_CreateString(err));
    char path[4096];
    snprintf(path, sizeof path, "%s/summary.json", o->out_dir);
    char *txt = cJSON_Print(sum);
    FILE *f = txt ? fopen(path, "w") : NULL;
    int wrote = f && fputs(txt, f) >= 0;
    if (f && fclose(f))
        wrote = 0;
    cJSON_free(txt);
    int rc = stopped_by && !strcmp(stopped_by, "completed") && wrote ? 0 : 1;
    if (o->report)
        printf("cilium drive: %s: via firmware: %s after %ld ticks (%ld measured); %s\n",
               o->out_dir, stopped_by ? stopped_by : "unknown", ticks, measured, detail);
    if (rc)
        fprintf(stderr, "cilium drive: via firmware: stopped by %s: %s\n",
                stopped_by ? stopped_by : "unknown", detail);
    if (res) {
        memset(res, 0, sizeof *res);
        res->stopped_by = stopped_by;
        res->ticks = ticks;
        res->measured = measured;
        res->late_ticks = late;
        res->bus_errors = bus_err;
        res->torque_enable_end = torque_end;
        res->model_torque_end = -1;
    }
    cJSON_Delete(sum);
    bus_host_close(l.h);
    drive_signals_restore(&sigs);
    drive_lockstep_free(&ls);
    drive_out_free(&out);
    sim_model_free(&m);
    return rc;
}
