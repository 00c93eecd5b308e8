/* test_servo_motion.c: the virtual XL430's motion on the virtual clock. Profiles against the
 * closed forms of docs/protocol.md section 4.2 (velocity-based trapezoid, triangle, rectangle,
 * step; time- based), the plant's steady states against the linear motor line solved by hand
 * (no-load error, load error KPP e = 885 tau/tau_stall, PWM-mode speed), the ideal plant, velocity
 * mode, and the control-table side effects (mode change, watchdog, overload shutdown, fold,
 * reverse). */
#include "servo.h"
#include "test.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static servo_bus bus;
static uint64_t now;

static void run_ms(double ms)
{
    now += (uint64_t)(ms * 1000.0);
    servo_bus_advance(&bus, now);
}

static int32_t rd(servo_unit *u, uint16_t addr, unsigned size)
{
    return servo_unit_read_value(u, addr, size);
}

static servo_unit *setup(int ideal)
{
    servo_plant p;
    servo_plant_default(&p);
    p.ideal = ideal;
    servo_bus_init(&bus, &p, NULL);
    now = 0;
    servo_unit *u = servo_bus_add(&bus, 1, 3);
    run_ms(1);
    return u;
}

/* Closed-form trapezoid/triangle from rest (docs/protocol.md section 4.2), distance D > 0, vm
 * pulse/ms, a pulse/ms^2: position at t ms. */
static double trap_pos(double D, double vm, double a, double t)
{
    double t1 = vm / a;
    if (D < vm * t1) { /* triangle */
        double th = sqrt(D / a);
        if (t < th)
            return 0.5 * a * t * t;
        double tt = 2 * th;
        return t >= tt ? D : D - 0.5 * a * (tt - t) * (tt - t);
    }
    double t2 = D / vm, t3 = t2 + t1;
    if (t < t1)
        return 0.5 * a * t * t;
    if (t < t2)
        return 0.5 * vm * t1 + vm * (t - t1);
    return t >= t3 ? D : D - 0.5 * a * (t3 - t) * (t3 - t);
}

/* Write goal and follow the trajectory registers tick by tick; compare with the closed form
 * within one tick of motion; return the tick at which the profile bit clears. */
static int follow(servo_unit *u, int32_t start, int32_t D, double vm, double a, int type)
{
    CHECK_EQ(servo_unit_write_value(&bus, u, XL430_ADDR_GOAL_POSITION, 4, start + D), XL430_OK);
    int end_tick = -1;
    double worst = 0;
    for (int k = 1; k < 20000; k++) {
        run_ms(1);
        double want = a > 0 ? trap_pos(D, vm, a, k) : fmin(vm * k, D);
        double got = rd(u, XL430_ADDR_POSITION_TRAJECTORY, 4) - start;
        worst = fmax(worst, fabs(got - want));
        if (k == 2)
            CHECK_EQ((u->table[XL430_ADDR_MOVING_STATUS] >> 4) & 3, type);
        if (!(u->table[XL430_ADDR_MOVING_STATUS] & XL430_MOVING_PROFILE)) {
            end_tick = k;
            break;
        }
    }
    CHECK(worst <= vm + 0.5); /* within one tick of motion (and rounding) */
    return end_tick;
}

