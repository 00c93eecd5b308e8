/* fw_app.c: the application's state machine (see fw.h and docs/firmware.md section 5).
 *
 * States: IDLE (parameters may change) -> BRINGUP (attempts spaced by FW_BRINGUP_RETRY_MS)
 * -> RUN (one cycle every dt_ms: goal write, state read, telemetry) -> STOPPING (ramp from
 * the last goal to the centre, then torque off) -> IDLE. Any servo error in RUN or STOPPING
 * goes to FAULT: streaming stops, torque off is tried, the reason is reported; FAULT
 * leaves on `stop` or a new `start`. The main loop sleeps in WFI between events.
 *
 * Timing: cycle k is due at t0 + k dt_ms (board milliseconds) and commands the profile at
 * t = k dt_ms / 1000 s, so each goal is a pure function of k. When a cycle starts later
 * than its slot (the previous one overran), the skipped slots are counted as `late` and k
 * jumps to the current slot, so the servo keeps following real time. */
#include "fw.h"

#include <string.h>

#include "board.h"
#include "bus.h"
#include "fw_config.h"
#include "fw_link.h"
#include "fw_servo.h"
#include "fw_text.h"
#include "profile.h"
#include "xl430.h"

typedef enum { ST_IDLE, ST_BRINGUP, ST_RUN, ST_STOPPING, ST_FAULT } app_state;

static const char *const state_names[] = { "idle", "bringup", "run", "stopping", "fault" };

/* Everything the host can set. */
typedef struct {
    profile_params profile; /* sine; angles in rad, times in s */
    uint32_t dt_ms;         /* control period */
    uint32_t cycles;        /* cycles per run, 0 = until `stop` */
    uint32_t attempts;      /* bring-up attempts, 0 = until `stop` */
    uint32_t stop_ms;       /* ramp to centre on stop */
    fw_servo_config servo;  /* id, baud, return delay, drive mode, profile limits */
} app_params;

static struct {
    app_state state;
    app_params p;
    fw_servo servo;
    fw_link link;
    /* bring-up */
    uint32_t attempt;
    uint32_t next_attempt_ms;
    /* run */
    uint32_t t0_ms;
    uint32_t k; /* next cycle's slot */
    uint32_t cycles_done;
    int32_t last_goal;
    uint32_t late;     /* skipped slots, whole session */
    uint32_t run_crc0; /* bus CRC count when the run started */
    /* stop ramp */
    int32_t ramp_from, ramp_to;
    uint32_t ramp_steps, ramp_i, ramp_next_ms;
    const char *stop_reason;
    bool torque_on;
    uint32_t faults;
} app;

/* ---- output ---- */

/* One-word names of the bus errors for key=value lines (bus_error_name() is prose). */
static const char *const bus_tokens[] = {
    "ok",        "timeout",  "crc",     "wrong_id",  "status", "alert",
    "truncated", "overflow", "garbage", "transport", "arg",
};
_Static_assert(sizeof bus_tokens / sizeof bus_tokens[0] == BUS_ERR_COUNT, "bus_tokens");

static const char *bus_token(bus_error e)
{
    return (unsigned)e < BUS_ERR_COUNT ? bus_tokens[e] : "unknown";
}

static void send_counters(fw_line *l)
{
    const bus_stats *st = &app.servo.bus.stats;
    board_counters_t bc;
    board_counters(&bc);
    fw_line_key_u32(l, "timeouts", st->timeouts);
    fw_line_key_u32(l, "crc", st->crc_errors);
    fw_line_key_u32(l, "retries", st->retries);
    fw_line_key_u32(l, "status_errors", st->status_errors);
    fw_line_key_u32(l, "echoes", st->echoes);
    fw_line_key_u32(l, "late", app.late);
    fw_line_key_u32(l, "rx_overruns", bc.bus_rx_overruns);
    fw_line_key_u32(l, "link_overruns", bc.link_rx_overruns);
    fw_line_key_u32(l, "transactions", st->transactions);
    fw_line_key_u32(l, "faults", app.faults);
}

