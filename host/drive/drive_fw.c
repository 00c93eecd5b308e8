/* drive_fw.c: `cilium drive --via firmware`, the firmware's telemetry as the tick source of a
 * drive session (drive_session.h): the firmware is the bus master (its host-link line
 * protocol); the host configures it (set ...), starts it, and hands each telemetry line
 * (T k t_ms now_ms angle_urad goal position velocity load timeouts crc late) to the session as
 * a measured tick, so the same lockstep simulators and outputs follow it as the host's own
 * drive. The tick clock is the board's; the host cannot load the servo (it is behind the
 * firmware); the safe stop is the firmware's, asked for with "stop" (a second signal: "quit",
 * torque off at once). */
#include "drive.h"

#include "bus_host.h"
#include "drive_session.h"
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

/* The source's state. */
typedef struct {
    link_t l;
    int stop_sent, quit_sent, done; /* done: the firmware reported its stop (or quit) */
    int bringup_fails;
    uint64_t last_line_us; /* when the firmware's last line came (0: none yet) */
    int torque_end;        /* from the firmware's STOPPED / FAULT / quit line, -1 unknown */
} fw_t;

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

/* Torque from a STOPPED or FAULT line's torque= field. */
static int line_torque(const char *line)
{
    char v[64];
    if (!field(line, "torque", v, sizeof v))
        return -1;
    return !strcmp(v, "off") ? 0 : !strcmp(v, "on") ? 1 : -1;
}

static int fw_open(drive_session *s)
{
    fw_t *f = s->state;
    const drive_opts *o = s->o;
    char err[640];
    f->torque_end = -1;
    long dt_ms = lround(s->dt * 1000.0);
    if (dt_ms < 1 || fabs((double)dt_ms - s->dt * 1000.0) > 1e-9) {
        fprintf(stderr,
                "cilium drive: --via firmware: --rate %g: the firmware's period is whole "
                "ms (1000/HZ must be an integer)\n",
                o->rate_hz);
        return 2;
    }
    f->l.h = bus_host_open(o->port, 1000000, err, sizeof err);
    if (!f->l.h) {
        fprintf(stderr, "cilium drive: --via firmware: host link: %s\n", err);
        return 2;
    }
    cJSON_AddStringToObject(s->port, "port", o->port);
    cJSON_AddStringToObject(s->port, "via", "firmware (host link; the board is the bus master)");
    cJSON_AddNumberToObject(s->port, "rate_hz", o->rate_hz);
    cJSON_AddStringToObject(s->port, "load", "none (the servo is behind the firmware)");
    return 0;
}

