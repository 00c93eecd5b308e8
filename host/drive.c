/* drive.c: `cilium drive`'s run (see drive.h): bring-up, the tick loop, the safe stop and the
 * summary. */
#include "drive.h"

#include "bus.h"
#include "drive_port.h"
#include "drive_signal.h"
#include "dxl.h"
#include "scene.h"
#include "xl430.h"

#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#define DEG        (180.0 / 3.14159265358979323846)
#define MAX_ERRORS 64  /* error records kept for the summary */
#define STALL_NM   1.5 /* XL430-W250 stall torque at 12 V: Present Load 1000 = this */
/* Reply timeout margin on real-time ports: a reply that comes later than the line needs plus
 * this is taken as lost; a loaded host can deschedule the in-process mock's thread for several
 * ms, and a spurious timeout leaves a stale reply in the next transaction */
#define RT_MARGIN_US 10000u

void drive_opts_default(drive_opts *o)
{
    memset(o, 0, sizeof *o);
    o->out_dir = "out";
    o->id = 1;
    o->baud = 1000000;
    o->rate_hz = 100.0;
    o->progress = -1;
    o->report = 1;
    o->error_budget = 5;
    /* the servo stops 500 ms after the host's last packet (shorter windows trip on a loaded
     * host's scheduling stalls; a trip is recovered and counted) */
    o->watchdog_ms = 500;
    o->servo_profile = "velocity";
}

/* Wall clock for the simulator's share (real compute time also on a virtual port). */
static double wall_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

typedef struct {
    long tick;
    double t;
    const char *op;
    bus_error err;
    uint8_t status;
} err_rec;

/* The run's state. */
typedef struct {
    const drive_opts *o;
    drive_port *port;
    bus bus;
    uint8_t work[BUS_WORK_SIZE];
    const char *stopped_by;
    char stop_text[256];
    err_rec errs[MAX_ERRORS];
    size_t nerr;
    long bus_errors;
    long watchdog_trips;
    int hw_error; /* Hardware Error Status read after an alert, -1 none */
    cJSON *warn;
    cJSON *servo;   /* bring-up facts for the summary */
    int urgent_off; /* a second signal switched torque off at once */
} run_t;

static void record_error_st(run_t *r, long tick, double t, const char *op, bus_error e,
                            uint8_t status)
{
    r->bus_errors++;
    if (r->nerr < MAX_ERRORS) {
        err_rec *q = &r->errs[r->nerr++];
        q->tick = tick;
        q->t = t;
        q->op = op;
        q->err = e;
        q->status = status;
    }
}

static void record_error(run_t *r, long tick, double t, const char *op, bus_error e)
{
    record_error_st(r, tick, t, op, e, r->bus.last.status);
}

static void set_stop(run_t *r, const char *by, const char *fmt, const char *detail)
{
    if (r->stopped_by)
        return;
    r->stopped_by = by;
    snprintf(r->stop_text, sizeof r->stop_text, fmt, detail);
}

/* One bring-up step: a write, with its name in the error. */
static int step_write(run_t *r, const char *what, uint16_t addr, unsigned size, uint32_t v)
{
    bus_error e = size == 1   ? bus_write8(&r->bus, r->o->id, addr, (uint8_t)v)
                  : size == 2 ? bus_write16(&r->bus, r->o->id, addr, (uint16_t)v)
                              : bus_write32(&r->bus, r->o->id, addr, v);
    if (e == BUS_OK || e == BUS_ERR_ALERT)
        return e == BUS_OK ? 0 : 1;
    fprintf(stderr, "cilium drive: bring-up: %s (write %u to address %u): %s (status 0x%02x)\n",
            what, (unsigned)v, (unsigned)addr, bus_error_name(e), r->bus.last.status);
    record_error(r, -1, 0, what, e);
    return -1;
}

static int step_read(run_t *r, const char *what, uint16_t addr, unsigned size, uint32_t *v)
{
    bus_error e;
    if (size == 1) {
        uint8_t x = 0;
        e = bus_read8(&r->bus, r->o->id, addr, &x);
        *v = x;
    } else if (size == 2) {
        uint16_t x = 0;
        e = bus_read16(&r->bus, r->o->id, addr, &x);
        *v = x;
    } else {
        e = bus_read32(&r->bus, r->o->id, addr, v);
    }
    if (e == BUS_OK || e == BUS_ERR_ALERT)
        return e == BUS_OK ? 0 : 1;
    fprintf(stderr, "cilium drive: bring-up: %s (read address %u): %s\n", what, (unsigned)addr,
            bus_error_name(e));
    record_error(r, -1, 0, what, e);
    return -1;
}

