/* test_drive_lag.c: against the mock with a known plant, the measured waveform lags the command
 * by what the mock's controller and plant predict.
 *
 * Independent truth: the analytic frequency response of the mock's documented loop (sim/servo.h,
 * docs/protocol.md section 4.3), not a run of it. With Profile Velocity 0 (--servo-profile step)
 * the trajectory is the goal itself, so the loop is: PD in pulses and pulses/ms,
 *     pwm = KPP (g - p) - KPD v,   KPP = reg84/128, KPD = reg80/16,
 * into the first-order motor  T v' = (w_nl / 885) pwm - v  (T the mechanical time constant,
 * w_nl the no-load speed in pulses/ms), p' = v; so
 *     H(s) = c KPP / (T s^2 + (1 + c KPD) s + c KPP),  c = w_nl / 885.
 * On top, delays outside the loop: the goal is the profile sampled at each tick and held
 * (zero-order hold: dt/2); the rest is sub-millisecond timing: a goal acts from the start of
 * the 1 ms plant tick in which it arrives (early by its phase in the tick), Present Position is
 * that tick's (late by the same phase plus the read's byte times, ~0.3 ms), and the 1 ms hold of
 * the controller's output is inside the loop, where to first order in w it does not shift the
 * closed-loop phase. Budget: dt/2 + 0.5 ms, with +-1 ms of uncertainty: tolerance w x 1 ms +
 * 0.02 deg (0.09 deg at T = 5 s). (Observed: about 0.5 ms less than the budget's centre.)
 * Amplitude: |H| times the hold's sinc, to 0.3 %. Small amplitude (20 deg) keeps the PWM far
 * from saturation, so the loop is linear. No load on the shaft (--no-load). */
#include "drivetest.h"
#include "test.h"

#include "servo.h"

#include <complex.h>
#include <math.h>

static void run_case(double period, double amp_deg, double rate)
{
    char sets[3][64];
    snprintf(sets[0], sizeof sets[0], "actuation.period=%.17g", period);
    snprintf(sets[1], sizeof sets[1], "actuation.amplitude=%.17g", amp_deg * DT_PI / 180.0);
    snprintf(sets[2], sizeof sets[2], "actuation.ramp_periods=1");
    const char *sp[3] = { sets[0], sets[1], sets[2] };
    cJSON *tree = dt_scene(sp, 3);
    CHECK(tree != NULL);
    if (!tree)
        return;
    drive_opts o;
    drive_opts_default(&o);
    o.port = "mock:virtual";
    o.out_dir = dt_dir("lag");
    o.progress = 0;
    o.no_load = 1;
    o.rate_hz = rate;
    o.periods = 4; /* the fit takes periods 2..4, after the ramp and the loop's transient */
    o.servo_profile = "step";
    drive_result res;
    int rc = drive_run(&o, RIG, tree, &res);
    CHECK_EQ(rc, 0);
    cJSON *s = dt_summary(o.out_dir);
    CHECK(s != NULL);

    /* the loop's constants from the model's own defaults and control table */
    servo_plant pl;
    servo_plant_default(&pl);
    static servo_bus b;
    servo_bus_init(&b, &pl, NULL);
    servo_unit *u = servo_bus_add(&b, 1, 3);
    double kpp = servo_unit_read_value(u, XL430_ADDR_POSITION_P_GAIN, 2) / 128.0;
    double kpd = servo_unit_read_value(u, XL430_ADDR_POSITION_D_GAIN, 2) / 16.0;
    double wnl = pl.no_load_rpm / 60.0 * 4096.0 / 1000.0; /* pulses/ms */
    double T = pl.time_constant_s * 1000.0;               /* ms */
    double c = wnl / 885.0;
    double w = 2.0 * DT_PI / (period * 1000.0); /* rad/ms */
    double complex sj = I * w;
    double complex H = c * kpp / (T * sj * sj + (1.0 + c * kpd) * sj + c * kpp);
    double dt_ms = 1000.0 / rate;
    double delay_ms = dt_ms / 2.0 + 0.5;
    double tol = w * 1.0 * 180.0 / DT_PI + 0.02;
    double lag = -carg(H) * 180.0 / DT_PI + w * delay_ms * 180.0 / DT_PI;
    double x = w * dt_ms / 2.0;
    double ratio = cabs(H) * sin(x) / x;
    printf("T = %g s, A = %g deg, %g Hz: lag %.4f deg (analytic %.4f), amplitude ratio %.5f "
           "(analytic %.5f)\n",
           period, amp_deg, rate, dt_num(s, "metrics.phase_lag_deg"), lag,
           dt_num(s, "metrics.amplitude_ratio"), ratio);
    CHECK_NEAR(dt_num(s, "metrics.phase_lag_deg"), lag, tol);
    CHECK_NEAR(dt_num(s, "metrics.amplitude_ratio"), ratio, 0.003);
    CHECK_EQ(dt_num(s, "stats.bus_errors"), 0);
    CHECK_EQ(dt_num(s, "stats.late_ticks"), 0);
    cJSON_Delete(s);
    cJSON_Delete(tree);
}

int main(void)
{
    run_case(5.0, 20.0, 100.0);
    run_case(2.0, 10.0, 100.0);
    run_case(5.0, 20.0, 50.0);
    return test_summary();
}