/* Configure the firmware (the profile, its clamp, the period, the servo) and start it. */
static int fw_bring_up(drive_session *s)
{
    fw_t *f = s->state;
    const drive_opts *o = s->o;
    const sim_model *m = &s->m;
    double dt = s->dt, T = m->drive.period;
    char why[300], detail[340];
    int sweep = m->drive.kind == PROFILE_SWEEP;
    double pv_rad = 1.25 * (sweep ? m->drive.sweep.speed
                                  : m->drive.amplitude * (2 * 3.14159265358979323846 / T));
    long pv = lround(ceil(pv_rad / XL430_VELOCITY_UNIT_RAD_S));
    long pa =
        lround(ceil(0.25 * (double)pv * XL430_VELOCITY_UNIT_RAD_S / dt / XL430_ACCEL_UNIT_RAD_S2));
    struct {
        const char *k;
        double v;
    } sets[] = { /* the profile: a sine's five keys, or a sweep's (the first five rows) */
                 { sweep ? "from" : "amplitude", sweep ? m->drive.sweep.from : m->drive.amplitude },
                 { sweep ? "to" : "period", sweep ? m->drive.sweep.to : T },
                 { sweep ? "speed" : "centre", sweep ? m->drive.sweep.speed : m->drive.centre },
                 { sweep ? "blend" : "phase", sweep ? m->drive.sweep.blend : m->drive.phase },
                 { sweep ? "half_sweeps" : "ramp", sweep ? 0.0 : m->drive.ramp_periods },
                 { "min", s->lo - 1e-9 },
                 { "max", s->hi + 1e-9 },
                 { "dt_ms", (double)lround(dt * 1000.0) },
                 { "cycles", (double)s->nt },
                 { "id", o->id },
                 { "baud", o->baud },
                 { "profile_velocity", (double)(pv < 1 ? 1 : pv) },
                 { "profile_acceleration", (double)(pa > 32767 ? 32767 : pa) }
    };
    if (link_cmd(&f->l, why, sizeof why, "ping", NULL, 0)) {
        drive_session_stop(s, "no firmware", "ping: %s", why);
        return -1;
    }
    if (link_cmd(&f->l, why, sizeof why, sweep ? "set kind sweep" : "set kind sine", NULL, 0)) {
        drive_session_stop(s, "firmware refused", "%s", why);
        return -1;
    }
    for (size_t i = 0; i < sizeof sets / sizeof sets[0]; i++) {
        /* plain decimals, at most 15 digits (the firmware's parser) */
        double x = sets[i].v;
        int whole = x == floor(x) && fabs(x) < 1e15;
        if (link_cmd(&f->l, why, sizeof why, whole ? "set %s %.0f" : "set %s %.9f", sets[i].k, x)) {
            snprintf(detail, sizeof detail, "set %s: %s", sets[i].k, why);
            drive_session_stop(s, "firmware refused", "%s", detail);
            return -1;
        }
    }
    if (link_cmd(&f->l, why, sizeof why, "start", NULL, 0)) {
        drive_session_stop(s, "firmware refused", "start: %s", why);
        return -1;
    }
    return 0;
}

/* Lines until the next telemetry tick or the firmware's end. */
static drive_tick_kind fw_next(drive_session *s, drive_input *in)
{
    fw_t *f = s->state;
    char line[300];
    for (;;) {
        if (drive_signal_stop() && !f->stop_sent) {
            link_send(&f->l, "stop");
            f->stop_sent = 1;
        }
        if (drive_signal_urgent() && !f->quit_sent) {
            /* a second signal: the firmware's quit switches torque off at once */
            link_send(&f->l, "quit");
            f->quit_sent = 1;
        }
        if (!f->last_line_us)
            f->last_line_us = bus_host_now_us();
        int r = link_line(&f->l, line, sizeof line, 5000);
        if (r < 0) {
            drive_session_stop(s, "port lost", "host link: %s", strerror(errno));
            return DRIVE_TICK_END;
        }
        if (r == 0) {
            /* with a signal pending link_line returns early (to send stop or quit at once), so
             * silence is measured from the last line, not counted in returns: the count (21
             * returns after a quit) ran out within a second on partial lines under load,
             * before the firmware's "OK quit" came */
            if (drive_signal_stop() && bus_host_now_us() - f->last_line_us < 5000000u)
                continue;
            drive_session_stop(s, "firmware silent", "%s", "no line for 5 s");
            return DRIVE_TICK_END;
        }
        f->last_line_us = bus_host_now_us();
        if (!strncmp(line, "T ", 2)) {
            long k, t_ms, now_ms, aurad, goal, pos, vel, load, to, crc, lt;
            if (sscanf(line + 2, "%ld %ld %ld %ld %ld %ld %ld %ld %ld %ld %ld", &k, &t_ms, &now_ms,
                       &aurad, &goal, &pos, &vel, &load, &to, &crc, &lt) != 11)
                continue;
            s->ticks = k + 1;
            s->late = lt;
            s->bus_errors = to + crc;
            double t = (double)t_ms * 1e-3;
            if (k < s->out.next_k || (s->measured && t <= s->out.rows.rows[s->out.rows.n - 1].in.t))
                continue;
            if (k > s->out.next_k) { /* slots the board skipped (it fell behind) */
                s->skipped += k - s->out.next_k;
                drive_out_skip(&s->out, s->out.next_k, k - s->out.next_k);
            }
            in->k = k;
            in->t = t;
            in->t_read = (double)now_ms * 1e-3;
            in->theta_cmd = (double)aurad * 1e-6;
            in->theta_meas = xl430_ticks_to_rad((int32_t)pos);
            in->omega_meas = xl430_vel_to_rad_s((int32_t)vel);
            in->load_nm = xl430_load_to_fraction((int32_t)load) * STALL_NM;
            return DRIVE_TICK_MEASURED;
        }
        if (!strncmp(line, "BRINGUP fail", 12) || !strncmp(line, "BRINGUP refused", 15)) {
            if (++f->bringup_fails >= 3 || line[8] == 'r') {
                drive_session_stop(s, line[8] == 'r' ? "wrong model" : "no servo", "%s", line);
                return DRIVE_TICK_END;
            }
        } else if (f->quit_sent && !strncmp(line, "OK quit", 7)) {
            char detail[320];
            snprintf(detail, sizeof detail, "%s, then a second signal: %.200s",
                     drive_signal_name(drive_signal_stop()), line);
            drive_session_stop(s, "signal", "%s", detail);
            f->torque_end = strstr(line, "torque=off") ? 0 : -1;
            f->done = 1;
            return DRIVE_TICK_END;
        } else if (!strncmp(line, "STOPPED", 7)) {
            char detail[320];
            snprintf(detail, sizeof detail, "%s%s%.280s",
                     drive_signal_stop() ? drive_signal_name(drive_signal_stop()) : "",
                     drive_signal_stop() ? ": " : "", line);
            drive_session_stop(s, drive_signal_stop() ? "signal" : "completed", "%s", detail);
            f->torque_end = line_torque(line);
            f->done = 1;
            return DRIVE_TICK_END;
        } else if (!strncmp(line, "FAULT", 5)) {
            char v[64] = "";
            field(line, "reason", v, sizeof v);
            drive_session_stop(s,
                               !strcmp(v, "alert")     ? "servo error"
                               : !strcmp(v, "timeout") ? "servo not answering"
                                                       : "bus errors",
                               "%s", line);
            f->torque_end = line_torque(line) == 0 ? 0 : -1;
            f->done = 1;
            return DRIVE_TICK_END;
        }
    }
}

