/* test_drive_signals.c: a drive process that is told to stop by any signal leaves the servo
 * limp, and a drive that cannot be told (SIGKILL) leaves it to the servo's bus watchdog. The
 * servo is an external `cilium mock` process on a pty (the path a real servo takes), and every
 * verdict on the servo is read over the wire by this test as a second bus client after the
 * drive has gone, never taken from the drive's own word:
 *   - SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGPIPE: exit 1, summary.json with stopped_by "signal"
 *     and the signal's name, torque off read back by the drive and by us;
 *   - SIGKILL (nothing can be done in the process): Torque Enable reads 1 afterwards, which shows
 *     that the check above can fail; then only the servo's bus watchdog acts: with
 *     --watchdog-ms 1000 it has not tripped 300 ms after the kill and has 1.3 s later (register
 *     98 reads -1, the shaft is still, goals are refused), with --watchdog-ms 0 never;
 *   - --hold-centre and one SIGINT: the servo is left holding (torque on); SIGINT and SIGTERM at
 * once: torque off;
 *   - `cilium drive --port mock ... 2>&1 | head -c 10` (the reader of stderr goes away): the run
 *     ends with a safe stop instead of dying of SIGPIPE with torque on;
 *   - stdout and stderr closed from the start: the run completes and writes its summary.
 * argv[1]: the cilium executable. No timing is asserted: the test waits for rows in drive.csv
 * (the run is ticking) before it signals. */
#include "drivetest.h"
#include "test.h"

#include "bus_host.h"
#include "xl430.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>

static const char *cilium;
static char lnk[128];

static void sleep_ms(long ms)
{
    struct timespec ts = { ms / 1000, (ms % 1000) * 1000000L };
    nanosleep(&ts, NULL);
}

static size_t csv_lines(const char *dir)
{
    char p[600];
    snprintf(p, sizeof p, "%s/drive.csv", dir);
    FILE *f = fopen(p, "r");
    size_t n = 0;
    int c;
    while (f && (c = fgetc(f)) != EOF)
        n += c == '\n';
    if (f)
        fclose(f);
    return n;
}

/* `cilium drive --port LNK RIG --out dir --quiet ... extra` as a child process. */
static pid_t start_drive(const char *dir, const char *extra)
{
    fflush(stdout);
    pid_t pid = fork();
    if (pid == 0) {
        char ep[600];
        snprintf(ep, sizeof ep, "%s.stderr", dir);
        int nul = open("/dev/null", O_WRONLY);
        int ef = open(ep, O_WRONLY | O_CREAT | O_TRUNC, 0644);
        dup2(nul, 1);
        dup2(ef, 2);
        execl(cilium, cilium, "drive", "--port", lnk, RIG, "--out", dir, "--quiet", "--set",
              "actuation.period=2", "--periods", "30", extra, (char *)NULL);
        _exit(127);
    }
    return pid;
}

/* Wait until the run has ticked (10 rows) or 20 s; 1 when it did. */
static int wait_ticking(const char *dir, pid_t pid)
{
    for (int i = 0; i < 2000; i++) {
        if (csv_lines(dir) > 10)
            return 1;
        if (waitpid(pid, NULL, WNOHANG) == pid) {
            char cmd[700];
            snprintf(cmd, sizeof cmd, "cat '%s.stderr' >&2", dir);
            if (system(cmd) != 0)
                fprintf(stderr, "(no stderr)\n");
            return 0;
        }
        sleep_ms(10);
    }
    return 0;
}

/* The second client: a bus on the mock's pty at 1 Mbaud (a generous reply margin: the host
 * is loaded). NULL when the pty cannot be opened. */
static bus_host *client_open(bus *b)
{
    static uint8_t work[BUS_WORK_SIZE];
    char err[256];
    bus_host *h = bus_host_open(lnk, 1000000, err, sizeof err);
    if (!h) {
        fprintf(stderr, "client: %s\n", err);
        return NULL;
    }
    bus_config c = bus_config_default();
    bus_host_config(h, &c);
    c.baud = 1000000;
    c.margin_us = 20000;
    bus_init(b, &h->transport, work, sizeof work, &c);
    return h;
}