static void reply_ok(const char *what)
{
    fw_line l;
    fw_line_clear(&l);
    fw_line_str(&l, "OK ");
    fw_line_str(&l, what);
    fw_link_send(&l);
}

static void reply_err(const char *cmd, const char *why, const char *detail)
{
    fw_line l;
    fw_line_clear(&l);
    fw_line_str(&l, "ERR ");
    fw_line_str(&l, cmd);
    fw_line_str(&l, ": ");
    fw_line_str(&l, why);
    if (detail) {
        fw_line_str(&l, " ");
        fw_line_str(&l, detail);
    }
    fw_link_send(&l);
}

/* ---- parameters ---- */

typedef enum { KEY_DOUBLE, KEY_U32, KEY_U8, KEY_KIND } key_type;

/* One settable parameter: where it lives in app_params, its type and (integers) range. */
typedef struct {
    const char *name;
    key_type type;
    size_t offset;     /* into app_params */
    uint32_t min, max; /* KEY_U32 / KEY_U8 range */
} key_desc;

#define KEY(name, type, field, lo, hi)                                                             \
    {                                                                                              \
        name, type, offsetof(app_params, field), lo, hi                                            \
    }
#define KD(name, field)         KEY(name, KEY_DOUBLE, field, 0, 0)
#define KU(name, field, lo, hi) KEY(name, KEY_U32, field, lo, hi)
#define KB(name, field, lo, hi) KEY(name, KEY_U8, field, lo, hi)

static const key_desc keys[] = {
    KEY("kind", KEY_KIND, profile.kind, 0, 0),
    KD("amplitude", profile.sine.amplitude),
    KD("period", profile.sine.period),
    KD("centre", profile.sine.centre),
    KD("phase", profile.sine.phase),
    KD("ramp", profile.sine.ramp_periods),
    KD("from", profile.sweep.from),
    KD("to", profile.sweep.to),
    KD("speed", profile.sweep.speed),
    KD("blend", profile.sweep.blend),
    KU("half_sweeps", profile.sweep.half_sweeps, 0, UINT32_MAX),
    KD("min", profile.min_angle),
    KD("max", profile.max_angle),
    KU("dt_ms", dt_ms, 1, 1000),
    KU("cycles", cycles, 0, UINT32_MAX),
    KU("attempts", attempts, 0, UINT32_MAX),
    KU("stop_ms", stop_ms, 0, 10000),
    KB("id", servo.id, 0, 252),
    KU("baud", servo.baud, 9600, 4500000),
    KB("return_delay", servo.return_delay, 0, 254),
    KB("drive_mode", servo.drive_mode, 0, 13),
    KU("profile_velocity", servo.profile_velocity, 0, 32767),
    KU("profile_acceleration", servo.profile_acceleration, 0, 32767),
};

_Static_assert(sizeof(unsigned) == sizeof(uint32_t), "half_sweeps is stored as a uint32_t");

/* Integer parameters through their real width (the range check keeps a u8 in range). */
static void store_u32(app_params *p, const key_desc *k, uint32_t v)
{
    char *field = (char *)p + k->offset;
    if (k->type == KEY_U8)
        *(uint8_t *)field = (uint8_t)v;
    else
        memcpy(field, &v, sizeof v);
}

static uint32_t load_u32(const app_params *p, const key_desc *k)
{
    const char *field = (const char *)p + k->offset;
    if (k->type == KEY_U8)
        return *(const uint8_t *)field;
    uint32_t v;
    memcpy(&v, field, sizeof v);
    return v;
}

