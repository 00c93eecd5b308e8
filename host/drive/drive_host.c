/* drive_host.c: the host as the bus master, the tick source of `cilium drive` over a port
 * (see drive.h; the session's stages are drive_session.c): the careful bring-up, each tick's
 * goal write and present read on absolute deadlines, the recovery of a tripped bus watchdog,
 * the safe stop and the port's part of the summary. */
#include "drive.h"

#include "bus.h"
#include "drive_port.h"
#include "drive_session.h"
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

typedef struct {
    long tick;
    double t;
    const char *op;
    bus_error err;
    uint8_t status;
} err_rec;

/* The source's state. */
typedef struct {
    drive_session *s;
    const drive_opts *o;
    drive_port *port;
    bus bus;
    uint8_t work[BUS_WORK_SIZE];
    err_rec errs[MAX_ERRORS];
    size_t nerr;
    long watchdog_trips;
    int hw_error;           /* Hardware Error Status read after an alert, -1 none */
    int is_mock;            /* an in-process mock (it can be loaded) */
    int32_t lim_lo, lim_hi; /* ticks: the position limits */
    int32_t centre_ticks;   /* where --hold-centre holds */
    uint64_t t0;            /* us on the port's clock: tick 0's deadline */
    uint64_t deadline;      /* us: the current tick's */
    long k;                 /* the current tick */
    long consecutive;       /* failed ticks in a row */
    double *work_us;        /* [nt]: each tick's deadline to the end of its work */
    size_t nw;
} run_t;

