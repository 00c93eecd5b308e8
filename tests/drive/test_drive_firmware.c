/* test_drive_firmware.c: `cilium drive --via firmware` end to end: the firmware image under
 * qemu-system-arm (mps2-an500) as the bus master, an external `cilium mock` on its bus socket,
 * and the drive on its host-link socket. The firmware's commanded angles must be the scene's
 * profile (common/profile through sim_drive_eval, an independent evaluation of the same sine)
 * to the telemetry's 1 urad resolution, the run must complete with torque off, and the lockstep
 * must have a prediction for every telemetry line; a signal mid-run (one, or two) stops it through
 * the firmware with torque off. Skipped (77) when QEMU or the image is
 * missing. argv: FIRMWARE_ELF CILIUM_EXE. */
#include "drivetest.h"
#include "test.h"

#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>

static pid_t spawn(char *const argv[], const char *log)
{
    fflush(stdout); /* (the child's freopen would write our buffer out a second time) */
    pid_t p = fork();
    if (p == 0) {
        FILE *f = freopen(log, "w", stdout);
        (void)f;
        dup2(1, 2);
        execvp(argv[0], argv);
        _exit(127);
    }
    return p;
}

static void wait_file(const char *path, double secs)
{
    struct stat st;
    for (int k = 0; k < (int)(secs * 100) && stat(path, &st) != 0; k++) {
        struct timespec ts = { 0, 10000000 };
        nanosleep(&ts, NULL);
    }
}

/* A child that waits until the drive in dir has ticked (20 rows), then sends this process
 * sig (and second 20 ms later, when not 0). */
static pid_t killer(const char *dir, int sig, int second)
{
    pid_t parent = getpid();
    fflush(stdout);
    pid_t p = fork();
    if (p == 0) {
        char path[600];
        snprintf(path, sizeof path, "%s/drive.csv", dir);
        for (int i = 0; i < 3000; i++) {
            FILE *f = fopen(path, "r");
            int c, n = 0;
            while (f && (c = fgetc(f)) != EOF)
                n += c == '\n';
            if (f)
                fclose(f);
            if (n > 20)
                break;
            struct timespec ts = { 0, 10000000 };
            nanosleep(&ts, NULL);
        }
        kill(parent, sig);
        if (second) {
            struct timespec ts = { 0, 20000000 };
            nanosleep(&ts, NULL);
            kill(parent, second);
        }
        _exit(0);
    }
    return p;
}

/* One run: QEMU + a mock (with fault, or none) + the drive (signalled with sig, and second,
 * once it ticks, when sig is not 0). Returns the summary (caller deletes) and the CSV dir in
 * *dir. */
static cJSON *run_sig(const char *elf, const char *cilium, const char *fault, const char **dir,
                      drive_result *res, int *rc, int sig, int second)
{
    static int seq;
    char bus[108], link[108], busarg[160], linkarg[160], qlog[160], mlog[160];
    snprintf(bus, sizeof bus, "/tmp/cdfw-%ld-%d-bus.sock", (long)getpid(), seq);
    snprintf(link, sizeof link, "/tmp/cdfw-%ld-%d-link.sock", (long)getpid(), seq);
    snprintf(busarg, sizeof busarg, "unix:%s,server=on,wait=on", bus);
    snprintf(linkarg, sizeof linkarg, "unix:%s,server=on,wait=on", link);
    snprintf(qlog, sizeof qlog, "/tmp/cdfw-%ld-%d-qemu.log", (long)getpid(), seq);
    snprintf(mlog, sizeof mlog, "/tmp/cdfw-%ld-%d-mock.log", (long)getpid(), seq);
    seq++;
    unlink(bus);
    unlink(link);
    char *qemu[] = { "qemu-system-arm",
                     "-M",
                     "mps2-an500",
                     "-kernel",
                     (char *)elf,
                     "-display",
                     "none",
                     "-monitor",
                     "none",
                     "-nodefaults",
                     "-semihosting-config",
                     "enable=on,target=native",
                     "-serial",
                     busarg,
                     "-serial",
                     linkarg,
                     NULL };
    pid_t q = spawn(qemu, qlog);
    wait_file(bus, 10);
    char *mock[] = { (char *)cilium,           "mock",        "--connect", bus,
                     "--byte-gap-ms",          "0",           "--baud",    "1000000",
                     fault ? "--fault" : NULL, (char *)fault, NULL };
    pid_t mk = spawn(mock, mlog);
    wait_file(link, 10);

    cJSON *tree = dt_scene((const char *[]){ "actuation.period=2" }, 1);
    drive_opts o;
    drive_opts_default(&o);
    char port[140];
    snprintf(port, sizeof port, "unix:%s", link);
    o.port = port;
    o.via_firmware = 1;
    o.out_dir = dt_dir(sig ? (second ? "fw-sig2" : "fw-sig") : fault ? "fw-fault" : "fw");
    o.progress = 0;
    o.periods = sig ? 10 : 1;
    pid_t kp = sig ? killer(o.out_dir, sig, second) : -1;
    *rc = drive_run_firmware(&o, RIG, tree, res);
    if (kp > 0)
        waitpid(kp, NULL, 0);
    *dir = o.out_dir;
    cJSON_Delete(tree);
    kill(q, SIGTERM);
    kill(mk, SIGTERM);
    waitpid(q, NULL, 0);
    waitpid(mk, NULL, 0);
    unlink(bus);
    unlink(link);
    return dt_summary(o.out_dir);
}