static void defaults(app_params *p)
{
    memset(p, 0, sizeof *p);
    /* The rig: +-90 degrees about the centre, clamped to +-100 degrees. */
    p->profile = profile_sine_default(1.5707963267948966, 2.0);
    p->profile.sine.ramp_periods = 1.0;
    p->profile.min_angle = -1.7453292519943295;
    p->profile.max_angle = 1.7453292519943295;
    /* The paper's rig alternative (kind sweep): 5 deg/s through 180 degrees, 1 s blends. */
    p->profile.sweep.from = -1.5707963267948966;
    p->profile.sweep.to = 1.5707963267948966;
    p->profile.sweep.speed = 0.08726646259971647;
    p->profile.sweep.blend = 1.0;
    p->profile.sweep.half_sweeps = 0;
    p->dt_ms = FW_DEFAULT_DT_MS;
    p->cycles = 0;
    p->attempts = 0;
    p->stop_ms = FW_DEFAULT_STOP_MS;
    p->servo.id = FW_DEFAULT_ID;
    p->servo.baud = FW_DEFAULT_BAUD;
    p->servo.return_delay = 0; /* reply at once: the SDK's advice for short cycles */
    p->servo.drive_mode = 0;   /* normal direction, velocity-based profile */
}

/* Derived values and whole-set checks; returns the offending key or NULL. */
static const char *validate(app_params *p, const char **why)
{
    profile_error pe = profile_check(&p->profile, NULL);
    if (pe != PROFILE_OK) {
        *why = profile_error_str(pe);
        return "profile";
    }
    int32_t lo = xl430_rad_to_ticks(p->profile.min_angle);
    int32_t hi = xl430_rad_to_ticks(p->profile.max_angle);
    if (lo < 0 || lo > 4095) {
        *why = "outside the servo's 0..4095 ticks (-pi..pi rad)";
        return "min";
    }
    if (hi < 0 || hi > 4095) {
        *why = "outside the servo's 0..4095 ticks (-pi..pi rad)";
        return "max";
    }
    if (xl430_baud_value(p->servo.baud) < 0) {
        *why = "not an XL430 rate (9600 57600 115200 1000000 2000000 3000000 4000000 4500000)";
        return "baud";
    }
    if (p->servo.drive_mode & ~XL430_DRIVE_VALID_BITS) {
        *why = "only bits 0x01 0x04 0x08";
        return "drive_mode";
    }
    p->servo.min_ticks = lo;
    p->servo.max_ticks = hi;
    return NULL;
}

static const char *kind_name(profile_kind k)
{
    return k == PROFILE_SINE ? "sine" : k == PROFILE_SWEEP ? "sweep" : "sampled";
}

/* Append parameter k's value as the host link shows it. */
static void put_value(fw_line *l, const app_params *p, const key_desc *k)
{
    if (k->type == KEY_DOUBLE) {
        double v;
        memcpy(&v, (const char *)p + k->offset, sizeof v);
        fw_line_fixed(l, v, 6);
    } else if (k->type == KEY_KIND) {
        fw_line_str(l, kind_name(p->profile.kind));
    } else {
        fw_line_u32(l, load_u32(p, k));
    }
}

/* Parse text into parameter k of p; NULL, or why it is refused. */
static const char *parse_value(app_params *p, const key_desc *k, const char *text)
{
    if (k->type == KEY_DOUBLE) {
        double v;
        if (!fw_parse_double(text, &v))
            return "not a decimal number for";
        memcpy((char *)p + k->offset, &v, sizeof v);
    } else if (k->type == KEY_KIND) {
        if (!strcmp(text, "sine"))
            p->profile.kind = PROFILE_SINE;
        else if (!strcmp(text, "sweep"))
            p->profile.kind = PROFILE_SWEEP;
        else
            return "sine or sweep for";
    } else {
        uint32_t v;
        if (!fw_parse_u32(text, &v))
            return "not an unsigned integer for";
        if (v < k->min || v > k->max)
            return "out of range for";
        store_u32(p, k, v);
    }
    return NULL;
}