/* The second client: open the mock's pty and read one byte of the control table (-1 no
 * answer). */
static int client_read8(uint16_t addr)
{
    bus b;
    bus_host *h = client_open(&b);
    if (!h)
        return -1;
    uint8_t v = 0;
    int rc = -1;
    for (int k = 0; k < 3 && rc < 0; k++)
        if (bus_read8(&b, 1, addr, &v) == BUS_OK)
            rc = v;
    bus_host_close(h);
    return rc;
}

/* A second client's look after the drive: register 98, torque, the shaft over 300 ms, and
 * whether a goal is taken (0 accepted, else the status error). */
typedef struct {
    int watchdog, torque, goal_status;
    long drift; /* Present Position change over 300 ms, ticks */
} look;

static look client_look(void)
{
    look k = { -1, -1, -1, 9999 };
    bus b;
    bus_host *h = client_open(&b);
    if (!h)
        return k;
    uint8_t v = 0;
    uint32_t p0 = 0, p1 = 0;
    if (bus_read8(&b, 1, XL430_ADDR_BUS_WATCHDOG, &v) == BUS_OK)
        k.watchdog = v;
    if (bus_read8(&b, 1, XL430_ADDR_TORQUE_ENABLE, &v) == BUS_OK)
        k.torque = v;
    if (bus_read32(&b, 1, XL430_ADDR_PRESENT_POSITION, &p0) == BUS_OK) {
        sleep_ms(300);
        if (bus_read32(&b, 1, XL430_ADDR_PRESENT_POSITION, &p1) == BUS_OK)
            k.drift = labs((long)(int32_t)p1 - (long)(int32_t)p0);
    }
    bus_error e = bus_write32(&b, 1, XL430_ADDR_GOAL_POSITION, 2048);
    k.goal_status = e == BUS_OK ? 0 : e == BUS_ERR_STATUS ? (b.last.status & 0x7F) : -1;
    bus_host_close(h);
    return k;
}

static void client_torque_off(void)
{
    bus b;
    bus_host *h = client_open(&b);
    if (!h)
        return;
    bus_write8(&b, 1, XL430_ADDR_TORQUE_ENABLE, 0);
    bus_host_close(h);
}

/* One drive stopped by sig (and, with second, a second signal right after it: another signal,
 * since a second one of the same kind sent at once merges with the first while it is pending,
 * and one sent later could find a loaded host's drive already gone). Returns the
 * process's wait status; the summary is checked by the caller. */
static int run_signalled(const char *dir, const char *extra, int sig, int second)
{
    /* a bring-up that fails on a loaded machine (a reply later than the real-time margin) is
     * not what is tested here: start again, up to three times */
    pid_t pid = start_drive(dir, extra);
    int ticking = 0;
    for (int tries = 1; !(ticking = wait_ticking(dir, pid)) && tries < 3; tries++) {
        fprintf(stderr, "(the drive ended before ticking: starting it again)\n");
        pid = start_drive(dir, extra);
    }
    CHECK(ticking);
    kill(pid, sig);
    if (second)
        kill(pid, second);
    int st = 0;
    waitpid(pid, &st, 0);
    return st;
}