static void record_error_st(run_t *r, long tick, double t, const char *op, bus_error e,
                            uint8_t status)
{
    r->s->bus_errors++;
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
    drive_session_stop(r->s, by, fmt, detail);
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
    if (dr->kind == PROFILE_SWEEP)
        return dr->sweep.speed;
    if (dr->kind == PROFILE_SAMPLED) {
        /* the samples' steepest chord (the Hermite's slopes are averages of chords) */
        double v = 0.0;
        for (size_t k = 1; k < dr->sampled.n; k++)
            v = fmax(v, fabs(dr->sampled.angle[k] - dr->sampled.angle[k - 1]) /
                            (dr->sampled.t[k] - dr->sampled.t[k - 1]));
        return v;
    }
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
    cJSON_AddNumberToObject(r->s->servo, "model", info.model);
    cJSON_AddNumberToObject(r->s->servo, "firmware", info.firmware);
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
        cJSON_AddItemToArray(r->s->warn,
                             cJSON_CreateString("Homing Offset is not 0: angles include it"));
    /* Return Delay Time 0: the reply follows at once (DynamixelSDK #302) */
    if (step_write(r, "return delay 0", XL430_ADDR_RETURN_DELAY_TIME, 1, 0) < 0)
        goto fail;
    r->bus.config.return_delay_us = 0;
    if (step_write(r, "max position limit", XL430_ADDR_MAX_POSITION_LIMIT, 4, (uint32_t)lim_hi) <
            0 ||
        step_write(r, "min position limit", XL430_ADDR_MIN_POSITION_LIMIT, 4, (uint32_t)lim_lo) < 0)
        goto fail;
    cJSON_AddNumberToObject(r->s->servo, "min_position_limit", lim_lo);
    cJSON_AddNumberToObject(r->s->servo, "max_position_limit", lim_hi);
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
            cJSON_AddItemToArray(r->s->warn, cJSON_CreateString(w));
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
    cJSON_AddNumberToObject(r->s->servo, "profile_velocity", pv);
    cJSON_AddNumberToObject(r->s->servo, "profile_acceleration", pa);
    /* Bus watchdog: if the host dies mid-run the servo stops within o->watchdog_ms (0: off;
     * a trip left by an earlier run is cleared at the first refused goal, as any trip) */
    if (step_write(r, "bus watchdog", XL430_ADDR_BUS_WATCHDOG, 1, o->watchdog_ms / 20u) < 0)
        goto fail;
    cJSON_AddNumberToObject(r->s->servo, "bus_watchdog_ms", o->watchdog_ms);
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

/* Torque Enable read back (three tries: a late reply on a loaded host is not a lost servo):
 * 0/1, or -1 no answer. */
static int read_torque(run_t *r)
{
    for (int k = 0; k < 3; k++) {
        uint8_t te = 0;
        bus_error e = bus_read8(&r->bus, r->o->id, XL430_ADDR_TORQUE_ENABLE, &te);
        if (e == BUS_OK || e == BUS_ERR_ALERT)
            return te;
        if (e == BUS_ERR_TRANSPORT)
            break;
    }
    return -1;
}

/* Torque off (three tries), then Torque Enable read back: 0/1, or -1 no answer. */
static int torque_off(run_t *r)
{
    for (int k = 0; k < 3; k++) {
        bus_error e = bus_write8(&r->bus, r->o->id, XL430_ADDR_TORQUE_ENABLE, 0);
        if (e == BUS_OK || e == BUS_ERR_ALERT || e == BUS_ERR_TRANSPORT)
            break;
    }
    return read_torque(r);
}

/* The safe stop: torque off (or hold the centre), read back Torque Enable. A second signal
 * (urgent) cuts the hold short: torque off at once. */
static int safe_stop(run_t *r, int32_t centre, double dt)
{
    const drive_opts *o = r->o;
    const char *by = r->s->stopped_by;
    int port_lost = by && !strcmp(by, "port lost");
    if (port_lost)
        return -1;
    int hold = o->hold_centre && !(by && !strcmp(by, "servo error"));
    if (hold && !drive_signal_urgent()) {
        move_and_wait(r, centre, dt, 3.0, 1);
        if (!drive_signal_urgent()) {
            bus_write8(&r->bus, o->id, XL430_ADDR_BUS_WATCHDOG, 0); /* keep holding after we go */
            return read_torque(r);
        }
    }
    if (hold)
        r->s->urgent_off = 1; /* a second signal came before or during the hold */
    return torque_off(r);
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

/* ---- the tick source ---- */

static int host_open(drive_session *s)
{
    run_t *r = s->state;
    const drive_opts *o = s->o;
    char err[640];
    r->s = s;
    r->o = o;
    r->hw_error = -1;
    /* the clamp within the XL430's single turn; limits rounded outward to ticks */
    r->lim_lo = (int32_t)floor(s->lo / XL430_RAD_PER_TICK + XL430_POSITION_CENTRE - 1e-9);
    r->lim_hi = (int32_t)ceil(s->hi / XL430_RAD_PER_TICK + XL430_POSITION_CENTRE + 1e-9);
    if (r->lim_lo < 0 || r->lim_hi > 4095) {
        fprintf(stderr,
                "cilium drive: %s: the profile spans %.1f..%.1f deg, beyond the servo's turn "
                "(-180..180 deg about the centre)\n",
                s->scene_name, s->lo * DEG, s->hi * DEG);
        return 2;
    }
    r->centre_ticks = xl430_rad_to_ticks(fmin(fmax(s->m.drive.centre, s->lo), s->hi));
    r->port = drive_port_open(o, err, sizeof err);
    if (!r->port) {
        fprintf(stderr, "cilium drive: %s\n", err);
        return 2;
    }
    bus_config bc = bus_config_default();
    drive_port_bus_config(r->port, &bc);
    bc.baud = o->baud;
    if (drive_port_kind_of(r->port) != DRIVE_PORT_VIRTUAL && bc.margin_us < RT_MARGIN_US)
        bc.margin_us = RT_MARGIN_US;
    bus_init(&r->bus, drive_port_transport(r->port), r->work, sizeof r->work, &bc);
    r->work_us = malloc((size_t)s->nt * sizeof(double));

    cJSON *po = s->port;
    cJSON_AddStringToObject(po, "port", o->port);
    cJSON_AddStringToObject(po, "transport", drive_port_describe(r->port));
    cJSON_AddNumberToObject(po, "id", o->id);
    cJSON_AddNumberToObject(po, "baud", o->baud);
    cJSON_AddNumberToObject(po, "rate_hz", o->rate_hz);
    cJSON_AddStringToObject(po, "servo_profile", o->servo_profile);
    cJSON_AddBoolToObject(po, "hold_centre", o->hold_centre);
    r->is_mock = drive_port_kind_of(r->port) != DRIVE_PORT_PATH;
    cJSON_AddStringToObject(po, "load",
                            !r->is_mock  ? "none (external servo: the host cannot load it)"
                            : o->no_load ? "none (--no-load)"
                                         : "the measured-base simulator's actuator torque, "
                                           "-M_act on the mock's output shaft (N m)");
    s->servo = cJSON_AddObjectToObject(s->sum, "servo");
    return 0;
}

static int host_bring_up(drive_session *s)
{
    run_t *r = s->state;
    if (bring_up(r, &s->m, r->lim_lo, r->lim_hi, s->dt))
        return -1;
    /* start where the profile starts */
    double th0, dth0;
    sim_drive_eval(&s->m.drive, 0.0, &th0, &dth0);
    move_and_wait(r, xl430_rad_to_ticks(fmin(fmax(th0, s->lo), s->hi)), s->dt, 3.0, 0);
    r->t0 = drive_port_now_us(r->port) + (uint64_t)(s->dt * 1e6);
    r->k = 0;
    return 0;
}

/* One tick: wait for its deadline, write the goal, read the present span. */
static drive_tick_kind host_next(drive_session *s, drive_input *in)
{
    run_t *r = s->state;
    const drive_opts *o = s->o;
    double dt = s->dt;
    long k = r->k, nt = s->nt;
    s->ticks = k;
    if (k >= nt)
        return DRIVE_TICK_END;
    uint64_t deadline = r->t0 + (uint64_t)llround((double)k * dt * 1e6);
    while (!drive_signal_stop() && drive_port_now_us(r->port) < deadline)
        drive_port_sleep_until(r->port, deadline);
    if (drive_signal_stop()) {
        set_stop(r, "signal", "%s", drive_signal_name(drive_signal_stop()));
        return DRIVE_TICK_END;
    }
    /* more than a tick behind (the host stalled): skip to the current slot, as the firmware
     * does, so that goals follow real time instead of racing to catch up */
    uint64_t dt_us = (uint64_t)llround(dt * 1e6), nowu = drive_port_now_us(r->port);
    if (nowu > deadline + dt_us) {
        long kk = (long)floor((double)(nowu - r->t0) / (dt * 1e6));
        if (kk > nt - 1)
            kk = nt - 1;
        if (kk > k) {
            s->skipped += kk - k;
            s->late += kk - k;
            drive_out_skip(&s->out, k, kk - k);
            k = kk;
            s->ticks = k;
            deadline = r->t0 + (uint64_t)llround((double)k * dt * 1e6);
        }
    }
    r->k = k;
    r->deadline = deadline;
    if (o->stall_tick > 0 && k == o->stall_tick &&
        drive_port_kind_of(r->port) == DRIVE_PORT_VIRTUAL)
        drive_port_sleep_until(r->port,
                               drive_port_now_us(r->port) + (uint64_t)(o->stall_ms * 1000.0));
    double tk = (double)k * dt;
    double th, dth;
    sim_drive_eval(&s->m.drive, tk, &th, &dth);
    th = fmin(fmax(th, s->lo), s->hi);
    int32_t goal = xl430_rad_to_ticks(th);
    goal = goal < r->lim_lo ? r->lim_lo : goal > r->lim_hi ? r->lim_hi : goal;
    bus_error e1 = bus_write32(&r->bus, o->id, XL430_ADDR_GOAL_POSITION, (uint32_t)goal);
    uint8_t st1 = r->bus.last.status;
    if (e1 == BUS_ERR_STATUS && (st1 & BUS_STATUS_ERROR_MASK) == XL430_ERR_DATA_RANGE) {
        /* a goal refused as out of range: the bus watchdog tripped (the host stalled longer
         * than its window); clear and re-arm it, and go on */
        uint8_t wd = 0;
        if (o->watchdog_ms && bus_read8(&r->bus, o->id, XL430_ADDR_BUS_WATCHDOG, &wd) == BUS_OK &&
            wd == XL430_BUS_WATCHDOG_TRIPPED) {
            r->watchdog_trips++;
            record_error_st(r, k, tk, "bus watchdog tripped", e1, st1);
            bus_write8(&r->bus, o->id, XL430_ADDR_BUS_WATCHDOG, 0);
            bus_write8(&r->bus, o->id, XL430_ADDR_BUS_WATCHDOG, (uint8_t)(o->watchdog_ms / 20u));
            e1 = bus_write32(&r->bus, o->id, XL430_ADDR_GOAL_POSITION, (uint32_t)goal);
            st1 = r->bus.last.status;
        }
    }
    uint64_t tr0 = drive_port_now_us(r->port);
    uint8_t span[10];
    bus_error e2 = bus_read(&r->bus, o->id, XL430_ADDR_PRESENT_LOAD, span, sizeof span);
    uint64_t tr1 = drive_port_now_us(r->port);
    int failed = 0;
    bus_error es[2] = { e1, e2 };
    const char *ops[2] = { "write goal", "read present" };
    for (int q = 0; q < 2; q++) {
        bus_error e = es[q];
        if (e == BUS_OK)
            continue;
        uint8_t st = q == 0 ? st1 : r->bus.last.status;
        if (e == BUS_ERR_ALERT || (e == BUS_ERR_STATUS && (st & BUS_STATUS_ALERT))) {
            uint8_t hw = 0;
            record_error_st(r, k, tk, ops[q], e, st);
            bus_read8(&r->bus, o->id, XL430_ADDR_HARDWARE_ERROR_STATUS, &hw);
            r->hw_error = hw;
            char bits[128];
            hw_bits(hw, bits, sizeof bits);
            set_stop(r, "servo error", "hardware error %s (alert bit)", bits);
            failed = 1;
        } else {
            record_error_st(r, k, tk, ops[q], e, st);
            failed = q == 1 || failed;
            if (e == BUS_ERR_TRANSPORT) {
                char why[64];
                snprintf(why, sizeof why, "%s (%s)", ops[q], strerror(-r->bus.last.transport_code));
                set_stop(r, "port lost", "%s", why);
            }
        }
    }
    if (s->stopped_by)
        return DRIVE_TICK_END;
    /* a tick fails when either transaction does; the budget counts ticks in a row */
    int bad1 = e1 != BUS_OK && e1 != BUS_ERR_ALERT, bad2 = e2 != BUS_OK && e2 != BUS_ERR_ALERT;
    if (bad1 || bad2) {
        if (++r->consecutive >= o->error_budget) {
            char why[128];
            snprintf(why, sizeof why, "%ld consecutive failed ticks (last: %s %s)", r->consecutive,
                     bad2 ? "read" : "goal write", bus_error_name(bad2 ? e2 : e1));
            set_stop(r, bad2 ? "servo not answering" : "goal refused", "%s", why);
            return DRIVE_TICK_END;
        }
    } else {
        r->consecutive = 0;
    }
    in->k = k;
    in->t = tk;
    in->theta_cmd = th;
    if (bad2 || failed)
        return DRIVE_TICK_MISSED;
    int16_t load = dxl_get_s16(span);
    int32_t vel = dxl_get_s32(span + 2);
    int32_t pos = dxl_get_s32(span + 6);
    in->t_read = ((double)(tr0 + tr1) * 0.5 - (double)r->t0) * 1e-6;
    in->theta_meas = xl430_ticks_to_rad(pos);
    in->omega_meas = xl430_vel_to_rad_s(vel);
    in->load_nm = xl430_load_to_fraction(load) * STALL_NM;
    return DRIVE_TICK_MEASURED;
}

/* The in-process mock's shaft carries the measured-base simulator's actuator torque. */
static void host_predicted(drive_session *s, const drive_pred *p)
{
    run_t *r = s->state;
    if (r->is_mock && !s->o->no_load)
        drive_port_set_load(r->port, -p->torque_meas);
}

/* Late: the tick's work ran past the next deadline; and its work time. */
static void host_tick_done(drive_session *s, const drive_input *in)
{
    run_t *r = s->state;
    (void)in;
    uint64_t next_deadline = r->t0 + (uint64_t)llround((double)(r->k + 1) * s->dt * 1e6);
    uint64_t done = drive_port_now_us(r->port);
    if (done > next_deadline)
        s->late++;
    if (r->work_us && r->nw < (size_t)s->nt)
        r->work_us[r->nw++] = done > r->deadline ? (double)(done - r->deadline) : 0.0;
    r->k++;
    s->ticks = r->k;
}

static int host_safe_stop(drive_session *s)
{
    run_t *r = s->state;
    return safe_stop(r, r->centre_ticks, s->dt);
}

static int host_late_torque_off(drive_session *s)
{
    run_t *r = s->state;
    int te = torque_off(r);
    if (s->model_torque >= 0) {
        s->model_torque = drive_port_model_torque(r->port);
        cJSON_ReplaceItemInObject(s->servo, "model_torque_enable_end",
                                  cJSON_CreateNumber(s->model_torque));
    }
    return te;
}

static void host_report(drive_session *s, cJSON *stats)
{
    run_t *r = s->state;
    const drive_opts *o = s->o;
    cJSON_AddNumberToObject(stats, "watchdog_trips", (double)r->watchdog_trips);
    if (r->work_us && r->nw > 0) {
        double *w = r->work_us;
        size_t nw = r->nw;
        qsort(w, nw, sizeof(double), cmp_double);
        s->work_pct[0] = w[(size_t)(0.5 * (double)(nw - 1))];
        s->work_pct[1] = w[(size_t)(0.99 * (double)(nw - 1))];
        s->work_pct[2] = w[nw - 1];
        cJSON *tw = cJSON_AddObjectToObject(stats, "tick_work_us");
        cJSON_AddNumberToObject(tw, "p50", s->work_pct[0]);
        cJSON_AddNumberToObject(tw, "p99", s->work_pct[1]);
        cJSON_AddNumberToObject(tw, "max", s->work_pct[2]);
    }
    cJSON_AddItemToObject(stats, "bus", cJSON_CreateObject());
    add_bus_stats(cJSON_GetObjectItem(stats, "bus"), &r->bus.stats);
    cJSON *errs = cJSON_AddArrayToObject(stats, "errors");
    for (size_t i = 0; i < r->nerr; i++) {
        cJSON *e = cJSON_CreateObject();
        cJSON_AddNumberToObject(e, "tick", (double)r->errs[i].tick);
        cJSON_AddNumberToObject(e, "t", r->errs[i].t);
        cJSON_AddStringToObject(e, "op", r->errs[i].op);
        cJSON_AddStringToObject(e, "error", bus_error_name(r->errs[i].err));
        cJSON_AddNumberToObject(e, "status", r->errs[i].status);
        cJSON_AddItemToArray(errs, e);
    }
    servo_stats ms;
    if (drive_port_mock_stats(r->port, &ms)) {
        cJSON *mj = cJSON_AddObjectToObject(stats, "mock");
        cJSON_AddNumberToObject(mj, "packets", ms.packets);
        cJSON_AddNumberToObject(mj, "rejects", ms.rejects);
        cJSON_AddNumberToObject(mj, "replies", ms.replies);
        cJSON_AddNumberToObject(mj, "dropped", ms.dropped);
    }
    s->model_torque = drive_port_model_torque(r->port);
    cJSON_AddNumberToObject(s->servo, "torque_enable_end", s->torque_end);
    if (s->model_torque >= 0) {
        cJSON_AddNumberToObject(s->servo, "model_torque_enable_end", s->model_torque);
        cJSON_AddNumberToObject(s->servo, "model_hardware_error_end",
                                drive_port_model_hw_error(r->port));
    }
    if (s->model_torque >= 0 && drive_port_kind_of(r->port) == DRIVE_PORT_VIRTUAL &&
        s->torque_end != 0) {
        /* Virtual clock only (a test's view): when the host could not switch torque off, let
         * the watchdog window and 100 ms pass and show what the servo's bus watchdog did. */
        uint64_t wait_ms = o->watchdog_ms + 100u;
        drive_port_sleep_until(r->port, drive_port_now_us(r->port) + wait_ms * 1000u);
        cJSON_AddNumberToObject(s->servo, "model_wait_ms", (double)wait_ms);
        cJSON_AddNumberToObject(s->servo, "model_bus_watchdog_after_wait",
                                drive_port_model_value(r->port, XL430_ADDR_BUS_WATCHDOG));
    }
    if (r->hw_error >= 0)
        cJSON_AddNumberToObject(s->servo, "hardware_error", r->hw_error);
}

static void host_close(drive_session *s)
{
    run_t *r = s->state;
    drive_port_close(r->port);
    free(r->work_us);
    r->port = NULL;
    r->work_us = NULL;
}

static const drive_source host_source = {
    .via = "",
    .torque_seen = "read back",
    .open = host_open,
    .bring_up = host_bring_up,
    .next = host_next,
    .predicted = host_predicted,
    .tick_done = host_tick_done,
    .safe_stop = host_safe_stop,
    .report = host_report,
    .late_torque_off = host_late_torque_off,
    .close = host_close,
};

int drive_run(const drive_opts *o, const char *scene_name, const cJSON *tree, drive_result *res)
{
    return drive_session_run(o, scene_name, tree, &host_source, sizeof(run_t), res);
}