static void send_params(void)
{
    fw_line l;
    fw_line_clear(&l);
    fw_line_str(&l, "PARAMS");
    for (size_t i = 0; i < sizeof keys / sizeof keys[0]; i++) {
        fw_line_str(&l, " ");
        fw_line_str(&l, keys[i].name);
        fw_line_str(&l, "=");
        put_value(&l, &app.p, &keys[i]);
        if (l.len > 100u) { /* split into several PARAMS lines of about 100 characters */
            fw_link_send(&l);
            fw_line_clear(&l);
            fw_line_str(&l, "PARAMS");
        }
    }
    if (l.len > 6u)
        fw_link_send(&l);
}

static void cmd_set(char **w, size_t n)
{
    if (n != 3) {
        reply_err("set", "usage: set KEY VALUE", NULL);
        return;
    }
    if (app.state != ST_IDLE && app.state != ST_FAULT) {
        reply_err("set", "busy: only while idle", state_names[app.state]);
        return;
    }
    const key_desc *k = NULL;
    for (size_t i = 0; i < sizeof keys / sizeof keys[0]; i++)
        if (!strcmp(w[1], keys[i].name))
            k = &keys[i];
    if (!k) {
        reply_err("set", "unknown key", w[1]);
        return;
    }
    app_params cand = app.p;
    const char *refused = parse_value(&cand, k, w[2]);
    if (refused) {
        reply_err("set", refused, k->name);
        return;
    }
    const char *why = NULL;
    const char *bad = validate(&cand, &why);
    if (bad) {
        fw_line l;
        fw_line_clear(&l);
        fw_line_str(&l, "ERR set: ");
        fw_line_str(&l, bad);
        fw_line_str(&l, ": ");
        fw_line_str(&l, why);
        fw_link_send(&l);
        return;
    }
    app.p = cand;
    fw_line l;
    fw_line_clear(&l);
    fw_line_str(&l, "OK set ");
    fw_line_str(&l, k->name);
    fw_line_str(&l, " ");
    put_value(&l, &app.p, k);
    fw_link_send(&l);
}

/* ---- servo side ---- */

static void send_fault(const char *reason, bus_error e, bool torque_off_ok)
{
    fw_line l;
    fw_line_clear(&l);
    fw_line_str(&l, "FAULT");
    fw_line_key_str(&l, "reason", reason);
    fw_line_key_str(&l, "bus", bus_token(e));
    fw_line_key_u32(&l, "status", app.servo.bus.last.status);
    fw_line_key_u32(&l, "k", app.k);
    fw_line_key_str(&l, "torque", torque_off_ok ? "off" : "unknown");
    fw_link_send(&l);
    fw_line_clear(&l);
    fw_line_str(&l, "COUNTERS");
    send_counters(&l);
    fw_link_send(&l);
}

/* Stop streaming, try torque off, report. */
static void fault(const char *reason, bus_error e)
{
    uint8_t status = app.servo.bus.last.status; /* the reply that caused the fault */
    bus_error te = fw_servo_torque(&app.servo, app.p.servo.id, false);
    /* An alert reply to torque off still means the write was executed. */
    bool off = te == BUS_OK || te == BUS_ERR_ALERT;
    if (off)
        app.torque_on = false;
    app.servo.bus.last.status = status;
    app.faults++;
    app.state = ST_FAULT;
    send_fault(reason, e, off);
}

/* The alert bit: read Hardware Error Status(70) for the report, then fault. */
static void fault_alert(bus_error e)
{
    uint8_t bits = 0;
    bus_error he = fw_servo_hw_error(&app.servo, app.p.servo.id, &bits);
    fw_line l;
    fw_line_clear(&l);
    fw_line_str(&l, "ALERT");
    fw_line_key_u32(&l, "hardware_error", bits);
    fw_line_key_str(&l, "read", bus_token(he));
    fw_link_send(&l);
    fault("alert", e);
}