static void test_velocity_profiles(void)
{
    servo_unit *u = setup(0);
    servo_unit_write_value(&bus, u, XL430_ADDR_TORQUE_ENABLE, 1, 1);
    run_ms(1);
    int32_t start = rd(u, XL430_ADDR_PRESENT_POSITION, 4);
    CHECK_EQ(start, 2048);
    /* Trapezoid: V = 100 (1.5625 pulse/ms), A = 10 (1/409.6 pulse/ms^2): t1 = 64 V / A = 640 ms,
     * D = 1500 >= vm t1 = 1000, t3 = D/vm + t1 = 960 + 640 = 1600 ms. */
    servo_unit_write_value(&bus, u, XL430_ADDR_PROFILE_VELOCITY, 4, 100);
    servo_unit_write_value(&bus, u, XL430_ADDR_PROFILE_ACCELERATION, 4, 10);
    int end = follow(u, start, 1500, 100 / 64.0, 10 / 4096.0, 3);
    CHECK(abs(end - 1600) <= 1);
    run_ms(2000);
    start = rd(u, XL430_ADDR_POSITION_TRAJECTORY, 4);
    CHECK_EQ(start, 3548);
    /* Triangle: D = 500 < 1000: total 2 sqrt(D/a) = 2 sqrt(204800) = 905.1 ms. */
    end = follow(u, start, -500, 100 / 64.0, 10 / 4096.0, 2);
    (void)end;
    /* (downward: compare the magnitude) */
    run_ms(2000);
    start = rd(u, XL430_ADDR_POSITION_TRAJECTORY, 4);
    CHECK_EQ(start, 3048);
    servo_unit_write_value(&bus, u, XL430_ADDR_PROFILE_ACCELERATION, 4, 10);
    end = follow(u, start, 500, 100 / 64.0, 10 / 4096.0, 2);
    CHECK(fabs(end - 2 * sqrt(500 / (10 / 4096.0))) <= 1.0);
    run_ms(1000);
    /* Rectangle: A = 0, V = 64 (1 pulse/ms): D = 300 in 300 ms. */
    start = rd(u, XL430_ADDR_POSITION_TRAJECTORY, 4);
    servo_unit_write_value(&bus, u, XL430_ADDR_PROFILE_ACCELERATION, 4, 0);
    servo_unit_write_value(&bus, u, XL430_ADDR_PROFILE_VELOCITY, 4, 64);
    end = follow(u, start, 300, 1.0, 0, 1);
    CHECK(abs(end - 300) <= 1);
    /* Step: V = 0: the trajectory is at the goal at the first tick. */
    run_ms(1000);
    start = rd(u, XL430_ADDR_POSITION_TRAJECTORY, 4);
    servo_unit_write_value(&bus, u, XL430_ADDR_PROFILE_VELOCITY, 4, 0);
    servo_unit_write_value(&bus, u, XL430_ADDR_GOAL_POSITION, 4, start - 200);
    run_ms(1);
    CHECK_EQ(rd(u, XL430_ADDR_POSITION_TRAJECTORY, 4), start - 200);
    CHECK_EQ((u->table[XL430_ADDR_MOVING_STATUS] >> 4) & 3, 0);
}

/* A new goal while moving: the velocity trajectory carries on (no jump larger than one tick of
 * acceleration), also when the new goal lies behind. */
static void test_velocity_override(void)
{
    servo_unit *u = setup(0);
    servo_unit_write_value(&bus, u, XL430_ADDR_TORQUE_ENABLE, 1, 1);
    servo_unit_write_value(&bus, u, XL430_ADDR_PROFILE_VELOCITY, 4, 200);
    servo_unit_write_value(&bus, u, XL430_ADDR_PROFILE_ACCELERATION, 4, 20);
    CHECK_EQ(servo_unit_write_value(&bus, u, XL430_ADDR_GOAL_POSITION, 4, 3500), XL430_OK);
    run_ms(400);                  /* still accelerating: t1 = 64 x 200 / 20 = 640 ms */
    double a_units = 20.0 / 64.0; /* velocity units per ms */
    int32_t goals[3] = { 4000, 1000, 2500 };
    double worst = 0;
    for (int g = 0; g < 3; g++) {
        CHECK_EQ(servo_unit_write_value(&bus, u, XL430_ADDR_GOAL_POSITION, 4, goals[g]), XL430_OK);
        int32_t prev = rd(u, XL430_ADDR_VELOCITY_TRAJECTORY, 4);
        for (int k = 0; k < 700; k++) {
            run_ms(1);
            int32_t v = rd(u, XL430_ADDR_VELOCITY_TRAJECTORY, 4);
            worst = fmax(worst, fabs((double)(v - prev)));
            prev = v;
        }
    }
    CHECK(worst <= a_units + 1.0);
    run_ms(5000);
    CHECK_EQ(rd(u, XL430_ADDR_POSITION_TRAJECTORY, 4), 2500);
    CHECK(abs(rd(u, XL430_ADDR_PRESENT_POSITION, 4) - 2500) <= 1);
}

