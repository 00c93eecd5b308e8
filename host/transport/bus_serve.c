/* bus_serve.c: the virtual servo served on descriptors in real time (see bus_serve.h). */
#define _GNU_SOURCE /* posix_openpt, grantpt, unlockpt, ptsname; ppoll */
#include "bus_serve.h"

#include "bus_host.h"

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

static void lock(bus_serve *s)
{
    if (s->mu)
        pthread_mutex_lock(s->mu);
}

static void unlock(bus_serve *s)
{
    if (s->mu)
        pthread_mutex_unlock(s->mu);
}

static uint64_t now_rel(const bus_serve *s)
{
    return bus_host_now_us() - s->t0;
}

void bus_serve_init(bus_serve *s, servo_bus *b, int rfd, int wfd)
{
    memset(s, 0, sizeof *s);
    s->b = b;
    s->rfd = rfd;
    s->wfd = wfd;
    s->accept_fd = -1;
    s->t0 = bus_host_now_us();
    s->max_wait_us = 20000;
    s->out_wait_us = 1000;
}

int bus_serve_cli_setup(const char *log_path, FILE **log, void (*on_stop)(int), char *err,
                        size_t errlen)
{
    *log = NULL;
    if (log_path) {
        *log = strcmp(log_path, "-") ? fopen(log_path, "w") : stderr;
        if (!*log) {
            snprintf(err, errlen, "--log %s: %s", log_path, strerror(errno));
            return -1;
        }
        setvbuf(*log, NULL, _IOLBF, 0);
    }
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_stop;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    signal(SIGPIPE, SIG_IGN);
    return 0;
}

void bus_serve_close_log(FILE *log)
{
    if (log && log != stderr)
        fclose(log);
}

void bus_serve_log_bytes(FILE *log, uint64_t t_us, const char *dir, const uint8_t *p, size_t n)
{
    if (!log || !n)
        return;
    fprintf(log, "%.6f %s %zu:", (double)t_us * 1e-6, dir, n);
    for (size_t i = 0; i < n; i++)
        fprintf(log, " %02X", p[i]);
    fputc('\n', log);
}

/* Write as much of the output as the descriptor takes now; keep the rest. */
static bus_serve_event flush_out(bus_serve *s)
{
    while (s->out_len && s->wfd >= 0) {
        ssize_t w = write(s->wfd, s->out, s->out_len);
        if (w < 0) {
            if (errno == EAGAIN || errno == EINTR)
                return BUS_SERVE_OK;
            s->err_no = errno;
            if (errno == EIO || errno == EPIPE || errno == ECONNRESET) {
                s->out_len = 0; /* nobody there: the bytes are lost, as on an open line */
                return BUS_SERVE_GONE;
            }
            return BUS_SERVE_WRITE_FAILED;
        }
        memmove(s->out, s->out + w, s->out_len - (size_t)w);
        s->out_len -= (size_t)w;
    }
    return BUS_SERVE_OK;
}

