/* servo_motion.c: the virtual XL430's control-table side effects, motion profiles, controllers
 * and motor plant (see servo.h, docs/protocol.md sections 3.3 and 4). */
#include "servo_priv.h"

#include <math.h>
#include <string.h>

/* ---- Frames and helpers ---- */
/* The register frame: positions as the table shows them before the homing offset, i.e. the
 * shaft position times -1 when Drive Mode bit 0 (reverse) is set. */
static double dir_of(const servo_unit *u)
{
    return (u->table[XL430_ADDR_DRIVE_MODE] & XL430_DRIVE_REVERSE) ? -1.0 : 1.0;
}

static uint8_t mode_of(const servo_unit *u)
{
    return u->table[XL430_ADDR_OPERATING_MODE];
}

static int position_mode(const servo_unit *u)
{
    return mode_of(u) == XL430_MODE_POSITION || mode_of(u) == XL430_MODE_EXTENDED;
}

static int32_t get_s(const servo_unit *u, uint16_t addr, unsigned size)
{
    return xl430_get_signed(u->table, addr, size);
}

static uint32_t get_u(const servo_unit *u, uint16_t addr, unsigned size)
{
    return xl430_get(u->table, addr, size);
}

/* Homing offset in effect (position mode ignores offsets beyond +-1024,
 * docs/protocol.md section 3.3). */
static double offset_of(const servo_unit *u)
{
    int32_t off = get_s(u, XL430_ADDR_HOMING_OFFSET, 4);
    if (mode_of(u) == XL430_MODE_POSITION && (off > 1024 || off < -1024))
        return 0;
    return (double)off;
}

/* Motor line at the configured supply: no-load speed (pulses/ms) and stall torque (N m). */
static double omega_nl(const servo_plant *p)
{
    return p->no_load_rpm * (p->supply_v / p->nominal_v) * 4096.0 / 60000.0;
}

static double tau_stall(const servo_plant *p)
{
    return p->stall_torque_nm * (p->supply_v / p->nominal_v);
}

static int32_t round_i32(double x)
{
    if (!(x == x))
        return 0;
    if (x > 2147483647.0)
        return INT32_MAX;
    if (x < -2147483648.0)
        return INT32_MIN;
    return (int32_t)floor(x + 0.5);
}

static double clampd(double x, double lo, double hi)
{
    return x < lo ? lo : x > hi ? hi : x;
}

/* Present position in the register frame without offset (pulses). */
static double present_m(const servo_unit *u)
{
    return dir_of(u) * u->pos;
}

/* ---- Trajectory ---- */
static double traj_total(const servo_unit *u)
{
    return u->nseg ? u->seg[u->nseg - 1].t0 + u->seg[u->nseg - 1].dur : 0.0;
}

/* Append a constant-acceleration segment after the current ones, starting at (p, v). */
static void add_seg(servo_unit *u, double dur, double a, double *p, double *v)
{
    if (dur <= 0 || u->nseg >= 4)
        return;
    servo_segment *s = &u->seg[u->nseg++];
    s->t0 = u->nseg > 1 ? u->seg[u->nseg - 2].t0 + u->seg[u->nseg - 2].dur : 0.0;
    s->dur = dur;
    s->p0 = *p;
    s->v0 = *v;
    s->a = a;
    *p += *v * dur + 0.5 * a * dur * dur;
    *v += a * dur;
}

/* Velocity-based move from (p, v) to goal g with cruise speed vm and acceleration a (both > 0),
 * ending at rest (docs/protocol.md section 4.2); velocity carries over ("velocity override"). */