/* Name the bits of Hardware Error Status(70). */
static void hw_bits(int v, char *out, size_t len)
{
    static const struct {
        int bit;
        const char *name;
    } b[] = { { XL430_HW_INPUT_VOLTAGE, "input voltage" },
              { XL430_HW_OVERHEATING, "overheating" },
              { XL430_HW_ENCODER, "motor encoder" },
              { XL430_HW_ELECTRICAL, "electrical shock" },
              { XL430_HW_OVERLOAD, "overload" } };
    size_t k = (size_t)snprintf(out, len, "0x%02x", v & 0xFF);
    for (size_t i = 0; i < sizeof b / sizeof b[0] && k < len; i++)
        if (v & b[i].bit)
            k += (size_t)snprintf(out + k, len - k, " %s", b[i].name);
}

/* Peak speed of the commanded profile (rad/s), a bound through the ramp. */
static double peak_speed(const sim_drive *dr)
{
    double w = 2.0 * 3.14159265358979323846 / dr->period;
    double ramp = dr->ramp_periods > 0 ? 1.875 / (dr->ramp_periods * dr->period) : 0.0;
    return dr->amplitude * (w + ramp);
}

/* The careful bring-up: ping and model, torque off, mode 3, drive mode, return delay, limits,
 * watchdog, profile, torque on. Returns 0 or -1 (stopped_by set). */
static int bring_up(run_t *r, const sim_model *m, int32_t lim_lo, int32_t lim_hi, double dt)
{
    const drive_opts *o = r->o;
    bus_ping_info info;
    bus_error e = bus_ping(&r->bus, o->id, &info);
    if (e != BUS_OK && e != BUS_ERR_ALERT) {
        fprintf(stderr, "cilium drive: bring-up: ping ID %u: %s\n", (unsigned)o->id,
                bus_error_name(e));
        record_error(r, -1, 0, "ping", e);
        set_stop(r, e == BUS_ERR_TRANSPORT ? "port lost" : "no servo", "ping: %s",
                 bus_error_name(e));
        return -1;
    }
    cJSON_AddNumberToObject(r->servo, "model", info.model);
    cJSON_AddNumberToObject(r->servo, "firmware", info.firmware);
    if (info.model != XL430_MODEL_NUMBER) {
        fprintf(stderr, "cilium drive: bring-up: ID %u is model %u, not an XL430-W250 (%u)\n",
                (unsigned)o->id, (unsigned)info.model, (unsigned)XL430_MODEL_NUMBER);
        set_stop(r, "wrong model", "model %s", "not 1060");
        return -1;
    }
    uint32_t v;
    if (step_write(r, "torque off", XL430_ADDR_TORQUE_ENABLE, 1, 0) < 0)
        goto fail;
    if (step_read(r, "hardware error status", XL430_ADDR_HARDWARE_ERROR_STATUS, 1, &v) < 0)
        goto fail;
    if (v) {
        char bits[128];
        hw_bits((int)v, bits, sizeof bits);
        fprintf(stderr, "cilium drive: bring-up: servo reports hardware error %s (reboot it)\n",
                bits);
        r->hw_error = (int)v;
        set_stop(r, "servo error", "hardware error %s at bring-up", bits);
        return -1;
    }
    if (step_read(r, "operating mode", XL430_ADDR_OPERATING_MODE, 1, &v) < 0)
        goto fail;
    if (v != XL430_MODE_POSITION &&
        step_write(r, "operating mode 3", XL430_ADDR_OPERATING_MODE, 1, XL430_MODE_POSITION) < 0)
        goto fail;
    if (step_read(r, "drive mode", XL430_ADDR_DRIVE_MODE, 1, &v) < 0)
        goto fail;
    /* not reversed (the sign convention), velocity-based profile */
    if ((v & (XL430_DRIVE_REVERSE | XL430_DRIVE_TIME_BASED)) &&
        step_write(r, "drive mode", XL430_ADDR_DRIVE_MODE, 1,
                   v & ~(uint32_t)(XL430_DRIVE_REVERSE | XL430_DRIVE_TIME_BASED)) < 0)
        goto fail;
    uint32_t hom;
    if (step_read(r, "homing offset", XL430_ADDR_HOMING_OFFSET, 4, &hom) < 0)
        goto fail;
    if (hom)
        cJSON_AddItemToArray(r->warn,
                             cJSON_CreateString("Homing Offset is not 0: angles include it"));
    /* Return Delay Time 0: the reply follows at once (DynamixelSDK #302) */
    if (step_write(r, "return delay 0", XL430_ADDR_RETURN_DELAY_TIME, 1, 0) < 0)
        goto fail;
    r->bus.config.return_delay_us = 0;
    if (step_write(r, "max position limit", XL430_ADDR_MAX_POSITION_LIMIT, 4, (uint32_t)lim_hi) <
            0 ||
        step_write(r, "min position limit", XL430_ADDR_MIN_POSITION_LIMIT, 4, (uint32_t)lim_lo) < 0)
        goto fail;
    cJSON_AddNumberToObject(r->servo, "min_position_limit", lim_lo);
    cJSON_AddNumberToObject(r->servo, "max_position_limit", lim_hi);
    uint32_t vlim;
    if (step_read(r, "velocity limit", XL430_ADDR_VELOCITY_LIMIT, 4, &vlim) < 0)
        goto fail;
    /* Profile suited to the tick: a velocity-based profile that never limits the command
     * (1.25 x its peak speed) with a = V / (4 dt). The planner brakes to a stop at each goal;
     * with this acceleration its stopping distance at the peak speed w, w^2 / (2a) = 1.6 w dt,
     * exceeds a tick's motion, so at speed the trajectory runs on from goal to goal instead of
     * stopping and starting every tick. That matters to the lockstep: the filament answers the
     * base's rate at once (no inertia), and a stop-and-go shaft sampled once a tick feeds it a
     * rate that is not the tick's mean. On the ideal-plant mock (rig scene) a = V / dt gives
     * 2.7 mm RMS between the measured- and commanded-base tip paths, V / (4 dt) 0.36 mm; on the
     * PID mock it costs 0.4 deg of RMS tracking and quarters the Present Load ripple. "step":
     * no profile (Profile Velocity 0), the trajectory jumps to each goal. */
    uint32_t pv = 0, pa = 0;
    if (strcmp(o->servo_profile, "step") != 0) {
        double vpk = 1.25 * peak_speed(&m->drive);
        pv = (uint32_t)ceil(vpk / XL430_VELOCITY_UNIT_RAD_S);
        if (pv < 1)
            pv = 1;
        if (pv > vlim) {
            char w[200];
            snprintf(w, sizeof w,
                     "profile: the command's peak speed %.3f rad/s (x1.25) exceeds the servo's "
                     "Velocity Limit %u units: the servo will lag",
                     peak_speed(&m->drive), (unsigned)vlim);
            cJSON_AddItemToArray(r->warn, cJSON_CreateString(w));
            pv = vlim;
        }
        double a = 0.25 * pv * XL430_VELOCITY_UNIT_RAD_S / dt;
        pa = (uint32_t)ceil(a / XL430_ACCEL_UNIT_RAD_S2);
        if (pa > 32767)
            pa = 32767;
    }
    if (step_write(r, "profile acceleration", XL430_ADDR_PROFILE_ACCELERATION, 4, pa) < 0 ||
        step_write(r, "profile velocity", XL430_ADDR_PROFILE_VELOCITY, 4, pv) < 0)
        goto fail;
    cJSON_AddNumberToObject(r->servo, "profile_velocity", pv);
    cJSON_AddNumberToObject(r->servo, "profile_acceleration", pa);
    /* Bus watchdog: if the host dies mid-run the servo stops within o->watchdog_ms (0: off;
     * a trip left by an earlier run is cleared at the first refused goal, as any trip) */
    if (step_write(r, "bus watchdog", XL430_ADDR_BUS_WATCHDOG, 1, o->watchdog_ms / 20u) < 0)
        goto fail;
    cJSON_AddNumberToObject(r->servo, "bus_watchdog_ms", o->watchdog_ms);
    if (step_write(r, "torque on", XL430_ADDR_TORQUE_ENABLE, 1, 1) < 0)
        goto fail;
    return 0;
fail:
    set_stop(r, r->bus.last.error == BUS_ERR_TRANSPORT ? "port lost" : "bring-up failed", "%s",
             bus_error_name(r->bus.last.error));
    return -1;
}