bus_serve_event bus_serve_step(bus_serve *s)
{
    uint64_t now = now_rel(s);
    lock(s);
    size_t got = servo_bus_tx(s->b, now, s->out + s->out_len, sizeof s->out - s->out_len);
    int dead = servo_bus_disconnected(s->b);
    int pending = servo_bus_pending(s->b);
    uint64_t next = servo_bus_next_tx_us(s->b);
    unlock(s);
    bus_serve_log_bytes(s->log, now, "tx", s->out + s->out_len, got);
    s->out_len += got;
    bus_serve_event ev = flush_out(s);
    if (ev != BUS_SERVE_OK)
        return ev;
    if (dead)
        return BUS_SERVE_DISCONNECT;
    if (s->input_ended && !s->out_len && !pending)
        return BUS_SERVE_DONE;
    /* sleep until the next byte is due (the plant catches up when woken), microsecond
     * resolution: a millisecond poll would add up to a millisecond to every reply */
    uint64_t wait = next == UINT64_MAX || next > now + s->max_wait_us ? s->max_wait_us : next - now;
    if (s->out_len && wait > s->out_wait_us)
        wait = s->out_wait_us;
    struct pollfd pf = { -1, POLLIN, 0 };
    nfds_t npf = 0;
    if (!s->input_ended && s->rfd >= 0)
        pf.fd = s->rfd, npf = 1;
    else if (!s->input_ended && s->accept_fd >= 0)
        pf.fd = s->accept_fd, npf = 1;
    struct timespec ts = { (time_t)(wait / 1000000u), (long)(wait % 1000000u) * 1000 };
    int r = ppoll(&pf, npf, &ts, NULL);
    if (r < 0) {
        if (errno == EINTR)
            return BUS_SERVE_OK;
        s->err_no = errno;
        return BUS_SERVE_POLL_FAILED;
    }
    if (r == 0 || !(pf.revents & (POLLIN | POLLHUP | POLLERR)))
        return BUS_SERVE_OK;
    if (s->rfd < 0) { /* a new client on the listening socket */
        int c = accept(s->accept_fd, NULL, NULL);
        if (c < 0)
            return BUS_SERVE_OK;
        int fl = fcntl(c, F_GETFL);
        fcntl(c, F_SETFL, fl | O_NONBLOCK);
        s->rfd = s->wfd = c;
        return BUS_SERVE_ACCEPTED;
    }
    uint8_t in[4096];
    ssize_t n = read(s->rfd, in, sizeof in);
    now = now_rel(s);
    if (n > 0) {
        uint32_t baud = 0;
        if (s->is_pty && bus_host_tty_baud(s->rfd, &baud) != 0)
            baud = 0;
        bus_serve_log_bytes(s->log, now, "rx", in, (size_t)n);
        lock(s);
        if (s->is_pty)
            servo_bus_set_client_baud(s->b, baud);
        servo_bus_rx(s->b, in, (size_t)n, now);
        unlock(s);
        return BUS_SERVE_OK;
    }
    if (n < 0 && (errno == EAGAIN || errno == EINTR))
        return BUS_SERVE_OK;
    if (n < 0 && errno == EIO && s->is_pty) {
        /* no slave open (should not happen: the server holds one) */
        struct timespec t10 = { 0, 10000000 };
        nanosleep(&t10, NULL);
        return BUS_SERVE_OK;
    }
    s->err_no = n < 0 ? errno : 0;
    return BUS_SERVE_CLOSED;
}

int bus_serve_open_pty(uint32_t bps, int *master, int *slave_hold, char *name, size_t cap,
                       char *err, size_t errlen)
{
    *master = *slave_hold = -1;
    int m = posix_openpt(O_RDWR | O_NOCTTY);
    if (m < 0 || grantpt(m) != 0 || unlockpt(m) != 0) {
        snprintf(err, errlen, "cannot create a pseudo-terminal: %s", strerror(errno));
        if (m >= 0)
            close(m);
        return -1;
    }
    const char *pn = ptsname(m);
    if (!pn || strlen(pn) >= cap) {
        snprintf(err, errlen, "ptsname: %s", pn ? "name too long" : strerror(errno));
        close(m);
        return -1;
    }
    snprintf(name, cap, "%s", pn);
    /* Raw slave (its default is cooked: echo, canonical input, output processing). On Linux
     * tcsetattr on the master sets the slave's termios. */
    struct termios tio;
    if (tcgetattr(m, &tio) == 0) {
        cfmakeraw(&tio);
        tio.c_cflag |= CLOCAL | CREAD;
        speed_t sp = bps == 9600      ? B9600
                     : bps == 57600   ? B57600
                     : bps == 115200  ? B115200
                     : bps == 1000000 ? B1000000
                     : bps == 2000000 ? B2000000
                     : bps == 3000000 ? B3000000
                     : bps == 4000000 ? B4000000
                                      : B57600;
        cfsetispeed(&tio, sp);
        cfsetospeed(&tio, sp);
        tcsetattr(m, TCSANOW, &tio);
    }
    *slave_hold = open(name, O_RDWR | O_NOCTTY | O_NONBLOCK);
    int fl = fcntl(m, F_GETFL);
    fcntl(m, F_SETFL, fl | O_NONBLOCK);
    *master = m;
    return 0;
}