static void plan_velocity_based(servo_unit *u, double p, double v, double g, double vm, double a)
{
    for (int pass = 0; pass < 2; pass++) {
        double D = g - p;
        double s = D > 0 ? 1.0 : D < 0 ? -1.0 : (v > 0 ? -1.0 : 1.0);
        double w = s * v, dist = fabs(D);
        if (w < 0) { /* moving away: stop first, then plan from rest */
            add_seg(u, -w / a, s * a, &p, &v);
            v = 0;
            continue;
        }
        if (w * w / (2 * a) > dist + 1e-12) { /* cannot stop in time: stop past it, come back */
            add_seg(u, w / a, -s * a, &p, &v);
            v = 0;
            continue;
        }
        if (w > vm) { /* faster than the new cruise speed: slow to it, cruise, stop */
            add_seg(u, (w - vm) / a, -s * a, &p, &v);
            add_seg(u, (dist - w * w / (2 * a)) / vm, 0, &p, &v);
            add_seg(u, vm / a, -s * a, &p, &v);
            u->profile_type = 3;
            return;
        }
        double vp2 = a * dist + 0.5 * w * w;
        if (vp2 <= vm * vm) { /* triangle */
            double vp = sqrt(vp2);
            add_seg(u, (vp - w) / a, s * a, &p, &v);
            add_seg(u, vp / a, -s * a, &p, &v);
            u->profile_type = 2;
        } else { /* trapezoid */
            add_seg(u, (vm - w) / a, s * a, &p, &v);
            add_seg(u, (dist - (vm * vm - w * w) / (2 * a) - vm * vm / (2 * a)) / vm, 0, &p, &v);
            add_seg(u, vm / a, -s * a, &p, &v);
            u->profile_type = 3;
        }
        return;
    }
}

/* A new goal: plan the trajectory from the present trajectory state
 * (docs/protocol.md section 4.2). */
static void plan_profile(const servo_bus *b, servo_unit *u)
{
    double g = (double)get_s(u, XL430_ADDR_GOAL_POSITION, 4) - offset_of(u);
    double p = u->traj_pos, v = u->traj_vel;
    double V = (double)get_u(u, XL430_ADDR_PROFILE_VELOCITY, 4);
    double A = (double)get_u(u, XL430_ADDR_PROFILE_ACCELERATION, 4);
    (void)b;
    u->nseg = 0;
    u->prof_t = 0;
    u->goal_pending = 0;
    double D = g - p;
    if (V == 0 || (D == 0 && v == 0)) { /* step: the trajectory jumps to the goal */
        u->traj_pos = g;
        u->traj_vel = 0;
        u->traj_acc = 0;
        u->profile_running = 0;
        u->profile_type = 0;
        return;
    }
    if (u->table[XL430_ADDR_DRIVE_MODE] & XL430_DRIVE_TIME_BASED) {
        /* Time-based: V is the total time t3 (ms), A the acceleration time t1 (<= t3/2). From
         * the trajectory position, at rest [choice: no velocity override]. */
        double t3 = V, t1 = A > V / 2 ? V / 2 : A;
        v = 0;
        if (t1 == 0) {
            double vr = D / t3;
            add_seg(u, t3, 0, &p, &vr);
            u->profile_type = 1;
        } else {
            double vp = D / (t3 - t1), a = vp / t1;
            add_seg(u, t1, a, &p, &v);
            add_seg(u, t3 - 2 * t1, 0, &p, &v);
            add_seg(u, t1, -a, &p, &v);
            u->profile_type = (2 * t1 >= t3) ? 2 : 3;
        }
    } else {
        /* Velocity-based: V/64 pulse/ms (capped by Velocity Limit [choice]), A/4096 pulse/ms^2. */
        double vlim = (double)get_u(u, XL430_ADDR_VELOCITY_LIMIT, 4);
        double vm = (V < vlim || vlim == 0 ? V : vlim) / 64.0;
        if (A == 0) { /* rectangle: constant speed from start to finish */
            double vr = D > 0 ? vm : -vm;
            add_seg(u, fabs(D) / vm, 0, &p, &vr);
            u->profile_type = 1;
        } else {
            plan_velocity_based(u, p, v, g, vm, A / 4096.0);
        }
    }
    u->profile_running = u->nseg > 0;
}