static void test_time_based(void)
{
    servo_unit *u = setup(0);
    servo_unit_write_value(&bus, u, XL430_ADDR_DRIVE_MODE, 1, XL430_DRIVE_TIME_BASED);
    servo_unit_write_value(&bus, u, XL430_ADDR_TORQUE_ENABLE, 1, 1);
    /* t3 = 1000 ms, t1 = 300 ms, D = 1400: peak D/(t3 - t1) = 2 pulse/ms, a = 2/300. */
    servo_unit_write_value(&bus, u, XL430_ADDR_PROFILE_VELOCITY, 4, 1000);
    servo_unit_write_value(&bus, u, XL430_ADDR_PROFILE_ACCELERATION, 4, 300);
    run_ms(1);
    int32_t start = rd(u, XL430_ADDR_PRESENT_POSITION, 4);
    servo_unit_write_value(&bus, u, XL430_ADDR_GOAL_POSITION, 4, start + 1400);
    run_ms(300);
    CHECK_NEAR(rd(u, XL430_ADDR_POSITION_TRAJECTORY, 4) - start, 0.5 * 2.0 * 300, 2.5);
    CHECK_NEAR(rd(u, XL430_ADDR_VELOCITY_TRAJECTORY, 4), 2.0 * 64, 1);
    run_ms(400);
    CHECK_NEAR(rd(u, XL430_ADDR_POSITION_TRAJECTORY, 4) - start, 1400 - 300, 2.5);
    run_ms(299);
    CHECK(u->table[XL430_ADDR_MOVING_STATUS] & XL430_MOVING_PROFILE);
    run_ms(2);
    CHECK(!(u->table[XL430_ADDR_MOVING_STATUS] & XL430_MOVING_PROFILE));
    CHECK_EQ(rd(u, XL430_ADDR_POSITION_TRAJECTORY, 4) - start, 1400);
}

/* Trajectory minus present position 0.7 s into a cruise at 100 units, under a load. */
static double lag_at_cruise(double load)
{
    servo_unit *u = setup(0);
    servo_unit_write_value(&bus, u, XL430_ADDR_TORQUE_ENABLE, 1, 1);
    servo_unit_write_value(&bus, u, XL430_ADDR_PROFILE_VELOCITY, 4, 100);
    servo_unit_write_value(&bus, u, XL430_ADDR_PROFILE_ACCELERATION, 4, 40);
    servo_unit_set_load(u, load);
    run_ms(3000);
    CHECK_EQ(servo_unit_write_value(&bus, u, XL430_ADDR_GOAL_POSITION, 4, 2048 + 1500), XL430_OK);
    run_ms(700); /* t1 = 64 V / A = 160 ms, cruise until D / vm = 960 ms */
    CHECK_NEAR(rd(u, XL430_ADDR_VELOCITY_TRAJECTORY, 4), 100, 0);
    return (double)(rd(u, XL430_ADDR_POSITION_TRAJECTORY, 4) -
                    rd(u, XL430_ADDR_PRESENT_POSITION, 4));
}