static cJSON *run(const char *elf, const char *cilium, const char *fault, const char **dir,
                  drive_result *res, int *rc)
{
    return run_sig(elf, cilium, fault, dir, res, rc, 0, 0);
}

int main(int argc, char **argv)
{
    struct stat st;
    if (argc < 3 || stat(argv[1], &st) != 0 || system("command -v qemu-system-arm >/dev/null")) {
        printf("SKIP: firmware image or qemu-system-arm missing\n");
        return 77;
    }
    const char *dir;
    drive_result res;
    int rc;
    cJSON *s = run(argv[1], argv[2], NULL, &dir, &res, &rc);
    CHECK_EQ(rc, 0);
    CHECK(!strcmp(dt_str(s, "stopped_by"), "completed"));
    CHECK_EQ(dt_num(s, "servo.torque_enable_end"), 0);
    CHECK_EQ(dt_num(s, "stats.measured"), 201);
    CHECK(dt_num(s, "metrics.phase_lag_deg") > 0);

    /* the commanded angles against the scene's profile */
    cJSON *tree = dt_scene((const char *[]){ "actuation.period=2" }, 1);
    sim_model m;
    scene_info info;
    CHECK_EQ(scene_build(tree, &m, &info), 0);
    size_t rows;
    double *v = dt_csv(dir, "drive.csv", &rows);
    CHECK_EQ(rows, 201);
    double emax = 0;
    for (size_t k = 0; k < rows; k++) {
        double th, dth;
        sim_drive_eval(&m.drive, v[12 * k], &th, &dth);
        emax = fmax(emax, fabs(v[12 * k + 2] - th));
    }
    printf("via firmware: %zu ticks, max |commanded - profile| = %.3g rad, lag %.2f deg\n", rows,
           emax, dt_num(s, "metrics.phase_lag_deg"));
    CHECK(emax <= 0.5e-6 + 1e-12);
    free(v);
    sim_model_free(&m);
    cJSON_Delete(tree);
    cJSON_Delete(s);

    /* an overload on the servo at 1 s: the firmware reports FAULT reason=alert with torque off;
     * the drive stops as a servo error, keeping the ticks so far */
    s = run(argv[1], argv[2], "overload=1000", &dir, &res, &rc);
    CHECK_EQ(rc, 1);
    CHECK(!strcmp(dt_str(s, "stopped_by"), "servo error"));
    CHECK(strstr(dt_str(s, "stop_detail"), "reason=alert") != NULL);
    CHECK_EQ(dt_num(s, "servo.torque_enable_end"), 0);
    CHECK(dt_num(s, "stats.measured") > 10 && dt_num(s, "stats.measured") < 201);
    printf("via firmware, overload: %s\n", dt_str(s, "stop_detail"));
    cJSON_Delete(s);

    /* SIGHUP mid-run: the drive asks the firmware to stop; the firmware ramps to the centre and
     * reports STOPPED with torque off; the summary names the signal */
    s = run_sig(argv[1], argv[2], NULL, &dir, &res, &rc, SIGHUP, 0);
    CHECK_EQ(rc, 1);
    CHECK(!strcmp(dt_str(s, "stopped_by"), "signal"));
    CHECK(strstr(dt_str(s, "stop_detail"), "SIGHUP") == dt_str(s, "stop_detail"));
    CHECK(strstr(dt_str(s, "stop_detail"), "torque=off") != NULL);
    CHECK_EQ(dt_num(s, "servo.torque_enable_end"), 0);
    CHECK(dt_num(s, "stats.measured") > 20 && dt_num(s, "stats.measured") < 1001);
    printf("via firmware, SIGHUP: %s\n", dt_str(s, "stop_detail"));
    cJSON_Delete(s);
    /* SIGINT, then SIGTERM (a second SIGINT could merge with the first while it is pending):
     * the second sends quit, the firmware's torque off at once */
    s = run_sig(argv[1], argv[2], NULL, &dir, &res, &rc, SIGINT, SIGTERM);
    CHECK_EQ(rc, 1);
    CHECK(!strcmp(dt_str(s, "stopped_by"), "signal"));
    CHECK_EQ(dt_num(s, "servo.torque_enable_end"), 0);
    printf("via firmware, SIGINT and SIGTERM: %s\n", dt_str(s, "stop_detail"));
    cJSON_Delete(s);
    return test_summary();
}