/* Evaluate the trajectory at prof_t; at the end land exactly on the goal. */
static void eval_traj(servo_unit *u)
{
    double T = traj_total(u);
    if (u->prof_t >= T) {
        const servo_segment *s = &u->seg[u->nseg - 1];
        u->traj_pos = s->p0 + s->v0 * s->dur + 0.5 * s->a * s->dur * s->dur;
        u->traj_vel = 0;
        u->traj_acc = 0;
        u->profile_running = 0;
        return;
    }
    unsigned k = 0;
    while (k + 1 < u->nseg && u->prof_t >= u->seg[k + 1].t0)
        k++;
    const servo_segment *s = &u->seg[k];
    double t = u->prof_t - s->t0;
    u->traj_pos = s->p0 + s->v0 * t + 0.5 * s->a * t * t;
    u->traj_vel = s->v0 + s->a * t;
    u->traj_acc = s->a;
}

/* Goal position in the register frame without offset. */
static double goal_m(const servo_unit *u)
{
    return (double)get_s(u, XL430_ADDR_GOAL_POSITION, 4) - offset_of(u);
}

/* Trajectory and goal follow the present position (torque off, torque on, fold). */
static void hold_here(servo_unit *u)
{
    u->traj_pos = present_m(u);
    u->traj_vel = 0;
    u->traj_acc = 0;
    u->nseg = 0;
    u->profile_running = 0;
    u->goal_pending = 0;
    u->integ = 0;
}

/* ---- Side effects of writes ---- */
void servo_unit_fold(servo_unit *u)
{
    double d = dir_of(u), m = d * u->pos;
    double mf = m - 4096.0 * floor(m / 4096.0);
    u->pos = d * mf;
    hold_here(u);
}

int servo_unit_stopped(const servo_unit *u)
{
    return !u->profile_running && fabs(u->vel) * 64.0 <= 1.0 && !u->goal_pending;
}

void servo_unit_hw_error(servo_unit *u, uint8_t bits)
{
    u->table[XL430_ADDR_HARDWARE_ERROR_STATUS] |= bits;
    if (bits & u->table[XL430_ADDR_SHUTDOWN]) {
        u->table[XL430_ADDR_TORQUE_ENABLE] = 0;
        u->pwm = 0;
        hold_here(u);
    }
}

/* Torque on: the servo holds where it is; position mode folds into one turn. */
static void torque_on(servo_unit *u)
{
    if (mode_of(u) == XL430_MODE_POSITION)
        servo_unit_fold(u);
    hold_here(u);
    if (position_mode(u))
        xl430_set(u->table, XL430_ADDR_GOAL_POSITION, 4,
                  (uint32_t)round_i32(u->traj_pos + offset_of(u)));
}

/* Operating Mode changed: gains to their defaults, profile 0, Goal PWM = PWM Limit. */
static void mode_changed(servo_unit *u)
{
    static const uint16_t gains[] = {
        XL430_ADDR_VELOCITY_I_GAIN,     XL430_ADDR_VELOCITY_P_GAIN, XL430_ADDR_POSITION_D_GAIN,
        XL430_ADDR_POSITION_I_GAIN,     XL430_ADDR_POSITION_P_GAIN, XL430_ADDR_FEEDFORWARD_2ND_GAIN,
        XL430_ADDR_FEEDFORWARD_1ST_GAIN
    };
    for (size_t i = 0; i < sizeof gains / sizeof gains[0]; i++) {
        const xl430_item *it = xl430_item_at(gains[i]);
        xl430_set(u->table, it->addr, it->size, (uint32_t)it->init);
    }
    xl430_set(u->table, XL430_ADDR_PROFILE_ACCELERATION, 4, 0);
    xl430_set(u->table, XL430_ADDR_PROFILE_VELOCITY, 4, 0);
    xl430_set(u->table, XL430_ADDR_GOAL_PWM, 2, get_u(u, XL430_ADDR_PWM_LIMIT, 2));
    if (mode_of(u) == XL430_MODE_POSITION)
        servo_unit_fold(u);
    else
        hold_here(u);
}

/* Does the span (after indirect resolution) touch address a? */
static int touches(const uint8_t *table, uint16_t addr, uint16_t len, uint16_t a)
{
    for (uint16_t j = 0; j < len; j++)
        if (xl430_resolve(table, (uint16_t)(addr + j)) == a)
            return 1;
    return 0;
}