static bool is_alert(bus_error e)
{
    return e == BUS_ERR_ALERT ||
           (e == BUS_ERR_STATUS && (app.servo.bus.last.status & BUS_STATUS_ALERT));
}

/* A cycle's transaction failed: classify and fault. */
static void cycle_error(bus_error e)
{
    if (is_alert(e))
        fault_alert(e);
    else if (e == BUS_ERR_TIMEOUT)
        fault("timeout", e);
    else if (e == BUS_ERR_CRC)
        fault("crc", e);
    else
        fault("bus", e);
}

static bool crc_budget_spent(void)
{
    return app.servo.bus.stats.crc_errors - app.run_crc0 > FW_CRC_BUDGET;
}

static void start_bringup(void)
{
    fw_servo_init(&app.servo, &app.p.servo);
    board_bus_set_baud(app.p.servo.baud);
    app.attempt = 0;
    app.next_attempt_ms = board_millis();
    app.state = ST_BRINGUP;
}

/* Bytes on the wire per cycle: WRITE Goal Position (16) + its status (11) + READ of 10 bytes
 * (14) + its status (21), 10 bits each, plus two return delays. At 57600 bit/s this is
 * 10.8 ms: a 100 Hz loop needs 1 Mbit/s (0.6 ms) on a real bus. */
static uint32_t cycle_wire_us(void)
{
    uint32_t bits = (16u + 11u + 14u + 21u) * 10u;
    return (uint32_t)((uint64_t)bits * 1000000u / app.p.servo.baud) +
           2u * xl430_return_delay_us(app.p.servo.return_delay);
}

static void do_bringup(void)
{
    bus_error e;
    app.attempt++;
    fw_step step = fw_servo_bringup(&app.servo, &app.p.servo, &e);
    fw_line l;
    fw_line_clear(&l);
    if (step == FW_STEP_DONE) {
        app.torque_on = true;
        fw_line_str(&l, "BRINGUP ok");
        fw_line_key_u32(&l, "model", app.servo.model);
        fw_line_key_u32(&l, "firmware", app.servo.firmware);
        fw_line_key_u32(&l, "attempt", app.attempt);
        fw_link_send(&l);
        app.state = ST_RUN;
        app.t0_ms = board_millis();
        app.k = 0;
        app.cycles_done = 0;
        app.run_crc0 = app.servo.bus.stats.crc_errors;
        fw_line_clear(&l);
        fw_line_str(&l, "RUN");
        fw_line_key_u32(&l, "dt_ms", app.p.dt_ms);
        fw_line_key_u32(&l, "cycles", app.p.cycles);
        uint32_t wire_us = cycle_wire_us();
        fw_line_key_u32(&l, "wire_us", wire_us);
        fw_link_send(&l);
        if (wire_us > app.p.dt_ms * 1000u) {
            fw_line_clear(&l);
            fw_line_str(&l, "WARN cycle_too_long: the bus needs more than dt_ms per cycle at this "
                            "baud (raise baud)");
            fw_link_send(&l);
        }
        return;
    }
    if (step == FW_STEP_MODEL && e == BUS_OK) {
        /* A servo answered but it is not an XL430-W250: never configure or move it. */
        fw_line_str(&l, "BRINGUP refused");
        fw_line_key_str(&l, "reason", "wrong_model");
        fw_line_key_u32(&l, "model", app.servo.model);
        fw_line_key_u32(&l, "expected", XL430_MODEL_NUMBER);
        fw_link_send(&l);
        app.faults++;
        app.state = ST_FAULT;
        return;
    }
    fw_line_str(&l, "BRINGUP fail");
    fw_line_key_str(&l, "step", fw_step_name(step));
    fw_line_key_str(&l, "reason",
                    step == FW_STEP_PING && e == BUS_ERR_TIMEOUT ? "no_servo" : bus_token(e));
    fw_line_key_str(&l, "bus", bus_token(e));
    fw_line_key_u32(&l, "attempt", app.attempt);
    fw_link_send(&l);
    if (step > FW_STEP_TORQUE_OFF) {
        /* Configuration failed half way: leave the servo limp. */
        (void)fw_servo_torque(&app.servo, app.p.servo.id, false);
    }
    if (app.p.attempts && app.attempt >= app.p.attempts) {
        app.faults++;
        app.state = ST_FAULT;
        fw_line_clear(&l);
        fw_line_str(&l, "FAULT");
        fw_line_key_str(&l, "reason", "bringup");
        fw_line_key_u32(&l, "attempts", app.attempt);
        fw_link_send(&l);
        return;
    }
    app.next_attempt_ms = board_millis() + FW_BRINGUP_RETRY_MS;
}