static void test_plant(void)
{
    /* No load: a goal step settles with less than one pulse of error. */
    servo_unit *u = setup(0);
    servo_unit_write_value(&bus, u, XL430_ADDR_TORQUE_ENABLE, 1, 1);
    servo_unit_write_value(&bus, u, XL430_ADDR_PROFILE_VELOCITY, 4, 200);
    servo_unit_write_value(&bus, u, XL430_ADDR_PROFILE_ACCELERATION, 4, 50);
    CHECK_EQ(servo_unit_write_value(&bus, u, XL430_ADDR_GOAL_POSITION, 4, 3000), XL430_OK);
    run_ms(500);
    CHECK(u->table[XL430_ADDR_MOVING] == 1);
    run_ms(4000);
    CHECK_EQ(rd(u, XL430_ADDR_PRESENT_POSITION, 4), 3000);
    CHECK(fabs(u->pos - 3000) < 1.0);
    CHECK(u->table[XL430_ADDR_MOVING_STATUS] & XL430_MOVING_IN_POSITION);
    CHECK_EQ(u->table[XL430_ADDR_MOVING], 0);
    CHECK_EQ(rd(u, XL430_ADDR_PRESENT_LOAD, 2), 0);
    /* Load: steady state of the motor line at rest, tau_m = tau_stall pwm/885 = -tau_ext, and
     * P control pwm = KPP e (KPP = 640/128 = 5): e = 885 (tau/1.5)/5 pulses; Present Load
     * 1000 tau/1.5. Two loads: the error grows with the load. */
    double taus[2] = { 0.3, 0.6 }, errs[2];
    for (int i = 0; i < 2; i++) {
        servo_unit_set_load(u, -taus[i]); /* clockwise, against a CCW-positive motor */
        run_ms(5000);
        errs[i] = 3000 - rd(u, XL430_ADDR_PRESENT_POSITION, 4);
        CHECK_NEAR(errs[i], 885.0 * (taus[i] / 1.5) / 5.0, 1.0);
        CHECK_NEAR(rd(u, XL430_ADDR_PRESENT_LOAD, 2), 1000.0 * taus[i] / 1.5, 1.0);
        CHECK_NEAR(rd(u, XL430_ADDR_PRESENT_PWM, 2), 885.0 * taus[i] / 1.5, 1.0);
        CHECK_NEAR(servo_unit_motor_torque(u), taus[i], 1e-3);
    }
    CHECK(errs[1] > errs[0]);
    /* Position I gain removes the load error. */
    servo_unit_write_value(&bus, u, XL430_ADDR_POSITION_I_GAIN, 2, 2000);
    run_ms(20000);
    CHECK(abs(3000 - rd(u, XL430_ADDR_PRESENT_POSITION, 4)) <= 1);
    /* While moving, the tracking error grows with a load against the motion. */
    double e0 = lag_at_cruise(0.0), e1 = lag_at_cruise(-0.4);
    CHECK(e0 > 0);
    CHECK_NEAR(e1 - e0, 885.0 * (0.4 / 1.5) / 5.0, 2.0); /* the same extra P error as at rest */
    u = setup(0);
    /* PWM mode: no-load speed scales with duty: 442/885 of 61 rpm. */
    servo_unit_set_load(u, 0);
    servo_unit_write_value(&bus, u, XL430_ADDR_TORQUE_ENABLE, 1, 0);
    servo_unit_write_value(&bus, u, XL430_ADDR_OPERATING_MODE, 1, XL430_MODE_PWM);
    CHECK_EQ(rd(u, XL430_ADDR_GOAL_PWM, 2), 885);
    servo_unit_write_value(&bus, u, XL430_ADDR_TORQUE_ENABLE, 1, 1);
    servo_unit_write_value(&bus, u, XL430_ADDR_GOAL_PWM, 2, 442);
    run_ms(500);
    double rpm = rd(u, XL430_ADDR_PRESENT_VELOCITY, 4) * XL430_VELOCITY_UNIT_RPM;
    CHECK_NEAR(rpm, 61.0 * 442 / 885, 0.3);
    CHECK_NEAR(servo_unit_shaft_rate(u) * 60 / (2 * XL430_PI), 61.0 * 442 / 885, 0.01);
}