xl430_error servo_unit_apply(servo_bus *b, servo_unit *u, uint16_t addr, const uint8_t *data,
                             uint16_t len, unsigned flags)
{
    (void)b;
    xl430_error e = xl430_check_write(u->table, addr, data, len, flags);
    if (e != XL430_OK)
        return e;
    /* Which side effects does the span trigger? (resolve before the write changes slots) */
    int t_goal = touches(u->table, addr, len, XL430_ADDR_GOAL_POSITION) ||
                 touches(u->table, addr, len, XL430_ADDR_GOAL_VELOCITY) ||
                 touches(u->table, addr, len, XL430_ADDR_GOAL_PWM);
    int t_pos_goal = touches(u->table, addr, len, XL430_ADDR_GOAL_POSITION);
    int t_torque = touches(u->table, addr, len, XL430_ADDR_TORQUE_ENABLE);
    int t_mode = touches(u->table, addr, len, XL430_ADDR_OPERATING_MODE);
    uint8_t torque_before = u->table[XL430_ADDR_TORQUE_ENABLE];
    uint8_t mode_before = mode_of(u);
    uint8_t drive_before = u->table[XL430_ADDR_DRIVE_MODE];
    uint8_t torque_req = torque_before;
    if (t_torque) {
        for (uint16_t j = 0; j < len; j++)
            if (xl430_resolve(u->table, (uint16_t)(addr + j)) == XL430_ADDR_TORQUE_ENABLE)
                torque_req = data[j];
        /* After a shutdown only a reboot clears the error [choice: Result Fail]. */
        if (torque_req && !torque_before &&
            (u->table[XL430_ADDR_HARDWARE_ERROR_STATUS] & u->table[XL430_ADDR_SHUTDOWN]))
            return XL430_ERR_RESULT_FAIL;
    }
    (void)xl430_write(u->table, addr, data, len, flags);
    if ((u->table[XL430_ADDR_DRIVE_MODE] ^ drive_before) & XL430_DRIVE_REVERSE)
        hold_here(u); /* reverse flipped (torque is off): the trajectory follows the new frame */
    if (t_mode && mode_of(u) != mode_before)
        mode_changed(u);
    if (t_torque && torque_req && !torque_before)
        torque_on(u);
    if (t_torque && !torque_req && torque_before) {
        u->pwm = 0;
        hold_here(u);
    }
    /* Torque on by goal update (Drive Mode bit 3): the new goal is kept. */
    if (t_goal && !u->table[XL430_ADDR_TORQUE_ENABLE] &&
        (u->table[XL430_ADDR_DRIVE_MODE] & XL430_DRIVE_TORQUE_ON_GOAL) &&
        !(u->table[XL430_ADDR_HARDWARE_ERROR_STATUS] & u->table[XL430_ADDR_SHUTDOWN])) {
        uint8_t goal[4];
        memcpy(goal, &u->table[XL430_ADDR_GOAL_POSITION], 4);
        u->table[XL430_ADDR_TORQUE_ENABLE] = 1;
        torque_on(u);
        memcpy(&u->table[XL430_ADDR_GOAL_POSITION], goal, 4);
    }
    if (t_pos_goal && u->table[XL430_ADDR_TORQUE_ENABLE] && position_mode(u))
        u->goal_pending = 1;
    return XL430_OK;
}

/* ---- Boot ---- */
void servo_unit_boot(servo_bus *b, servo_unit *u, uint64_t now_us)
{
    xl430_table_reset_ram(u->table);
    u->table[XL430_ADDR_BACKUP_READY] = (uint8_t)(u->has_backup ? 1 : 0);
    /* Startup Configuration bit 1: restore the RAM part of the backup. */
    if ((u->table[XL430_ADDR_STARTUP_CONFIGURATION] & 0x02u) && u->has_backup) {
        static const uint16_t spans[][2] = { { 76, 16 }, { 108, 8 }, { 168, 56 }, { 578, 56 } };
        for (size_t i = 0; i < sizeof spans / sizeof spans[0]; i++)
            memcpy(&u->table[spans[i][0]], &u->backup[spans[i][0]], spans[i][1]);
    }
    u->boot_at_us = now_us;
    u->silent_until_us = now_us + b->plant.boot_us;
    u->last_inst_us = now_us;
    u->reg_len = 0;
    u->pwm = 0;
    u->motor_nm = 0;
    u->overload_ms = 0;
    servo_unit_fold(u); /* at power-up the position is within one turn */
    xl430_set(u->table, XL430_ADDR_GOAL_POSITION, 4,
              (uint32_t)round_i32(u->traj_pos + offset_of(u)));
    if (u->table[XL430_ADDR_STARTUP_CONFIGURATION] & 0x01u) {
        u->table[XL430_ADDR_TORQUE_ENABLE] = 1;
        torque_on(u);
    }
    servo_unit_publish(b, u);
}

