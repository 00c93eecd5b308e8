/* bus_host.c: choosing a host transport for a path, closing, the FTDI latency timer from
 * sysfs, and what the transports share: the fd read and drain paths, the clock, and handle
 * allocation (bus_host.h). */
#include "bus_host.h"

#include <errno.h>
#include <libserialport.h>
#include <limits.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

const char *bus_host_kind_name(bus_host_kind k)
{
    switch (k) {
    case BUS_HOST_SERIALPORT:
        return "serialport";
    case BUS_HOST_TERMIOS:
        return "termios";
    case BUS_HOST_SOCKET:
        return "socket";
    case BUS_HOST_FD:
        return "fd";
    }
    return "?";
}

uint64_t bus_host_now_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000000u + (uint64_t)ts.tv_nsec / 1000u;
}

int bus_host_fd_read(int fd, uint8_t *buf, size_t cap, size_t *got, uint64_t deadline_us)
{
    *got = 0;
    for (;;) {
        /* Wait for input; poll has millisecond resolution, so round the rest up and loop
         * until the deadline has really passed. */
        uint64_t now = bus_host_now_us();
        int wait_ms = 0;
        if (deadline_us > now) {
            uint64_t ms = (deadline_us - now + 999u) / 1000u;
            wait_ms = ms > INT_MAX ? INT_MAX : (int)ms;
        }
        struct pollfd p = { .fd = fd, .events = POLLIN };
        int r = poll(&p, 1, wait_ms);
        if (r < 0) {
            if (errno == EINTR)
                continue;
            return -errno;
        }
        if (r == 0) {
            if (bus_host_now_us() >= deadline_us)
                return 0;
            continue;
        }
        if (p.revents & POLLNVAL)
            return -EBADF;
        ssize_t n = read(fd, buf, cap);
        if (n > 0) {
            *got = (size_t)n;
            return 0;
        }
        if (n < 0 && (errno == EAGAIN || errno == EINTR))
            continue;
        if (n < 0)
            return -errno;
        /* Readable but nothing to read: the other end is gone. */
        return -EPIPE;
    }
}

int bus_host_fd_write(int fd, const uint8_t *data, size_t n)
{
    return bus_host_fd_write_all(fd, data, n, 0);
}

int bus_host_fd_write_all(int fd, const uint8_t *data, size_t n, int is_socket)
{
    uint64_t give_up = bus_host_now_us() + 1000000u; /* a stuck line: fail after 1 s */
    while (n > 0) {
        ssize_t w = is_socket ? send(fd, data, n, MSG_NOSIGNAL) : write(fd, data, n);
        if (w > 0) {
            data += w;
            n -= (size_t)w;
            continue;
        }
        if (w < 0 && errno != EAGAIN && errno != EINTR)
            return -errno;
        if (bus_host_now_us() > give_up)
            return -ETIMEDOUT;
        struct pollfd p = { .fd = fd, .events = POLLOUT };
        poll(&p, 1, 10);
    }
    return 0;
}

int bus_host_fd_drain(int fd, int is_socket)
{
    uint8_t junk[256];
    for (;;) {
        ssize_t n =
            is_socket ? recv(fd, junk, sizeof junk, MSG_DONTWAIT) : read(fd, junk, sizeof junk);
        if (n > 0)
            continue;
        if (n == 0)
            return -EPIPE;
        if (errno == EAGAIN || errno == EWOULDBLOCK)
            return 0;
        if (errno != EINTR)
            return -errno;
    }
}

int bus_host_tr_read(void *ctx, uint8_t *buf, size_t cap, size_t *got, uint64_t deadline_us)
{
    bus_host *h = ctx;
    return bus_host_fd_read(h->fd, buf, cap, got, deadline_us);
}

uint64_t bus_host_tr_now(void *ctx)
{
    (void)ctx;
    return bus_host_now_us();
}

bus_host *bus_host_new(bus_host_kind kind, const char *path, const bus_transport *ops, char *err,
                       size_t errcap)
{
    bus_host *h = calloc(1, sizeof *h);
    if (!h) {
        snprintf(err, errcap, "%s: out of memory", path);
        return NULL;
    }
    h->kind = kind;
    snprintf(h->path, sizeof h->path, "%s", path);
    h->fd = -1;
    h->out_fd = -1;
    h->listen_fd = -1;
    h->latency_ms = -1;
    h->baud = 57600;
    h->transport = *ops;
    h->transport.ctx = h;
    return h;
}

/* Resolve symlinks; on failure keep the name as given. */
static void resolve(const char *path, char *out, size_t cap)
{
    char buf[PATH_MAX];
    if (realpath(path, buf))
        snprintf(out, cap, "%s", buf);
    else
        snprintf(out, cap, "%s", path);
}