/* The firmware's own safe stop: when the host ended the run (a simulator failure, a bring-up
 * that never came up), ask for it and wait up to 5 s for its STOPPED or FAULT line. */
static int fw_safe_stop(drive_session *s)
{
    fw_t *f = s->state;
    char line[300];
    if (f->done)
        return f->torque_end;
    if (!f->stop_sent && link_send(&f->l, "stop") == 0)
        f->stop_sent = 1;
    uint64_t end = bus_host_now_us() + 5000000u;
    while (bus_host_now_us() < end) {
        int r = link_line(&f->l, line, sizeof line, 500);
        if (r < 0)
            break;
        if (r > 0 && (!strncmp(line, "STOPPED", 7) || !strncmp(line, "FAULT", 5)))
            return line_torque(line);
        if (r > 0 && f->quit_sent && !strncmp(line, "OK quit", 7)) /* the quit came late */
            return strstr(line, "torque=off") ? 0 : -1;
    }
    return -1;
}

static void fw_report(drive_session *s, cJSON *stats)
{
    (void)stats;
    cJSON_AddNumberToObject(s->servo, "torque_enable_end", s->torque_end);
}

static void fw_close(drive_session *s)
{
    fw_t *f = s->state;
    bus_host_close(f->l.h);
    f->l.h = NULL;
}

static const drive_source fw_source = {
    .via = " via firmware",
    .torque_seen = "as the firmware read it back",
    .open = fw_open,
    .bring_up = fw_bring_up,
    .next = fw_next,
    .safe_stop = fw_safe_stop,
    .report = fw_report,
    .close = fw_close,
};

int drive_run_firmware(const drive_opts *o, const char *scene_name, const cJSON *tree,
                       drive_result *res)
{
    return drive_session_run(o, scene_name, tree, &fw_source, sizeof(fw_t), res);
}