static int32_t clamp_ticks(int32_t t)
{
    if (t < app.p.servo.min_ticks)
        return app.p.servo.min_ticks;
    if (t > app.p.servo.max_ticks)
        return app.p.servo.max_ticks;
    return t;
}

/* Where stop parks the servo: the sine's centre, or the middle of the sweep. */
static int32_t centre_ticks(void)
{
    const profile_params *pp = &app.p.profile;
    double c = pp->kind == PROFILE_SWEEP ? 0.5 * (pp->sweep.from + pp->sweep.to) : pp->sine.centre;
    return clamp_ticks(xl430_rad_to_ticks(c));
}

static void begin_stop(const char *reason)
{
    app.stop_reason = reason;
    app.ramp_from = app.last_goal;
    app.ramp_to = centre_ticks();
    app.ramp_steps = app.p.stop_ms / app.p.dt_ms;
    app.ramp_i = 0;
    app.ramp_next_ms = board_millis();
    app.state = ST_STOPPING;
}

/* One telemetry line: C k t_ms now_ms angle_urad goal position velocity load timeouts crc
 * late, with C = 'T' for the run (k: the slot) and 'R' for the stop ramp (k: the step). */
static void telemetry(char kind, uint32_t k, uint32_t now_rel, double angle, int32_t goal,
                      const fw_servo_state *st)
{
    const bus_stats *bs = &app.servo.bus.stats;
    fw_line l;
    fw_line_clear(&l);
    const char head[3] = { kind, ' ', '\0' };
    fw_line_str(&l, head);
    fw_line_u32(&l, k);
    fw_line_str(&l, " ");
    fw_line_u32(&l, k * app.p.dt_ms);
    fw_line_str(&l, " ");
    fw_line_u32(&l, now_rel);
    fw_line_str(&l, " ");
    fw_line_fixed(&l, angle * 1.0e6, 0);
    fw_line_str(&l, " ");
    fw_line_i32(&l, goal);
    fw_line_str(&l, " ");
    fw_line_i32(&l, st->position);
    fw_line_str(&l, " ");
    fw_line_i32(&l, st->velocity);
    fw_line_str(&l, " ");
    fw_line_i32(&l, st->load);
    fw_line_str(&l, " ");
    fw_line_u32(&l, bs->timeouts);
    fw_line_str(&l, " ");
    fw_line_u32(&l, bs->crc_errors);
    fw_line_str(&l, " ");
    fw_line_u32(&l, app.late);
    fw_link_send(&l);
}