/* ---- Publishing present values ---- */
void servo_unit_publish(const servo_bus *b, servo_unit *u)
{
    double d = dir_of(u), off = offset_of(u);
    double ts = tau_stall(&b->plant);
    double pres = present_m(u);
    xl430_set(u->table, XL430_ADDR_PRESENT_POSITION, 4, (uint32_t)round_i32(pres + off));
    xl430_set(u->table, XL430_ADDR_PRESENT_VELOCITY, 4, (uint32_t)round_i32(d * u->vel * 64.0));
    xl430_set(u->table, XL430_ADDR_PRESENT_PWM, 2, (uint32_t)round_i32(u->pwm));
    double load = clampd(1000.0 * d * u->motor_nm / ts, -1000, 1000);
    xl430_set(u->table, XL430_ADDR_PRESENT_LOAD, 2, (uint32_t)round_i32(load));
    xl430_set(u->table, XL430_ADDR_VELOCITY_TRAJECTORY, 4, (uint32_t)round_i32(u->traj_vel * 64.0));
    xl430_set(u->table, XL430_ADDR_POSITION_TRAJECTORY, 4, (uint32_t)round_i32(u->traj_pos + off));
    xl430_set(u->table, XL430_ADDR_PRESENT_INPUT_VOLTAGE, 2,
              (uint32_t)round_i32(b->plant.supply_v * 10.0));
    xl430_set(u->table, XL430_ADDR_PRESENT_TEMPERATURE, 1,
              (uint32_t)clampd(floor(u->temp_c + 0.5), 0, 255));
    uint64_t ms = (b->now_us - u->boot_at_us) / 1000u;
    xl430_set(u->table, XL430_ADDR_REALTIME_TICK, 2, (uint32_t)(ms % 32768u));
    /* Moving and Moving Status (docs/protocol.md section 3.3). In-position window: Moving Threshold
     * taken in pulses [choice]; following error: |trajectory - present| > 256 pulses [choice]. */
    double vel_units = fabs(u->vel) * 64.0;
    double thr = (double)get_u(u, XL430_ADDR_MOVING_THRESHOLD, 4);
    int moving = vel_units > thr || u->profile_running;
    u->table[XL430_ADDR_MOVING] = (uint8_t)(moving ? 1 : 0);
    uint8_t ms_bits = (uint8_t)((u->profile_type & 3u) << XL430_MOVING_TYPE_SHIFT);
    if (u->profile_running)
        ms_bits |= XL430_MOVING_PROFILE;
    if (position_mode(u) && u->table[XL430_ADDR_TORQUE_ENABLE]) {
        if (fabs(goal_m(u) - pres) <= thr && !u->profile_running)
            ms_bits |= XL430_MOVING_IN_POSITION;
        if (fabs(u->traj_pos - pres) > 256.0)
            ms_bits |= XL430_MOVING_FOLLOWING;
    }
    u->table[XL430_ADDR_MOVING_STATUS] = ms_bits;
}