int bus_host_ftdi_latency_ms(const char *sysfs, const char *path)
{
    char real[PATH_MAX];
    resolve(path, real, sizeof real);
    const char *name = strrchr(real, '/');
    name = name ? name + 1 : real;
    char file[PATH_MAX + 64];
    snprintf(file, sizeof file, "%s/bus/usb-serial/devices/%s/latency_timer",
             sysfs ? sysfs : "/sys", name);
    FILE *f = fopen(file, "r");
    if (!f)
        return -1;
    int ms = -1;
    if (fscanf(f, "%d", &ms) != 1 || ms < 0)
        ms = -1;
    fclose(f);
    return ms;
}

void bus_host_config(const bus_host *h, bus_config *c)
{
    c->baud = h->baud;
    if (h->latency_ms >= 0)
        c->latency_us = (uint32_t)h->latency_ms * 1000u;
    else if (h->kind == BUS_HOST_SERIALPORT)
        c->latency_us = 16000u;
    else
        c->latency_us = 0;
}

/* Add the FTDI latency warning to the note of an open handle. */
static bus_host *warn_latency(bus_host *h)
{
    if (h && h->latency_ms >= 16) {
        size_t n = strlen(h->note);
        snprintf(h->note + n, sizeof h->note - n,
                 "%sFTDI latency timer is %d ms: every reply waits up to that long; set it to 1 "
                 "ms (docs/protocol.md section 5.3)",
                 n ? "; " : "", h->latency_ms);
    }
    return h;
}

static bus_host *open_any(const char *path, uint32_t baud, char *err, size_t errcap);

bus_host *bus_host_open(const char *path, uint32_t baud, char *err, size_t errcap)
{
    return warn_latency(open_any(path, baud, err, errcap));
}

static bus_host *open_any(const char *path, uint32_t baud, char *err, size_t errcap)
{
    if (!strcmp(path, "-")) {
        int in = dup(0), out = dup(1);
        bus_host *h = in >= 0 && out >= 0 ? bus_host_open_fds(in, out, "-", err, errcap) : NULL;
        if (!h) {
            if (in < 0 || out < 0)
                snprintf(err, errcap, "-: cannot use stdin/stdout: %s", strerror(errno));
            if (in >= 0)
                close(in);
            if (out >= 0)
                close(out);
            return NULL;
        }
        h->baud = baud;
        return h;
    }
    if (!strncmp(path, "unix:", 5)) {
        bus_host *h = bus_host_open_socket(path + 5, err, errcap);
        if (h)
            h->baud = baud; /* only for the timeouts: the far end's line speed */
        return h;
    }

    /* A path that does not exist or is no character device: say so before any transport
     * gives a vaguer message. */
    struct stat st;
    if (stat(path, &st) != 0) {
        snprintf(err, errcap, "%s: cannot open serial port: %s", path, strerror(errno));
        return NULL;
    }
    if (S_ISSOCK(st.st_mode)) {
        bus_host *h = bus_host_open_socket(path, err, errcap);
        if (h)
            h->baud = baud;
        return h;
    }
    if (!S_ISCHR(st.st_mode)) {
        snprintf(err, errcap, "%s: not a serial device (%s)", path,
                 S_ISREG(st.st_mode)   ? "a regular file"
                 : S_ISDIR(st.st_mode) ? "a directory"
                                       : "not a character device");
        return NULL;
    }

    /* Pseudo-terminals: libserialport cannot open them (docs/protocol.md section 5.4). */
    char real[PATH_MAX];
    resolve(path, real, sizeof real);
    if (!strncmp(real, "/dev/pts/", 9)) {
        bus_host *h = bus_host_open_termios(path, baud, err, errcap);
        if (h)
            snprintf(h->note, sizeof h->note,
                     "termios: %.200s is a pseudo-terminal, which libserialport cannot open", real);
        return h;
    }

    char sp_err[256] = "";
    bus_host *h = bus_host_open_serialport(path, baud, sp_err, sizeof sp_err);
    if (h)
        return h;
    char t_err[256] = "";
    h = bus_host_open_termios(path, baud, t_err, sizeof t_err);
    if (h) {
        snprintf(h->note, sizeof h->note, "termios: libserialport failed (%s)", sp_err);
        return h;
    }
    snprintf(err, errcap, "%s; libserialport: %s", t_err, sp_err);
    return NULL;
}

void bus_host_close(bus_host *h)
{
    if (!h)
        return;
    if (h->kind == BUS_HOST_SERIALPORT && h->sp) {
        sp_close(h->sp);
        sp_free_port(h->sp);
    } else if (h->fd >= 0) {
        close(h->fd);
    }
    if (h->kind == BUS_HOST_FD && h->out_fd >= 0 && h->out_fd != h->fd)
        close(h->out_fd);
    if (h->listen_fd >= 0) {
        close(h->listen_fd);
        unlink(h->path);
    }
    free(h);
}