static void do_cycle(uint32_t now)
{
    uint32_t slot = (now - app.t0_ms) / app.p.dt_ms;
    if (slot > app.k) {
        app.late += slot - app.k;
        app.k = slot;
    }
    uint32_t k = app.k;
    double t = (double)k * (double)app.p.dt_ms / 1000.0;
    double angle = profile_angle(&app.p.profile, t);
    /* The profile is clamped already; clamp the ticks too, so rounding can never step
     * outside the limits written to the servo. */
    int32_t goal = clamp_ticks(xl430_rad_to_ticks(angle));
    uint8_t id = app.p.servo.id;

    bus_error e = fw_servo_set_goal(&app.servo, id, goal);
    if (e != BUS_OK) {
        cycle_error(e);
        return;
    }
    app.last_goal = goal;
    fw_servo_state st;
    e = fw_servo_read_state(&app.servo, id, &st);
    if (e != BUS_OK) {
        cycle_error(e);
        return;
    }
    if (crc_budget_spent()) {
        fault("crc_budget", BUS_ERR_CRC);
        return;
    }

    telemetry('T', k, now - app.t0_ms, angle, goal, &st);

    app.k = k + 1u;
    app.cycles_done++;
    if (app.p.cycles && app.cycles_done >= app.p.cycles)
        begin_stop("done");
}

static void finish_stop(void)
{
    bus_error e = fw_servo_torque(&app.servo, app.p.servo.id, false);
    if (e != BUS_OK) {
        cycle_error(e);
        return;
    }
    /* Report torque off only once the servo's own register says so. */
    bool on = true;
    e = fw_servo_torque_state(&app.servo, app.p.servo.id, &on);
    if (e != BUS_OK) {
        cycle_error(e);
        return;
    }
    if (on) {
        fault("torque_still_on", BUS_OK);
        return;
    }
    app.torque_on = false;
    app.state = ST_IDLE;
    fw_line l;
    fw_line_clear(&l);
    fw_line_str(&l, "STOPPED");
    fw_line_key_str(&l, "reason", app.stop_reason);
    fw_line_key_i32(&l, "goal", app.last_goal);
    fw_line_str(&l, " torque=off");
    send_counters(&l);
    fw_link_send(&l);
}

static void do_stop_step(void)
{
    if (app.ramp_i >= app.ramp_steps) {
        finish_stop();
        return;
    }
    app.ramp_i++;
    /* Linear from the last goal to the centre, reaching it at the last step. */
    int32_t span = app.ramp_to - app.ramp_from;
    int32_t goal =
        app.ramp_from + (int32_t)((int64_t)span * (int64_t)app.ramp_i / (int64_t)app.ramp_steps);
    goal = clamp_ticks(goal);
    bus_error e = fw_servo_set_goal(&app.servo, app.p.servo.id, goal);
    if (e != BUS_OK) {
        cycle_error(e);
        return;
    }
    app.last_goal = goal;
    /* Keep reading the servo back: the host follows the stop too. */
    fw_servo_state st;
    e = fw_servo_read_state(&app.servo, app.p.servo.id, &st);
    if (e != BUS_OK) {
        cycle_error(e);
        return;
    }
    telemetry('R', app.ramp_i, board_millis() - app.t0_ms, xl430_ticks_to_rad(goal), goal, &st);
    app.ramp_next_ms += app.p.dt_ms;
}

/* ---- commands ---- */

static void cmd_status(void)
{
    fw_line l;
    fw_line_clear(&l);
    fw_line_str(&l, "STATUS");
    fw_line_key_str(&l, "state", state_names[app.state]);
    fw_line_key_u32(&l, "k", app.k);
    fw_line_key_u32(&l, "ms", board_millis());
    fw_line_key_str(&l, "torque", app.torque_on ? "on" : "off");
    if (board_reset_cause())
        fw_line_key_str(&l, "reset", board_reset_cause());
    fw_link_send(&l);
    fw_line_clear(&l);
    fw_line_str(&l, "COUNTERS");
    send_counters(&l);
    fw_link_send(&l);
}