/* ---- The 1 ms tick ---- */
/* Controller output (register frame, PWM units) for the present mode. */
static double control(servo_unit *u)
{
    uint8_t mode = mode_of(u);
    if (mode == XL430_MODE_PWM)
        return (double)get_s(u, XL430_ADDR_GOAL_PWM, 2);
    double d = dir_of(u);
    if (mode == XL430_MODE_VELOCITY) {
        /* PI on velocity in velocity units: KVP = reg/128, KVI = reg/65536 per ms. */
        double kvp = get_u(u, XL430_ADDR_VELOCITY_P_GAIN, 2) / 128.0;
        double kvi = get_u(u, XL430_ADDR_VELOCITY_I_GAIN, 2) / 65536.0;
        double ev = (u->traj_vel - d * u->vel) * 64.0;
        u->integ += ev;
        if (kvi > 0)
            u->integ = clampd(u->integ, -885.0 / kvi, 885.0 / kvi);
        return kvp * ev + kvi * u->integ;
    }
    /* Position modes: PID on the trajectory plus velocity/acceleration feedforward (pulses,
     * pulses/ms, pulses/ms^2; docs/protocol.md section 4.3). */
    double kpp = get_u(u, XL430_ADDR_POSITION_P_GAIN, 2) / 128.0;
    double kpi = get_u(u, XL430_ADDR_POSITION_I_GAIN, 2) / 65536.0;
    double kpd = get_u(u, XL430_ADDR_POSITION_D_GAIN, 2) / 16.0;
    double ff1 = get_u(u, XL430_ADDR_FEEDFORWARD_1ST_GAIN, 2) / 4.0;
    double ff2 = get_u(u, XL430_ADDR_FEEDFORWARD_2ND_GAIN, 2) / 4.0;
    double e = u->traj_pos - present_m(u);
    double ed = u->traj_vel - d * u->vel;
    u->integ += e;
    if (kpi > 0)
        u->integ = clampd(u->integ, -885.0 / kpi, 885.0 / kpi); /* anti-windup */
    return kpp * e + kpd * ed + kpi * u->integ + ff1 * u->traj_vel + ff2 * u->traj_acc;
}

/* Advance the trajectory by one tick. */
static void step_trajectory(servo_bus *b, servo_unit *u)
{
    uint8_t mode = mode_of(u);
    if (mode == XL430_MODE_VELOCITY) {
        /* Ramp toward Goal Velocity at Profile Acceleration/64 velocity units per ms. */
        double gv = (double)get_s(u, XL430_ADDR_GOAL_VELOCITY, 4) / 64.0;
        double A = (double)get_u(u, XL430_ADDR_PROFILE_ACCELERATION, 4) / 4096.0;
        double dv = gv - u->traj_vel;
        if (A == 0 || fabs(dv) <= A)
            u->traj_vel = gv, u->traj_acc = 0;
        else
            u->traj_acc = dv > 0 ? A : -A, u->traj_vel += u->traj_acc;
        u->profile_running = u->traj_vel != gv;
        u->profile_type = A == 0 ? 0 : 1;
        u->traj_pos = present_m(u);
        return;
    }
    if (mode == XL430_MODE_PWM) {
        hold_here(u);
        return;
    }
    if (u->goal_pending)
        plan_profile(b, u);
    if (u->profile_running) {
        u->prof_t += 1.0;
        eval_traj(u);
    }
}

/* Integrate the motor over dt ms exactly (linear torque-speed line, constant inputs). */
static void step_plant(const servo_plant *p, servo_unit *u, double pwm_shaft, double dt)
{
    double wnl = omega_nl(p), ts = tau_stall(p), T = p->time_constant_s * 1000.0;
    double w_inf = wnl * (pwm_shaft / 885.0 + u->ext_nm / ts);
    double e = exp(-dt / T);
    double w0 = u->vel;
    u->vel = w_inf + (w0 - w_inf) * e;
    u->pos += w_inf * dt + (w0 - w_inf) * T * (1.0 - e);
    u->motor_nm = ts * (pwm_shaft / 885.0 - u->vel / wnl);
}