/* Move to goal and wait (ticking at dt) until within 2 ticks or timeout_s; a signal ends the
 * wait (any signal, or with urgent_only only a second one: the move of the safe stop). */
static void move_and_wait(run_t *r, int32_t goal, double dt, double timeout_s, int urgent_only)
{
    bus_write32(&r->bus, r->o->id, XL430_ADDR_GOAL_POSITION, (uint32_t)goal);
    uint64_t t = drive_port_now_us(r->port);
    uint64_t end = t + (uint64_t)(timeout_s * 1e6);
    while (t < end && !(urgent_only ? drive_signal_urgent() : drive_signal_stop())) {
        uint32_t pos;
        if (bus_read32(&r->bus, r->o->id, XL430_ADDR_PRESENT_POSITION, &pos) == BUS_OK &&
            labs((long)(int32_t)pos - (long)goal) <= 2)
            return;
        t += (uint64_t)(dt * 1e6);
        drive_port_sleep_until(r->port, t);
    }
}

/* Torque off (three tries), then Torque Enable read back: 0/1, or -1 no answer. */
static int torque_off(run_t *r)
{
    for (int k = 0; k < 3; k++) {
        bus_error e = bus_write8(&r->bus, r->o->id, XL430_ADDR_TORQUE_ENABLE, 0);
        if (e == BUS_OK || e == BUS_ERR_ALERT)
            break;
    }
    uint8_t te = 0;
    bus_error e = bus_read8(&r->bus, r->o->id, XL430_ADDR_TORQUE_ENABLE, &te);
    return e == BUS_OK || e == BUS_ERR_ALERT ? te : -1;
}

/* The safe stop: torque off (or hold the centre), read back Torque Enable. A second signal
 * (urgent) cuts the hold short: torque off at once. */