static void cmd_stop(void)
{
    switch (app.state) {
    case ST_RUN:
        reply_ok("stop");
        begin_stop("host");
        break;
    case ST_BRINGUP:
    case ST_FAULT:
        reply_ok("stop");
        if (app.state == ST_FAULT || app.attempt > 0) {
            /* Whatever happened, leave the servo limp (it may not answer). */
            bus_error e = fw_servo_torque(&app.servo, app.p.servo.id, false);
            if (e == BUS_OK || e == BUS_ERR_ALERT)
                app.torque_on = false;
        }
        app.state = ST_IDLE;
        {
            fw_line l;
            fw_line_clear(&l);
            fw_line_str(&l, "STOPPED");
            fw_line_key_str(&l, "reason", "host");
            fw_line_str(&l, app.torque_on ? " torque=unknown" : " torque=off");
            fw_link_send(&l);
        }
        break;
    case ST_STOPPING:
        reply_ok("stop");
        break;
    case ST_IDLE:
        reply_ok("stop idle");
        break;
    }
}

static void handle_line(char *line)
{
    char *w[4];
    size_t n = fw_split(line, w, 4);
    if (n == 0)
        return;
    if (!strcmp(w[0], "ping")) {
        reply_ok("pong");
    } else if (!strcmp(w[0], "set")) {
        cmd_set(w, n);
    } else if (!strcmp(w[0], "get")) {
        send_params();
    } else if (!strcmp(w[0], "status")) {
        cmd_status();
    } else if (!strcmp(w[0], "start")) {
        if (app.state == ST_IDLE || app.state == ST_FAULT) {
            reply_ok("start");
            start_bringup();
        } else {
            reply_err("start", "busy", state_names[app.state]);
        }
    } else if (!strcmp(w[0], "stop")) {
        cmd_stop();
    } else if (!strcmp(w[0], "quit")) {
        /* End the session (QEMU: exit with 0 when the servo is known limp, else 1). */
        if (app.torque_on) {
            bus_error e = fw_servo_torque(&app.servo, app.p.servo.id, false);
            if (e == BUS_OK || e == BUS_ERR_ALERT)
                app.torque_on = false;
        }
        reply_ok(app.torque_on ? "quit torque=unknown" : "quit torque=off");
        board_exit(app.torque_on ? BOARD_EXIT_FAILURE : BOARD_EXIT_OK);
    } else if (!strcmp(w[0], "hang")) {
        /* Test hook for the watchdog: stop feeding it. */
        reply_ok("hang");
        for (;;)
            board_idle();
    } else {
        reply_err(w[0], "unknown command", "(ping set get status start stop quit)");
    }
}

void fw_run(void)
{
    memset(&app, 0, sizeof app);
    defaults(&app.p);
    const char *why;
    (void)validate(&app.p, &why); /* the defaults are valid; this fills the tick limits */
    fw_servo_init(&app.servo, &app.p.servo);
    fw_link_init(&app.link);
    board_watchdog_start(FW_WATCHDOG_MS);

    fw_line l;
    fw_line_clear(&l);
    fw_line_str(&l, "BOOT cilium-fw " CILIUM_FW_VERSION);
    fw_line_key_str(&l, "board", board_name());
    fw_line_key_u32(&l, "watchdog_ms", FW_WATCHDOG_MS);
    if (board_reset_cause())
        fw_line_key_str(&l, "reset", board_reset_cause());
    fw_link_send(&l);

    char line[FW_LINE_MAX + 1];
    for (;;) {
        board_watchdog_kick();
        bool dropped;
        if (fw_link_poll(&app.link, line, &dropped))
            handle_line(line);
        else if (dropped)
            reply_err("line", "too long", NULL);

        uint32_t now = board_millis();
        switch (app.state) {
        case ST_BRINGUP:
            if ((int32_t)(now - app.next_attempt_ms) >= 0)
                do_bringup();
            break;
        case ST_RUN:
            if ((int32_t)(now - (app.t0_ms + app.k * app.p.dt_ms)) >= 0)
                do_cycle(now);
            break;
        case ST_STOPPING:
            if ((int32_t)(now - app.ramp_next_ms) >= 0)
                do_stop_step();
            break;
        case ST_IDLE:
        case ST_FAULT:
            break;
        }
        board_led(app.state == ST_RUN);
        board_idle();
    }
}
