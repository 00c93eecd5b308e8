/* test_drive_faults.c: with the mock's fault injection on, cilium drive reports exactly the
 * faults the mock injected (its own counters are the truth), stops for the right reason, and
 * never leaves torque on where the servo can still be reached (the model's Torque Enable at the
 * end; for a dead line, the servo's bus watchdog is shown to have stopped it). */
#include "drivetest.h"
#include "test.h"

static cJSON *run_fault(const char *spec, const char *name, int *rc, drive_result *res)
{
    const char *sets[] = { "actuation.period=2" };
    cJSON *tree = dt_scene(sets, 1);
    drive_opts o;
    drive_opts_default(&o);
    o.port = "mock:virtual";
    o.out_dir = dt_dir(name);
    o.progress = 0;
    o.periods = 1;
    char err[200];
    if (spec && servo_fault_parse(spec, &o.faults, err, sizeof err)) {
        fprintf(stderr, "%s: %s\n", spec, err);
        cJSON_Delete(tree);
        return NULL;
    }
    *rc = drive_run(&o, RIG, tree, res);
    cJSON_Delete(tree);
    return dt_summary(o.out_dir);
}

/* The error list of the summary contains an entry with this error name. */
static int has_error(const cJSON *s, const char *name)
{
    const cJSON *e = cJSON_GetObjectItem(cJSON_GetObjectItem(s, "stats"), "errors");
    const cJSON *it;
    cJSON_ArrayForEach(it, e)
    {
        if (!strcmp(dt_str(it, "error"), name))
            return 1;
    }
    return 0;
}