static int safe_stop(run_t *r, int32_t centre, double dt)
{
    const drive_opts *o = r->o;
    int port_lost = r->stopped_by && !strcmp(r->stopped_by, "port lost");
    if (port_lost)
        return -1;
    if (o->hold_centre && !(r->stopped_by && !strcmp(r->stopped_by, "servo error")) &&
        !drive_signal_urgent()) {
        move_and_wait(r, centre, dt, 3.0, 1);
        if (!drive_signal_urgent()) {
            bus_write8(&r->bus, o->id, XL430_ADDR_BUS_WATCHDOG, 0); /* keep holding after we go */
            uint8_t te = 0;
            bus_error e = bus_read8(&r->bus, o->id, XL430_ADDR_TORQUE_ENABLE, &te);
            return e == BUS_OK || e == BUS_ERR_ALERT ? te : -1;
        }
        r->urgent_off = 1;
    }
    return torque_off(r);
}

static void progress(run_t *r, int tty, long k, long nt, double t, double cmd, double meas,
                     long late, int final)
{
    if (tty)
        fprintf(stderr,
                "\rcilium drive: tick %ld/%ld t=%.2fs cmd=%+7.2f meas=%+7.2f deg late=%ld "
                "errors=%ld%s",
                k, nt, t, cmd * DEG, meas * DEG, late, r->bus_errors, final ? "\n" : "");
    else
        fprintf(stderr,
                "cilium drive: tick %ld/%ld t=%.2fs cmd=%+.2f meas=%+.2f deg late=%ld errors=%ld\n",
                k, nt, t, cmd * DEG, meas * DEG, late, r->bus_errors);
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static void add_bus_stats(cJSON *js, const bus_stats *s)
{
    cJSON_AddNumberToObject(js, "transactions", s->transactions);
    cJSON_AddNumberToObject(js, "attempts", s->attempts);
    cJSON_AddNumberToObject(js, "retries", s->retries);
    cJSON_AddNumberToObject(js, "timeouts", s->timeouts);
    cJSON_AddNumberToObject(js, "crc_errors", s->crc_errors);
    cJSON_AddNumberToObject(js, "wrong_ids", s->wrong_ids);
    cJSON_AddNumberToObject(js, "truncated", s->truncated);
    cJSON_AddNumberToObject(js, "echoes", s->echoes);
    cJSON_AddNumberToObject(js, "garbage_bytes", s->garbage_bytes);
    cJSON_AddNumberToObject(js, "status_errors", s->status_errors);
    cJSON_AddNumberToObject(js, "transport_errors", s->transport_errors);
}

int drive_run(const drive_opts *o, const char *scene_name, const cJSON *tree, drive_result *res)
{
    char err[640];
    sim_model m;
    scene_info info;
    drive_stdio_guard();
    if (scene_validate(scene_name, tree, &info, err, sizeof err)) {
        fprintf(stderr, "cilium drive: %s\n", err);
        return 2;
    }
    if (info.model != SCENE_MODEL_LINKS) {
        fprintf(stderr, "cilium drive: %s: model beam: cilium drive needs a links scene\n",
                scene_name);
        return 2;
    }
    if (!(o->rate_hz >= 1.0 && o->rate_hz <= 2000.0)) {
        fprintf(stderr, "cilium drive: --rate %g: want 1..2000 Hz\n", o->rate_hz);
        return 2;
    }
    if (scene_build(tree, &m, &info)) {
        fprintf(stderr, "cilium drive: out of memory\n");
        return 1;
    }
    run_t r;
    memset(&r, 0, sizeof r);
    r.o = o;
    r.hw_error = -1;
    double dt = 1.0 / o->rate_hz;
    double T = m.drive.period;
    double periods = o->periods > 0 ? o->periods : m.periods;
    long nt = (long)floor(periods * T / dt + 1e-9) + 1;
    /* the clamp: the profile's own envelope, centre +- amplitude (a scene has no separate
     * base-angle limit), within the XL430's single turn; limits rounded outward to ticks */
    double lo = m.drive.centre - m.drive.amplitude, hi = m.drive.centre + m.drive.amplitude;
    int32_t lim_lo = (int32_t)floor(lo / XL430_RAD_PER_TICK + XL430_POSITION_CENTRE - 1e-9);
    int32_t lim_hi = (int32_t)ceil(hi / XL430_RAD_PER_TICK + XL430_POSITION_CENTRE + 1e-9);
    if (lim_lo < 0 || lim_hi > 4095) {
        fprintf(stderr,
                "cilium drive: %s: the profile spans %.1f..%.1f deg, beyond the servo's turn "
                "(-180..180 deg about the centre)\n",
                scene_name, lo * DEG, hi * DEG);
        sim_model_free(&m);
        return 2;
    }
    int32_t centre_ticks = xl430_rad_to_ticks(fmin(fmax(m.drive.centre, lo), hi));

    r.port = drive_port_open(o, err, sizeof err);
    if (!r.port) {
        fprintf(stderr, "cilium drive: %s\n", err);
        sim_model_free(&m);
        return 2;
    }
    drive_out out;
    if (drive_out_open(&out, &m, o->out_dir, tree, o->rate_hz, err, sizeof err)) {
        fprintf(stderr, "cilium drive: %s\n", err);
        drive_port_close(r.port);
        sim_model_free(&m);
        return 1;
    }
    drive_lockstep ls;
    if (drive_lockstep_init(&ls, &m)) {
        fprintf(stderr, "cilium drive: simulator: out of memory\n");
        drive_out_free(&out);
        drive_port_close(r.port);
        sim_model_free(&m);
        return 1;
    }
    bus_config bc = bus_config_default();
    drive_port_bus_config(r.port, &bc);
    bc.baud = o->baud;
    if (drive_port_kind_of(r.port) != DRIVE_PORT_VIRTUAL && bc.margin_us < RT_MARGIN_US)
        bc.margin_us = RT_MARGIN_US;
    bus_init(&r.bus, drive_port_transport(r.port), r.work, sizeof r.work, &bc);

    cJSON *sum = cJSON_CreateObject();
    cJSON_AddItemToObject(sum, "scene", cJSON_Duplicate(tree, 1));
    r.warn = cJSON_AddArrayToObject(sum, "warnings");
    cJSON *po = cJSON_AddObjectToObject(sum, "port");
    cJSON_AddStringToObject(po, "port", o->port);
    cJSON_AddStringToObject(po, "transport", drive_port_describe(r.port));
    cJSON_AddNumberToObject(po, "id", o->id);
    cJSON_AddNumberToObject(po, "baud", o->baud);
    cJSON_AddNumberToObject(po, "rate_hz", o->rate_hz);
    cJSON_AddStringToObject(po, "servo_profile", o->servo_profile);
    cJSON_AddBoolToObject(po, "hold_centre", o->hold_centre);
    int is_mock = drive_port_kind_of(r.port) != DRIVE_PORT_PATH;
    cJSON_AddStringToObject(po, "load",
                            !is_mock     ? "none (external servo: the host cannot load it)"
                            : o->no_load ? "none (--no-load)"
                                         : "the measured-base simulator's actuator torque, "
                                           "-M_act on the mock's output shaft (N m)");
    r.servo = cJSON_AddObjectToObject(sum, "servo");

    drive_signals sigs;
    drive_signals_install(&sigs);
    int tty = o->progress < 0 ? isatty(2) : o->progress;
    int show = o->progress != 0;

    long k = 0, late = 0, measured = 0, consecutive = 0, skipped = 0;
    size_t nw = 0;                                      /* ticks executed (entries of work) */
    double *work = malloc((size_t)nt * sizeof(double)); /* each tick's time from its deadline
                                                         * to the end of its work, us */
    double sim_wall = 0, w_start = wall_s();
    double last_cmd = 0, last_meas = 0;
    uint64_t t0 = 0;
    int torque_end = -1;
    if (bring_up(&r, &m, lim_lo, lim_hi, dt) == 0) {
        /* start where the profile starts */
        double th0, dth0;
        sim_drive_eval(&m.drive, 0.0, &th0, &dth0);
        move_and_wait(&r, xl430_rad_to_ticks(fmin(fmax(th0, lo), hi)), dt, 3.0, 0);
        t0 = drive_port_now_us(r.port) + (uint64_t)(dt * 1e6);
        double last_progress = -1.0;
        for (k = 0; k < nt; k++) {
            uint64_t deadline = t0 + (uint64_t)llround((double)k * dt * 1e6);
            while (!drive_signal_stop() && drive_port_now_us(r.port) < deadline)
                drive_port_sleep_until(r.port, deadline);
            if (drive_signal_stop()) {
                set_stop(&r, "signal", "%s", drive_signal_name(drive_signal_stop()));
                break;
            }
            /* more than a tick behind (the host stalled): skip to the current slot, as the
             * firmware does, so that goals follow real time instead of racing to catch up */
            uint64_t dt_us = (uint64_t)llround(dt * 1e6), nowu = drive_port_now_us(r.port);
            if (nowu > deadline + dt_us) {
                long kk = (long)floor((double)(nowu - t0) / (dt * 1e6));
                if (kk > nt - 1)
                    kk = nt - 1;
                if (kk > k) {
                    skipped += kk - k;
                    late += kk - k;
                    drive_out_skip(&out, k, kk - k);
                    k = kk;
                    deadline = t0 + (uint64_t)llround((double)k * dt * 1e6);
                }
            }
            if (o->stall_tick > 0 && k == o->stall_tick &&
                drive_port_kind_of(r.port) == DRIVE_PORT_VIRTUAL)
                drive_port_sleep_until(r.port, drive_port_now_us(r.port) +
                                                   (uint64_t)(o->stall_ms * 1000.0));
            double tk = (double)k * dt;
            double th, dth;
            sim_drive_eval(&m.drive, tk, &th, &dth);
            th = fmin(fmax(th, lo), hi);
            int32_t goal = xl430_rad_to_ticks(th);
            goal = goal < lim_lo ? lim_lo : goal > lim_hi ? lim_hi : goal;
            bus_error e1 = bus_write32(&r.bus, o->id, XL430_ADDR_GOAL_POSITION, (uint32_t)goal);
            uint8_t st1 = r.bus.last.status;
            if (e1 == BUS_ERR_STATUS && (st1 & BUS_STATUS_ERROR_MASK) == XL430_ERR_DATA_RANGE) {
                /* a goal refused as out of range: the bus watchdog tripped (the host stalled
                 * longer than its window); clear and re-arm it, and go on */
                uint8_t wd = 0;
                if (o->watchdog_ms &&
                    bus_read8(&r.bus, o->id, XL430_ADDR_BUS_WATCHDOG, &wd) == BUS_OK &&
                    wd == XL430_BUS_WATCHDOG_TRIPPED) {
                    r.watchdog_trips++;
                    record_error_st(&r, k, tk, "bus watchdog tripped", e1, st1);
                    bus_write8(&r.bus, o->id, XL430_ADDR_BUS_WATCHDOG, 0);
                    bus_write8(&r.bus, o->id, XL430_ADDR_BUS_WATCHDOG,
                               (uint8_t)(o->watchdog_ms / 20u));
                    e1 = bus_write32(&r.bus, o->id, XL430_ADDR_GOAL_POSITION, (uint32_t)goal);
                    st1 = r.bus.last.status;
                }
            }
            uint64_t tr0 = drive_port_now_us(r.port);
            uint8_t span[10];
            bus_error e2 = bus_read(&r.bus, o->id, XL430_ADDR_PRESENT_LOAD, span, sizeof span);
            uint64_t tr1 = drive_port_now_us(r.port);
            int failed = 0;
            bus_error es[2] = { e1, e2 };
            const char *ops[2] = { "write goal", "read present" };
            for (int q = 0; q < 2; q++) {
                bus_error e = es[q];
                if (e == BUS_OK)
                    continue;
                uint8_t st = q == 0 ? st1 : r.bus.last.status;
                if (e == BUS_ERR_ALERT || (e == BUS_ERR_STATUS && (st & BUS_STATUS_ALERT))) {
                    uint8_t hw = 0;
                    record_error_st(&r, k, tk, ops[q], e, st);
                    bus_read8(&r.bus, o->id, XL430_ADDR_HARDWARE_ERROR_STATUS, &hw);
                    r.hw_error = hw;
                    char bits[128];
                    hw_bits(hw, bits, sizeof bits);
                    set_stop(&r, "servo error", "hardware error %s (alert bit)", bits);
                    failed = 1;
                } else {
                    record_error_st(&r, k, tk, ops[q], e, st);
                    failed = q == 1 || failed;
                    if (e == BUS_ERR_TRANSPORT) {
                        char why[64];
                        snprintf(why, sizeof why, "%s (%s)", ops[q],
                                 strerror(-r.bus.last.transport_code));
                        set_stop(&r, "port lost", "%s", why);
                    }
                }
            }
            if (r.stopped_by)
                break;
            /* a tick fails when either transaction does; the budget counts ticks in a row */
            int bad1 = e1 != BUS_OK && e1 != BUS_ERR_ALERT,
                bad2 = e2 != BUS_OK && e2 != BUS_ERR_ALERT;
            if (bad1 || bad2) {
                if (++consecutive >= o->error_budget) {
                    char why[128];
                    snprintf(why, sizeof why, "%ld consecutive failed ticks (last: %s %s)",
                             consecutive, bad2 ? "read" : "goal write",
                             bus_error_name(bad2 ? e2 : e1));
                    set_stop(&r, bad2 ? "servo not answering" : "goal refused", "%s", why);
                    break;
                }
            } else {
                consecutive = 0;
            }
            if (!bad2 && !failed) {
                int16_t load = dxl_get_s16(span);
                int32_t vel = dxl_get_s32(span + 2);
                int32_t pos = dxl_get_s32(span + 6);
                drive_input in;
                in.k = k;
                in.t = tk;
                in.t_read = ((double)(tr0 + tr1) * 0.5 - (double)t0) * 1e-6;
                in.theta_cmd = th;
                in.theta_meas = xl430_ticks_to_rad(pos);
                in.omega_meas = xl430_vel_to_rad_s(vel);
                in.load_nm = xl430_load_to_fraction(load) * STALL_NM;
                drive_pred pr;
                const char *serr = NULL;
                double ws = wall_s();
                sim_status sst = drive_lockstep_step(&ls, &in, &pr, &serr);
                sim_wall += wall_s() - ws;
                if (sst != SIM_OK) {
                    set_stop(&r, "simulator failed", "%s", serr ? serr : "");
                    break;
                }
                if (drive_out_tick(&out, &ls, &in, &pr)) {
                    set_stop(&r, "output failed", "cannot write %s", o->out_dir);
                    break;
                }
                if (is_mock && !o->no_load)
                    drive_port_set_load(r.port, -pr.torque_meas);
                measured++;
                last_cmd = th;
                last_meas = in.theta_meas;
            } else {
                drive_out_miss(&out, k);
            }
            /* late: the tick's work ran past the next deadline */
            uint64_t next_deadline = t0 + (uint64_t)llround((double)(k + 1) * dt * 1e6);
            uint64_t done = drive_port_now_us(r.port);
            if (done > next_deadline)
                late++;
            if (work && nw < (size_t)nt)
                work[nw++] = done > deadline ? (double)(done - deadline) : 0.0;
            double wnow = wall_s() - w_start;
            if (show && (wnow - last_progress >= (tty ? 0.25 : 2.0) || k + 1 == nt)) {
                progress(&r, tty, k + 1, nt, tk, last_cmd, last_meas, late, 0);
                last_progress = wnow;
            }
        }
        if (!r.stopped_by)
            set_stop(&r, "completed", "%s", "all ticks");
        if (show && tty)
            fputc('\n', stderr);
        torque_end = safe_stop(&r, centre_ticks, dt);
    }
    double run_wall = wall_s() - w_start;
    drive_out_close(&out, r.stopped_by);

    /* summary */
    cJSON_AddStringToObject(sum, "stopped_by", r.stopped_by);
    cJSON_AddStringToObject(sum, "stop_detail", r.stop_text);
    cJSON *met = cJSON_AddObjectToObject(sum, "metrics");
    drive_metrics(&out.rows, &m, met, r.warn);
    cJSON *stats = cJSON_AddObjectToObject(sum, "stats");
    cJSON_AddNumberToObject(stats, "ticks", (double)k);
    cJSON_AddNumberToObject(stats, "ticks_planned", (double)nt);
    cJSON_AddNumberToObject(stats, "measured", (double)measured);
    cJSON_AddNumberToObject(stats, "late_ticks", (double)late);
    cJSON_AddNumberToObject(stats, "skipped_ticks", (double)skipped);
    cJSON_AddNumberToObject(stats, "bus_errors", (double)r.bus_errors);
    cJSON_AddNumberToObject(stats, "watchdog_trips", (double)r.watchdog_trips);
    cJSON_AddNumberToObject(stats, "wall_s", run_wall);
    cJSON_AddNumberToObject(stats, "sim_wall_s", sim_wall);
    double share = k > 0 ? sim_wall / ((double)k * dt) : 0.0;
    cJSON_AddNumberToObject(stats, "sim_share_of_tick", share);
    double pct[3] = { 0, 0, 0 };
    if (work && nw > 0) {
        qsort(work, nw, sizeof(double), cmp_double);
        pct[0] = work[(size_t)(0.5 * (double)(nw - 1))];
        pct[1] = work[(size_t)(0.99 * (double)(nw - 1))];
        pct[2] = work[nw - 1];
        cJSON *tw = cJSON_AddObjectToObject(stats, "tick_work_us");
        cJSON_AddNumberToObject(tw, "p50", pct[0]);
        cJSON_AddNumberToObject(tw, "p99", pct[1]);
        cJSON_AddNumberToObject(tw, "max", pct[2]);
    }
    free(work);
    cJSON_AddItemToObject(stats, "bus", cJSON_CreateObject());
    add_bus_stats(cJSON_GetObjectItem(stats, "bus"), &r.bus.stats);
    cJSON *errs = cJSON_AddArrayToObject(stats, "errors");
    for (size_t i = 0; i < r.nerr; i++) {
        cJSON *e = cJSON_CreateObject();
        cJSON_AddNumberToObject(e, "tick", (double)r.errs[i].tick);
        cJSON_AddNumberToObject(e, "t", r.errs[i].t);
        cJSON_AddStringToObject(e, "op", r.errs[i].op);
        cJSON_AddStringToObject(e, "error", bus_error_name(r.errs[i].err));
        cJSON_AddNumberToObject(e, "status", r.errs[i].status);
        cJSON_AddItemToArray(errs, e);
    }
    servo_stats ms;
    if (drive_port_mock_stats(r.port, &ms)) {
        cJSON *mj = cJSON_AddObjectToObject(stats, "mock");
        cJSON_AddNumberToObject(mj, "packets", ms.packets);
        cJSON_AddNumberToObject(mj, "rejects", ms.rejects);
        cJSON_AddNumberToObject(mj, "replies", ms.replies);
        cJSON_AddNumberToObject(mj, "dropped", ms.dropped);
    }
    sim_stats ss;
    if (ls.meas) {
        sim_get_stats(ls.meas, &ss);
        cJSON *sj = cJSON_AddObjectToObject(stats, "sim_measured");
        cJSON_AddNumberToObject(sj, "steps", (double)ss.steps);
        cJSON_AddNumberToObject(sj, "rhs_evals", (double)ss.rhs_evals);
        cJSON_AddNumberToObject(sj, "events", (double)ss.events);
    }
    int model_torque = drive_port_model_torque(r.port);
    cJSON_AddNumberToObject(r.servo, "torque_enable_end", torque_end);
    if (model_torque >= 0) {
        cJSON_AddNumberToObject(r.servo, "model_torque_enable_end", model_torque);
        cJSON_AddNumberToObject(r.servo, "model_hardware_error_end",
                                drive_port_model_hw_error(r.port));
    }
    if (model_torque >= 0 && drive_port_kind_of(r.port) == DRIVE_PORT_VIRTUAL && torque_end != 0) {
        /* Virtual clock only (a test's view): when the host could not switch torque off, let
         * the watchdog window and 100 ms pass and show what the servo's bus watchdog did. */
        uint64_t wait_ms = o->watchdog_ms + 100u;
        drive_port_sleep_until(r.port, drive_port_now_us(r.port) + wait_ms * 1000u);
        cJSON_AddNumberToObject(r.servo, "model_wait_ms", (double)wait_ms);
        cJSON_AddNumberToObject(r.servo, "model_bus_watchdog_after_wait",
                                drive_port_model_value(r.port, XL430_ADDR_BUS_WATCHDOG));
    }
    if (r.hw_error >= 0)
        cJSON_AddNumberToObject(r.servo, "hardware_error", r.hw_error);
    if (measured >= 2) {
        char perr[320];
        if (drive_out_plots(&out, perr, sizeof perr)) {
            cJSON_AddItemToArray(r.warn, cJSON_CreateString(perr));
        }
    }
    /* a second signal while the servo was left holding: torque off now */
    if (torque_end == 1 && drive_signal_urgent()) {
        torque_end = torque_off(&r);
        r.urgent_off = 1;
        cJSON_ReplaceItemInObject(r.servo, "torque_enable_end", cJSON_CreateNumber(torque_end));
        if (model_torque >= 0) {
            model_torque = drive_port_model_torque(r.port);
            cJSON_ReplaceItemInObject(r.servo, "model_torque_enable_end",
                                      cJSON_CreateNumber(model_torque));
        }
    }
    if (r.urgent_off)
        cJSON_AddBoolToObject(r.servo, "torque_off_at_second_signal", 1);
    char path[4096];
    snprintf(path, sizeof path, "%s/summary.json", o->out_dir);
    char *txt = cJSON_Print(sum);
    FILE *f = txt ? fopen(path, "w") : NULL;
    int wrote = f && fputs(txt, f) >= 0;
    if (f && fclose(f))
        wrote = 0;
    if (!wrote)
        fprintf(stderr, "cilium drive: %s: cannot write\n", path);
    cJSON_free(txt);

    /* where the report is and the key numbers */
    if (o->report) {
        const cJSON *g;
        printf("cilium drive: %s: %s after %ld ticks (%ld measured, %ld late, %ld bus errors)\n",
               o->out_dir, r.stopped_by, k, measured, late, r.bus_errors);
        printf("  report %s/summary.json, ticks %s/drive.csv, log %s/drive.log, plots "
               "%s/angle.png %s/beat.png\n",
               o->out_dir, o->out_dir, o->out_dir, o->out_dir, o->out_dir);
        static const char *keys[] = { "tracking_rms_deg", "tracking_max_deg", "phase_lag_deg",
                                      "amplitude_ratio", "tip_path_difference" };
        printf(" ");
        for (size_t i = 0; i < sizeof keys / sizeof keys[0]; i++)
            if ((g = cJSON_GetObjectItem(met, keys[i])) && cJSON_IsNumber(g))
                printf(" %s %.4g", keys[i], g->valuedouble);
        printf("\n  simulator share of a tick %.2f %%\n", 100.0 * share);
        fflush(stdout);
    }
    int rc = !strcmp(r.stopped_by ? r.stopped_by : "", "completed") && wrote ? 0 : 1;
    if (strcmp(r.stopped_by ? r.stopped_by : "", "completed"))
        fprintf(stderr, "cilium drive: stopped by %s: %s; torque %s\n", r.stopped_by, r.stop_text,
                torque_end == 0   ? "off (read back)"
                : torque_end == 1 ? (o->hold_centre ? "on, holding the centre" : "ON (read back)")
                                  : "unknown (no answer)");
    if (res) {
        res->stopped_by = r.stopped_by;
        res->ticks = k;
        res->measured = measured;
        res->late_ticks = late;
        res->bus_errors = r.bus_errors;
        res->torque_enable_end = torque_end;
        res->model_torque_end = model_torque;
        res->sim_share = share;
        res->work_p50_us = pct[0];
        res->work_p99_us = pct[1];
        res->work_max_us = pct[2];
    }
    cJSON_Delete(sum);
    drive_port_close(r.port);
    drive_signals_restore(&sigs);
    drive_lockstep_free(&ls);
    drive_out_free(&out);
    sim_model_free(&m);
    return rc;
}