static void test_ideal_and_velocity(void)
{
    servo_unit *u = setup(1);
    servo_unit_write_value(&bus, u, XL430_ADDR_TORQUE_ENABLE, 1, 1);
    servo_unit_write_value(&bus, u, XL430_ADDR_PROFILE_VELOCITY, 4, 150);
    servo_unit_write_value(&bus, u, XL430_ADDR_PROFILE_ACCELERATION, 4, 30);
    servo_unit_write_value(&bus, u, XL430_ADDR_GOAL_POSITION, 4, 100);
    servo_unit_set_load(u, 0.5);
    int bad = 0;
    for (int k = 0; k < 3000; k++) {
        run_ms(1);
        bad += rd(u, XL430_ADDR_PRESENT_POSITION, 4) != rd(u, XL430_ADDR_POSITION_TRAJECTORY, 4);
    }
    CHECK_EQ(bad, 0);
    CHECK_EQ(rd(u, XL430_ADDR_PRESENT_POSITION, 4), 100);
    CHECK_NEAR(rd(u, XL430_ADDR_PRESENT_LOAD, 2), -1000 * 0.5 / 1.5, 1);
    CHECK_NEAR(servo_unit_shaft_angle(u), xl430_ticks_to_rad(100), 1e-12);
    /* Velocity mode: t1 = 64 GV / A = 64 100 / 50 = 128 ms to reach 100 units. */
    u = setup(0);
    servo_unit_write_value(&bus, u, XL430_ADDR_OPERATING_MODE, 1, XL430_MODE_VELOCITY);
    servo_unit_write_value(&bus, u, XL430_ADDR_TORQUE_ENABLE, 1, 1);
    servo_unit_write_value(&bus, u, XL430_ADDR_PROFILE_ACCELERATION, 4, 50);
    servo_unit_write_value(&bus, u, XL430_ADDR_GOAL_VELOCITY, 4, 100);
    run_ms(64);
    CHECK_NEAR(rd(u, XL430_ADDR_VELOCITY_TRAJECTORY, 4), 50, 1);
    run_ms(65);
    CHECK_EQ(rd(u, XL430_ADDR_VELOCITY_TRAJECTORY, 4), 100);
    run_ms(8000);
    CHECK_NEAR(rd(u, XL430_ADDR_PRESENT_VELOCITY, 4), 100, 1);
    CHECK_EQ(servo_unit_write_value(&bus, u, XL430_ADDR_GOAL_VELOCITY, 4, 300),
             XL430_ERR_DATA_LIMIT);
}

