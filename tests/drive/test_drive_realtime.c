/* test_drive_realtime.c: the real-time end-to-end runs: `cilium drive --port mock` (the
 * in-process mock on a pty pair, the termios transport, CLOCK_MONOTONIC deadlines) for one 1 s
 * period; a run stopped by SIGTERM keeps its outputs, says why, and leaves torque off; and the
 * host as bus master of an external `cilium mock` process on its pty (--link PATH), the path a
 * real servo takes (argv[1]: the cilium executable). No timing is asserted (late ticks are
 * reported, not tested). */
#include "drivetest.h"
#include "test.h"

#include "cmd_drive.h"

#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>

static size_t csv_rows(const char *dir)
{
    size_t n;
    double *v = dt_csv(dir, "drive.csv", &n);
    free(v);
    return n;
}

int main(int argc, char **argv0)
{
    const char *dir = dt_dir("rt");
    char *argv[] = { "drive",     "--port",    "mock",    RIG,
                     "--out",     (char *)dir, "--set",   "actuation.period=1",
                     "--periods", "1",         "--quiet", NULL };
    CHECK_EQ(cmd_drive(11, argv), 0);
    cJSON *s = dt_summary(dir);
    CHECK(!strcmp(dt_str(s, "stopped_by"), "completed"));
    CHECK_EQ(dt_num(s, "stats.ticks"), 101);
    CHECK_EQ(csv_rows(dir), (size_t)dt_num(s, "stats.measured"));
    CHECK_EQ(dt_num(s, "stats.bus_errors"), 0);
    CHECK_EQ(dt_num(s, "servo.torque_enable_end"), 0);
    CHECK_EQ(dt_num(s, "servo.model_torque_enable_end"), 0);
    CHECK(dt_num(s, "metrics.phase_lag_deg") > 0);
    printf("real time: %g late ticks of %g, lag %.2f deg\n", dt_num(s, "stats.late_ticks"),
           dt_num(s, "stats.ticks"), dt_num(s, "metrics.phase_lag_deg"));
    cJSON_Delete(s);

    /* SIGTERM mid-run */
    const char *dir2 = dt_dir("sigterm");
    fflush(stdout);
    pid_t pid = fork();
    if (pid == 0) {
        char *a2[] = { "drive", "--port", "mock", RIG, "--out", (char *)dir2, "--quiet", NULL };
        _exit(cmd_drive(7, a2));
    }
    struct timespec ts = { 0, 700000000 };
    nanosleep(&ts, NULL);
    kill(pid, SIGTERM);
    int st = 0;
    waitpid(pid, &st, 0);
    CHECK(WIFEXITED(st));
    CHECK_EQ(WEXITSTATUS(st), 1);
    s = dt_summary(dir2);
    CHECK(s != NULL);
    CHECK(!strcmp(dt_str(s, "stopped_by"), "signal"));
    CHECK(!strcmp(dt_str(s, "stop_detail"), "SIGTERM"));
    CHECK(dt_num(s, "stats.measured") > 0);
    CHECK_EQ(csv_rows(dir2), (size_t)dt_num(s, "stats.measured"));
    CHECK_EQ(dt_num(s, "servo.torque_enable_end"), 0);
    CHECK_EQ(dt_num(s, "servo.model_torque_enable_end"), 0);
    cJSON_Delete(s);
    /* the log ends with the reason */
    char p[600], line[256], last[256] = "";
    snprintf(p, sizeof p, "%s/drive.log", dir2);
    FILE *f = fopen(p, "r");
    while (f && fgets(line, sizeof line, f))
        snprintf(last, sizeof last, "%s", line);
    if (f)
        fclose(f);
    CHECK(!strcmp(last, "stop signal\n"));

    /* an external mock process on a pty: the host is the bus master, nothing loads the shaft */
    if (argc > 1) {
        char lnk[128];
        snprintf(lnk, sizeof lnk, "/tmp/cilium-test-drive-%ld-pty", (long)getpid());
        unlink(lnk);
        pid_t mk = fork();
        if (mk == 0) {
            FILE *nul = freopen("/dev/null", "w", stdout);
            (void)nul;
            execl(argv0[1], argv0[1], "mock", "--link", lnk, "--baud", "1000000", (char *)NULL);
            _exit(127);
        }
        struct stat stt;
        for (int w = 0; w < 500 && lstat(lnk, &stt) != 0; w++) {
            struct timespec t10 = { 0, 10000000 };
            nanosleep(&t10, NULL);
        }
        const char *dir3 = dt_dir("external");
        char *a3[] = { "drive",     "--port",     lnk,       RIG,
                       "--out",     (char *)dir3, "--set",   "actuation.period=1",
                       "--periods", "1",          "--quiet", NULL };
        CHECK_EQ(cmd_drive(11, a3), 0);
        s = dt_summary(dir3);
        CHECK(!strcmp(dt_str(s, "stopped_by"), "completed"));
        /* every tick measured, or skipped when the loaded host fell a tick behind, or lost to
         * a bus error (a late reply on a loaded host) */
        double acc = dt_num(s, "stats.measured") + dt_num(s, "stats.skipped_ticks");
        CHECK(acc <= 101 && acc >= 101 - dt_num(s, "stats.bus_errors"));
        CHECK(dt_num(s, "stats.measured") > 0);
        CHECK_EQ(dt_num(s, "servo.torque_enable_end"), 0);
        CHECK(strstr(dt_str(cJSON_GetObjectItem(s, "port"), "transport"), "termios") != NULL);
        CHECK(dt_num(s, "metrics.phase_lag_deg") > 0);
        cJSON_Delete(s);
        kill(mk, SIGTERM);
        waitpid(mk, NULL, 0);
        unlink(lnk);
    }
    return test_summary();
}