static void check_signal(int sig, const char *name)
{
    char tag[32];
    snprintf(tag, sizeof tag, "sig-%s", name);
    const char *dir = dt_dir(tag);
    int st = run_signalled(dir, NULL, sig, 0);
    CHECK(WIFEXITED(st) && WEXITSTATUS(st) == 1);
    if (WIFSIGNALED(st))
        fprintf(stderr, "%s: the drive died of signal %d\n", name, WTERMSIG(st));
    cJSON *s = dt_summary(dir);
    CHECK(s != NULL);
    CHECK(!strcmp(dt_str(s, "stopped_by"), "signal"));
    CHECK(!strcmp(dt_str(s, "stop_detail"), name));
    CHECK_EQ(dt_num(s, "servo.torque_enable_end"), 0);
    cJSON_Delete(s);
    /* over the wire, from a client that is not the drive */
    CHECK_EQ(client_read8(XL430_ADDR_TORQUE_ENABLE), 0);
    printf("%s: stopped, torque off (read back by a second client)\n", name);
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: test_drive_signals CILIUM\n");
        return 2;
    }
    cilium = argv[1];
    snprintf(lnk, sizeof lnk, "/tmp/cilium-test-signals-%ld-pty", (long)getpid());
    unlink(lnk);
    pid_t mk = fork();
    if (mk == 0) {
        int nul = open("/dev/null", O_WRONLY);
        dup2(nul, 1);
        dup2(nul, 2);
        execl(cilium, cilium, "mock", "--link", lnk, "--baud", "1000000", (char *)NULL);
        _exit(127);
    }
    struct stat stt;
    for (int w = 0; w < 1000 && lstat(lnk, &stt) != 0; w++)
        sleep_ms(10);
    CHECK(lstat(lnk, &stt) == 0);

    check_signal(SIGINT, "SIGINT");
    check_signal(SIGTERM, "SIGTERM");
    check_signal(SIGHUP, "SIGHUP");
    check_signal(SIGQUIT, "SIGQUIT");
    check_signal(SIGPIPE, "SIGPIPE");

    /* SIGKILL: the drive cannot act; the servo is still powered (what the checks above rule
     * out for the other signals) */
    const char *dk = dt_dir("sigkill");
    int st = run_signalled(dk, NULL, SIGKILL, 0);
    CHECK(WIFSIGNALED(st) && WTERMSIG(st) == SIGKILL);
    CHECK_EQ(client_read8(XL430_ADDR_TORQUE_ENABLE), 1);
    client_torque_off();

    /* after SIGKILL only the servo's bus watchdog (--watchdog-ms) acts: 1 s here. Looked at
     * 300 ms after the kill it has not tripped (the window is honoured, not cut short); 1.3 s
     * after that look (itself an instruction, which restarts the window) it has: register 98
     * reads -1, the shaft has stopped, torque stays on (the XL430 stops, it does not let go),
     * and a new goal is refused with a Data Range error until the host clears register 98 */
    const char *dw = dt_dir("watchdog");
    st = run_signalled(dw, "--watchdog-ms=1000", SIGKILL, 0);
    CHECK(WIFSIGNALED(st) && WTERMSIG(st) == SIGKILL);
    sleep_ms(300);
    CHECK_EQ(client_read8(XL430_ADDR_BUS_WATCHDOG), 50);
    sleep_ms(1300);
    look k = client_look();
    CHECK_EQ(k.watchdog, XL430_BUS_WATCHDOG_TRIPPED);
    CHECK_EQ(k.torque, 1);
    CHECK(k.drift <= 2);
    CHECK_EQ(k.goal_status, XL430_ERR_DATA_RANGE);
    printf(
        "--watchdog-ms 1000, SIGKILL: tripped (98 = %d), shaft still (%ld ticks in 300 ms), goal "
        "refused\n",
        k.watchdog, k.drift);
    client_torque_off();
    /* --watchdog-ms 0: nothing trips; the servo takes the stranger's goal */
    const char *dw0 = dt_dir("watchdog0");
    st = run_signalled(dw0, "--watchdog-ms=0", SIGKILL, 0);
    CHECK(WIFSIGNALED(st) && WTERMSIG(st) == SIGKILL);
    sleep_ms(600);
    k = client_look();
    CHECK_EQ(k.watchdog, 0);
    CHECK_EQ(k.goal_status, 0);
    client_torque_off();

    /* --hold-centre: one SIGINT leaves it holding, a second one switches torque off */
    const char *dh = dt_dir("hold1");
    st = run_signalled(dh, "--hold-centre", SIGINT, 0);
    CHECK(WIFEXITED(st) && WEXITSTATUS(st) == 1);
    cJSON *s = dt_summary(dh);
    CHECK_EQ(dt_num(s, "servo.torque_enable_end"), 1);
    cJSON_Delete(s);
    CHECK_EQ(client_read8(XL430_ADDR_TORQUE_ENABLE), 1);
    client_torque_off();
    const char *dh2 = dt_dir("hold2");
    st = run_signalled(dh2, "--hold-centre", SIGINT, SIGTERM);
    CHECK(WIFEXITED(st) && WEXITSTATUS(st) == 1);
    s = dt_summary(dh2);
    CHECK(!strcmp(dt_str(s, "stopped_by"), "signal"));
    CHECK_EQ(dt_num(s, "servo.torque_enable_end"), 0);
    CHECK(cJSON_IsTrue(
        cJSON_GetObjectItem(cJSON_GetObjectItem(s, "servo"), "torque_off_at_second_signal")));
    cJSON_Delete(s);
    CHECK_EQ(client_read8(XL430_ADDR_TORQUE_ENABLE), 0);
    printf("--hold-centre: one SIGINT holds, a second signal switches torque off\n");

    kill(mk, SIGTERM);
    waitpid(mk, NULL, 0);
    unlink(lnk);

    /* the reader of stdout and stderr goes away: `... 2>&1 | head -c 10` (the case) */
    const char *dp = dt_dir("pipe");
    char cmd[1400];
    snprintf(cmd, sizeof cmd,
             "bash -c '\"%s\" drive --port mock \"%s\" --set actuation.period=1 --periods 8 "
             "--out \"%s\" 2>&1 | head -c 10 >/dev/null; exit ${PIPESTATUS[0]}'",
             cilium, RIG, dp);
    st = system(cmd);
    CHECK(WIFEXITED(st) && WEXITSTATUS(st) == 1);
    s = dt_summary(dp);
    CHECK(s != NULL);
    printf("| head -c 10: stopped by %s: %s\n", dt_str(s, "stopped_by"), dt_str(s, "stop_detail"));
    CHECK(!strcmp(dt_str(s, "stopped_by"), "signal"));
    CHECK(!strcmp(dt_str(s, "stop_detail"), "SIGPIPE"));
    CHECK_EQ(dt_num(s, "servo.torque_enable_end"), 0);
    CHECK_EQ(dt_num(s, "servo.model_torque_enable_end"), 0);
    cJSON_Delete(s);
    printf("| head -c 10: safe stop on SIGPIPE, torque off\n");

    /* stdout and stderr closed from the start: the run completes (no descriptor mix-up) */
    const char *dc = dt_dir("closed");
    snprintf(cmd, sizeof cmd,
             "\"%s\" drive --port mock:virtual \"%s\" --set actuation.period=1 --periods 1 "
             "--out \"%s\" >&- 2>&-",
             cilium, RIG, dc);
    st = system(cmd);
    CHECK(WIFEXITED(st) && WEXITSTATUS(st) == 0);
    s = dt_summary(dc);
    CHECK(!strcmp(dt_str(s, "stopped_by"), "completed"));
    CHECK_EQ(dt_num(s, "servo.torque_enable_end"), 0);
    CHECK_EQ(dt_num(s, "stats.measured"), 101);
    cJSON_Delete(s);

    /* --watchdog-ms counts in the servo's 20 ms: anything else is refused (exit 2) */
    const char *bad[] = { "30", "2560", "-20", "1e9", "abc" };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        snprintf(cmd, sizeof cmd,
                 "\"%s\" drive --port mock:virtual \"%s\" --out \"%s\" --watchdog-ms %s "
                 "2>/dev/null >/dev/null",
                 cilium, RIG, dc, bad[i]);
        st = system(cmd);
        CHECK(WIFEXITED(st) && WEXITSTATUS(st) == 2);
    }
    return test_summary();
}