static void test_side_effects(void)
{
    servo_unit *u = setup(0);
    /* Mode change: gains back to defaults, profile 0, Goal PWM = PWM Limit. */
    servo_unit_write_value(&bus, u, XL430_ADDR_POSITION_P_GAIN, 2, 900);
    servo_unit_write_value(&bus, u, XL430_ADDR_PROFILE_VELOCITY, 4, 77);
    servo_unit_write_value(&bus, u, XL430_ADDR_PWM_LIMIT, 2, 600);
    servo_unit_write_value(&bus, u, XL430_ADDR_GOAL_PWM, 2, 100);
    servo_unit_write_value(&bus, u, XL430_ADDR_OPERATING_MODE, 1, XL430_MODE_EXTENDED);
    CHECK_EQ(rd(u, XL430_ADDR_POSITION_P_GAIN, 2), 640);
    CHECK_EQ(rd(u, XL430_ADDR_PROFILE_VELOCITY, 4), 0);
    CHECK_EQ(rd(u, XL430_ADDR_GOAL_PWM, 2), 600);
    servo_unit_write_value(&bus, u, XL430_ADDR_PWM_LIMIT, 2, 885);
    /* Extended mode: two turns and a bit; back to position mode folds into one turn. */
    servo_unit_write_value(&bus, u, XL430_ADDR_TORQUE_ENABLE, 1, 1);
    servo_unit_write_value(&bus, u, XL430_ADDR_PROFILE_VELOCITY, 4, 250);
    servo_unit_write_value(&bus, u, XL430_ADDR_PROFILE_ACCELERATION, 4, 100);
    servo_unit_write_value(&bus, u, XL430_ADDR_GOAL_POSITION, 4, 2048 + 2 * 4096 + 100);
    run_ms(8000);
    CHECK_NEAR(rd(u, XL430_ADDR_PRESENT_POSITION, 4), 2048 + 2 * 4096 + 100, 1);
    servo_unit_write_value(&bus, u, XL430_ADDR_TORQUE_ENABLE, 1, 0);
    servo_unit_write_value(&bus, u, XL430_ADDR_OPERATING_MODE, 1, XL430_MODE_POSITION);
    run_ms(1);
    CHECK_NEAR(rd(u, XL430_ADDR_PRESENT_POSITION, 4), 2148, 1);
    /* Homing offset shifts Present Position. */
    servo_unit_write_value(&bus, u, XL430_ADDR_HOMING_OFFSET, 4, 500);
    run_ms(1);
    CHECK_NEAR(rd(u, XL430_ADDR_PRESENT_POSITION, 4), 2648, 1);
    servo_unit_write_value(&bus, u, XL430_ADDR_HOMING_OFFSET, 4, 0);
    /* Reverse: Present Position flips sign (torque off counts continuously). */
    double shaft = u->pos;
    servo_unit_write_value(&bus, u, XL430_ADDR_DRIVE_MODE, 1, XL430_DRIVE_REVERSE);
    run_ms(1);
    CHECK_NEAR(rd(u, XL430_ADDR_PRESENT_POSITION, 4), -shaft, 1);
    servo_unit_write_value(&bus, u, XL430_ADDR_TORQUE_ENABLE, 1, 1); /* folds in mode 3 */
    run_ms(1);
    CHECK(rd(u, XL430_ADDR_PRESENT_POSITION, 4) >= 0 &&
          rd(u, XL430_ADDR_PRESENT_POSITION, 4) < 4096);
    servo_unit_write_value(&bus, u, XL430_ADDR_TORQUE_ENABLE, 1, 0);
    servo_unit_write_value(&bus, u, XL430_ADDR_DRIVE_MODE, 1, 0);
    /* Torque on by goal update. */
    servo_unit_write_value(&bus, u, XL430_ADDR_DRIVE_MODE, 1, XL430_DRIVE_TORQUE_ON_GOAL);
    CHECK_EQ(servo_unit_write_value(&bus, u, XL430_ADDR_GOAL_POSITION, 4, 1000), XL430_OK);
    CHECK_EQ(u->table[XL430_ADDR_TORQUE_ENABLE], 1);
    CHECK_EQ(rd(u, XL430_ADDR_GOAL_POSITION, 4), 1000);
    /* Bus watchdog: 5 x 20 ms without an instruction trips it. */
    servo_unit_write_value(&bus, u, XL430_ADDR_BUS_WATCHDOG, 1, 5);
    run_ms(99);
    CHECK_EQ(u->table[XL430_ADDR_BUS_WATCHDOG], 5);
    run_ms(3);
    CHECK_EQ(u->table[XL430_ADDR_BUS_WATCHDOG], 0xFF);
    CHECK_EQ(servo_unit_write_value(&bus, u, XL430_ADDR_GOAL_POSITION, 4, 1200),
             XL430_ERR_DATA_RANGE);
    CHECK_EQ(servo_unit_write_value(&bus, u, XL430_ADDR_BUS_WATCHDOG, 1, 0), XL430_OK);
    CHECK_EQ(servo_unit_write_value(&bus, u, XL430_ADDR_GOAL_POSITION, 4, 1200), XL430_OK);
    /* Overload: a load above stall torque holds the motor saturated; after 2 s the overload
     * bit is set and (Shutdown default 0x34 has 0x20) torque goes off. */
    servo_unit_set_load(u, -2.0);
    run_ms(1000);
    CHECK_EQ(u->table[XL430_ADDR_HARDWARE_ERROR_STATUS], 0);
    run_ms(3000);
    CHECK_EQ(u->table[XL430_ADDR_HARDWARE_ERROR_STATUS], XL430_HW_OVERLOAD);
    CHECK_EQ(u->table[XL430_ADDR_TORQUE_ENABLE], 0);
    /* Realtime tick counts milliseconds modulo 32768. */
    servo_unit *v = setup(0);
    run_ms(33000);
    CHECK_EQ(rd(v, XL430_ADDR_REALTIME_TICK, 2), (33000 + 1) % 32768);
    CHECK_EQ(rd(v, XL430_ADDR_PRESENT_INPUT_VOLTAGE, 2), 120);
    CHECK_EQ(rd(v, XL430_ADDR_PRESENT_TEMPERATURE, 1), 25);
}

int main(void)
{
    test_velocity_profiles();
    test_velocity_override();
    test_time_based();
    test_plant();
    test_ideal_and_velocity();
    test_side_effects();
    return test_summary();
}
