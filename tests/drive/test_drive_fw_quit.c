/* test_drive_fw_quit.c: `cilium drive --via firmware` waiting for the firmware's answer to a
 * second signal, against a scripted firmware on the host-link socket (no QEMU): it answers every
 * command OK and, once started, sends a telemetry line every 10 ms. At tick 20 it sends this
 * process SIGINT and, 20 ms later, SIGTERM; the drive then sends stop and quit. The scripted
 * firmware answers quit slowly, one byte every 15 ms over about 1.2 s (a note line, then
 * "OK quit torque=off"), as a loaded board or host link can. The drive must wait for it: the run
 * ends by the signal with torque off, not as "firmware silent" with torque unknown (which it
 * did while its wait after quit was counted in partial reads instead of time). */
#include "drive.h"
#include "drivetest.h"
#include "test.h"

#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <time.h>
#include <unistd.h>

typedef struct {
    int listen_fd;
    int got_stop, got_quit;
} fake_fw;

static void sleep_ms(long ms)
{
    struct timespec ts = { ms / 1000, (ms % 1000) * 1000000L };
    nanosleep(&ts, NULL);
}

static void send_str(int fd, const char *s)
{
    size_t n = strlen(s), off = 0;
    while (off < n) {
        ssize_t k = write(fd, s + off, n - off);
        if (k <= 0)
            return;
        off += (size_t)k;
    }
}

/* Every complete command line in buf[*len] handled: OK replies; stop and quit noted. */
static int handle_lines(fake_fw *fw, int fd, char *buf, size_t *len, int *started)
{
    char *nl;
    while ((nl = memchr(buf, '\n', *len)) != NULL) {
        *nl = 0;
        if (!strcmp(buf, "stop")) {
            fw->got_stop = 1; /* (the real firmware ramps to the centre, still reporting) */
        } else if (!strcmp(buf, "quit")) {
            fw->got_quit = 1;
        } else {
            if (!strcmp(buf, "start"))
                *started = 1;
            send_str(fd, "OK\n");
        }
        size_t used = (size_t)(nl - buf) + 1;
        memmove(buf, nl + 1, *len - used);
        *len -= used;
    }
    return 0;
}

static void *fake_main(void *arg)
{
    fake_fw *fw = arg;
    int fd = accept(fw->listen_fd, NULL, NULL);
    if (fd < 0)
        return NULL;
    char buf[1024];
    size_t len = 0;
    int started = 0;
    long k = 0;
    for (;;) {
        struct pollfd p = { fd, POLLIN, 0 };
        if (poll(&p, 1, 10) > 0) {
            ssize_t n = read(fd, buf + len, sizeof buf - 1 - len);
            if (n <= 0)
                break;
            len += (size_t)n;
            handle_lines(fw, fd, buf, &len, &started);
        }
        if (fw->got_quit) {
            /* the slow answer, byte by byte */
            static const char slow[] = "# quitting: torque off, bus idle, telemetry ends\n"
                                       "OK quit torque=off\n";
            for (size_t i = 0; slow[i]; i++) {
                if (write(fd, slow + i, 1) != 1)
                    break;
                sleep_ms(15);
            }
            sleep_ms(200);
            break;
        }
        if (started) {
            char line[160];
            snprintf(line, sizeof line, "T %ld %ld %ld 0 2048 2048 0 0 0 0 0\n", k, 10 * k, 10 * k);
            send_str(fd, line);
            if (k == 20)
                kill(getpid(), SIGINT);
            if (k == 22)
                kill(getpid(), SIGTERM);
            k++;
            if (k > 3000)
                break; /* (the drive never asked to stop) */
        }
    }
    close(fd);
    return NULL;
}

int main(void)
{
    char path[108];
    snprintf(path, sizeof path, "/tmp/cdfq-%ld.sock", (long)getpid());
    unlink(path);
    fake_fw fw = { socket(AF_UNIX, SOCK_STREAM, 0), 0, 0 };
    struct sockaddr_un a;
    memset(&a, 0, sizeof a);
    a.sun_family = AF_UNIX;
    snprintf(a.sun_path, sizeof a.sun_path, "%s", path);
    if (!CHECK(fw.listen_fd >= 0) ||
        !CHECK(bind(fw.listen_fd, (struct sockaddr *)&a, sizeof a) == 0) ||
        !CHECK(listen(fw.listen_fd, 1) == 0))
        return test_summary();
    pthread_t th;
    if (!CHECK(pthread_create(&th, NULL, fake_main, &fw) == 0))
        return test_summary();

    cJSON *tree = dt_scene((const char *[]){ "actuation.period=2" }, 1);
    drive_opts o;
    drive_opts_default(&o);
    char port[140];
    snprintf(port, sizeof port, "unix:%s", path);
    o.port = port;
    o.via_firmware = 1;
    o.out_dir = dt_dir("fw-quit");
    o.progress = 0;
    o.periods = 10;
    drive_result res;
    int rc = drive_run_firmware(&o, RIG, tree, &res);
    pthread_join(th, NULL);
    close(fw.listen_fd);
    unlink(path);
    cJSON_Delete(tree);

    cJSON *s = dt_summary(o.out_dir);
    printf("scripted firmware, SIGINT then SIGTERM, quit answered over 1.2 s: exit %d, %s: %s, "
           "torque_enable_end %g\n",
           rc, dt_str(s, "stopped_by"), dt_str(s, "stop_detail"),
           dt_num(s, "servo.torque_enable_end"));
    CHECK(fw.got_stop && fw.got_quit);
    CHECK_EQ(rc, 1);
    CHECK(!strcmp(dt_str(s, "stopped_by"), "signal"));
    CHECK(strstr(dt_str(s, "stop_detail"), "OK quit torque=off") != NULL);
    CHECK_EQ(dt_num(s, "servo.torque_enable_end"), 0);
    cJSON_Delete(s);
    return test_summary();
}