int main(void)
{
    int rc;
    drive_result res;
    cJSON *s;

    /* no fault: the reference */
    s = run_fault(NULL, "none", &rc, &res);
    CHECK_EQ(rc, 0);
    CHECK(!strcmp(dt_str(s, "stopped_by"), "completed"));
    CHECK_EQ(dt_num(s, "stats.bus_errors"), 0);
    CHECK_EQ(dt_num(s, "stats.bus.timeouts"), 0);
    CHECK_EQ(res.model_torque_end, 0);
    CHECK_EQ(dt_num(s, "servo.torque_enable_end"), 0);
    cJSON_Delete(s);

    /* drop every 7th reply: each is one timeout, recovered by a retry; the run completes */
    s = run_fault("drop=7", "drop", &rc, &res);
    CHECK_EQ(rc, 0);
    CHECK(!strcmp(dt_str(s, "stopped_by"), "completed"));
    CHECK(dt_num(s, "stats.mock.dropped") > 10);
    CHECK_EQ(dt_num(s, "stats.bus.timeouts"), dt_num(s, "stats.mock.dropped"));
    CHECK_EQ(dt_num(s, "stats.bus.retries"), dt_num(s, "stats.mock.dropped"));
    CHECK_EQ(dt_num(s, "stats.bus_errors"), 0);
    CHECK_EQ(dt_num(s, "stats.measured"), dt_num(s, "stats.ticks"));
    CHECK_EQ(res.model_torque_end, 0);
    cJSON_Delete(s);

    /* every reply corrupted: every attempt is a CRC error; bring-up stops at the ping, torque
     * was never switched on */
    s = run_fault("corrupt", "corrupt", &rc, &res);
    CHECK_EQ(rc, 1);
    CHECK(!strcmp(dt_str(s, "stopped_by"), "no servo"));
    CHECK_EQ(dt_num(s, "stats.bus.crc_errors"), dt_num(s, "stats.bus.attempts"));
    CHECK_EQ(dt_num(s, "stats.bus.attempts"), dt_num(s, "stats.mock.replies"));
    CHECK(has_error(s, "CRC error in the reply") || has_error(s, "CRC error"));
    CHECK_EQ(res.model_torque_end, 0);
    cJSON_Delete(s);

    /* overload at 1.5 s: the servo shuts its torque off and sets the alert bit; the drive stops
     * at the first reply carrying it and names the hardware error */
    s = run_fault("overload=1500", "overload", &rc, &res);
    CHECK_EQ(rc, 1);
    CHECK(!strcmp(dt_str(s, "stopped_by"), "servo error"));
    CHECK_EQ(dt_num(s, "servo.hardware_error"), 0x20);
    CHECK(strstr(dt_str(s, "stop_detail"), "overload") != NULL);
    /* it stops within one tick of the fault (the run's tick clock starts after bring-up) */
    double t_stop = dt_num(s, "stats.ticks") * 0.01;
    CHECK(t_stop > 1.0 && t_stop < 1.5);
    CHECK_EQ(dt_num(s, "servo.torque_enable_end"), 0);
    CHECK_EQ(res.model_torque_end, 0);
    cJSON_Delete(s);

    /* the line goes dead at 1.5 s: the port is lost, torque cannot be switched off by the host;
     * the servo's bus watchdog (set at bring-up to 500 ms) has tripped 600 ms later */
    s = run_fault("disconnect=1500", "disconnect", &rc, &res);
    CHECK_EQ(rc, 1);
    CHECK(!strcmp(dt_str(s, "stopped_by"), "port lost"));
    CHECK_EQ(dt_num(s, "servo.torque_enable_end"), -1);
    CHECK_EQ(dt_num(s, "servo.model_wait_ms"), 600);
    CHECK_EQ(dt_num(s, "servo.model_bus_watchdog_after_wait"), 255);
    CHECK(dt_num(s, "stats.measured") > 50);
    cJSON_Delete(s);

    /* late replies (40 ms, beyond the timeout): timeouts only, no servo */
    s = run_fault("late", "late", &rc, &res);
    CHECK_EQ(rc, 1);
    CHECK(!strcmp(dt_str(s, "stopped_by"), "no servo"));
    CHECK_EQ(dt_num(s, "stats.bus.timeouts"), dt_num(s, "stats.bus.attempts"));
    CHECK_EQ(res.model_torque_end, 0);
    cJSON_Delete(s);

    /* echo of every instruction (a half-duplex adapter): skipped, exactly one per reply */
    s = run_fault("echo", "echo", &rc, &res);
    CHECK_EQ(rc, 0);
    CHECK_EQ(dt_num(s, "stats.bus.echoes"), dt_num(s, "stats.mock.replies"));
    CHECK_EQ(res.model_torque_end, 0);
    cJSON_Delete(s);

    /* a host stall of 700 ms mid-run (virtual clock): the servo's bus watchdog (500 ms)
     * trips and refuses the next goal; the drive clears and re-arms it, counts it, and the
     * run completes */
    {
        const char *sets[] = { "actuation.period=2" };
        cJSON *tree = dt_scene(sets, 1);
        drive_opts o;
        drive_opts_default(&o);
        o.port = "mock:virtual";
        o.out_dir = dt_dir("stall");
        o.progress = 0;
        o.periods = 1;
        o.stall_tick = 100;
        o.stall_ms = 700;
        rc = drive_run(&o, RIG, tree, &res);
        s = dt_summary(o.out_dir);
        CHECK_EQ(rc, 0);
        CHECK_EQ(dt_num(s, "stats.watchdog_trips"), 1);
        /* the 70 slots the stall covered are skipped (and late), not raced through */
        CHECK(dt_num(s, "stats.skipped_ticks") >= 69 && dt_num(s, "stats.skipped_ticks") <= 71);
        CHECK(dt_num(s, "stats.late_ticks") >= dt_num(s, "stats.skipped_ticks"));
        CHECK_EQ(dt_num(s, "stats.measured") + dt_num(s, "stats.skipped_ticks"),
                 dt_num(s, "stats.ticks"));
        CHECK_EQ(res.model_torque_end, 0);
        cJSON_Delete(s);
        cJSON_Delete(tree);
    }

    /* --hold-centre: at the end the servo holds the centre with torque on */
    {
        const char *sets[] = { "actuation.period=2", "actuation.centre=0.2",
                               "actuation.amplitude=0.5" };
        cJSON *tree = dt_scene(sets, 3);
        drive_opts o;
        drive_opts_default(&o);
        o.port = "mock:virtual";
        o.out_dir = dt_dir("hold");
        o.progress = 0;
        o.periods = 0.75; /* ends at the bottom of the stroke, away from the centre */
        o.hold_centre = 1;
        rc = drive_run(&o, RIG, tree, &res);
        CHECK_EQ(rc, 0);
        CHECK_EQ(res.torque_enable_end, 1);
        CHECK_EQ(res.model_torque_end, 1);
        cJSON_Delete(tree);
    }
    return test_summary();
}