void servo_unit_tick(servo_bus *b, servo_unit *u, uint64_t now_us)
{
    const servo_plant *p = &b->plant;
    int torque = u->table[XL430_ADDR_TORQUE_ENABLE] != 0;
    /* Bus watchdog (active with torque on): trip after value x 20 ms without an instruction. */
    uint8_t wd = u->table[XL430_ADDR_BUS_WATCHDOG];
    if (torque && wd >= 1 && wd <= 127 && now_us - u->last_inst_us > (uint64_t)wd * 20000u) {
        u->table[XL430_ADDR_BUS_WATCHDOG] = XL430_BUS_WATCHDOG_TRIPPED;
        xl430_set(u->table, XL430_ADDR_PROFILE_ACCELERATION, 4, 0);
        xl430_set(u->table, XL430_ADDR_PROFILE_VELOCITY, 4, 0);
        if (mode_of(u) == XL430_MODE_VELOCITY)
            xl430_set(u->table, XL430_ADDR_GOAL_VELOCITY, 4, 0), u->traj_vel = 0;
        else if (mode_of(u) == XL430_MODE_PWM)
            xl430_set(u->table, XL430_ADDR_GOAL_PWM, 2, 0);
        else
            hold_here(u);
    }
    double pwm = 0;
    if (torque) {
        step_trajectory(b, u);
        pwm = control(u);
        double lim = fabs((double)get_s(u, XL430_ADDR_GOAL_PWM, 2));
        double plim = (double)get_u(u, XL430_ADDR_PWM_LIMIT, 2);
        lim = lim < plim ? lim : plim;
        pwm = clampd(pwm, -lim, lim);
    } else {
        hold_here(u);
    }
    double d = dir_of(u);
    if (p->ideal && torque && mode_of(u) != XL430_MODE_PWM) {
        /* Ideal plant: the shaft is exactly on the trajectory, the motor holds the load. */
        if (mode_of(u) == XL430_MODE_VELOCITY)
            u->pos += d * u->traj_vel;
        else
            u->pos = d * u->traj_pos;
        u->vel = d * u->traj_vel;
        u->motor_nm = -u->ext_nm;
        pwm = clampd(d * 885.0 * (u->motor_nm / tau_stall(p) + u->vel / omega_nl(p)), -885, 885);
        if (mode_of(u) == XL430_MODE_VELOCITY)
            u->traj_pos = present_m(u);
    } else {
        step_plant(p, u, d * pwm, 1.0);
    }
    u->pwm = pwm;
    /* Temperature: first order toward ambient + rise (PWM fraction)^2. */
    double f = pwm / 885.0;
    u->temp_c += (p->ambient_c + p->thermal_rise_c * f * f - u->temp_c) *
                 (1.0 - exp(-0.001 / p->thermal_tau_s));
    /* Hardware errors. */
    double v10 = p->supply_v * 10.0;
    if (v10 > (double)get_u(u, XL430_ADDR_MAX_VOLTAGE_LIMIT, 2) ||
        v10 < (double)get_u(u, XL430_ADDR_MIN_VOLTAGE_LIMIT, 2))
        servo_unit_hw_error(u, XL430_HW_INPUT_VOLTAGE);
    if (u->temp_c > (double)u->table[XL430_ADDR_TEMPERATURE_LIMIT])
        servo_unit_hw_error(u, XL430_HW_OVERHEATING);
    if (fabs(u->motor_nm) >= 0.95 * tau_stall(p) && torque)
        u->overload_ms += 1.0;
    else
        u->overload_ms = 0;
    if (u->overload_ms >= p->overload_s * 1000.0)
        servo_unit_hw_error(u, XL430_HW_OVERLOAD);
    servo_unit_publish(b, u);
}

/* ---- Public per-unit API ---- */
void servo_unit_set_load(servo_unit *u, double torque_nm)
{
    u->ext_nm = torque_nm;
}

double servo_unit_shaft_angle(const servo_unit *u)
{
    return (u->pos - XL430_POSITION_CENTRE) * XL430_RAD_PER_TICK;
}

double servo_unit_shaft_rate(const servo_unit *u)
{
    return u->vel * 1000.0 * XL430_RAD_PER_TICK;
}

double servo_unit_motor_torque(const servo_unit *u)
{
    return u->motor_nm;
}

int32_t servo_unit_read_value(const servo_unit *u, uint16_t addr, unsigned size)
{
    const xl430_item *it = xl430_item_at(addr);
    if (it && it->is_signed)
        return xl430_get_signed(u->table, addr, size);
    return (int32_t)xl430_get(u->table, addr, size);
}
