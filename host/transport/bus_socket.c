/* bus_socket.c: the Unix stream socket transport (bus_host.h), client and server, for the
 * firmware under QEMU (-serial unix:PATH) and for tests. A socket has no line speed: the baud
 * is only recorded, for the timeouts. A peer that closed reads as -EPIPE. */
#include "bus_host.h"

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

static int u_write(void *ctx, const uint8_t *data, size_t n)
{
    bus_host *h = ctx;
    if (h->fd < 0)
        return -ENOTCONN;
    /* send() with MSG_NOSIGNAL: a peer that closed is -EPIPE, not SIGPIPE */
    return bus_host_fd_write_all(h->fd, data, n, 1);
}

static int u_read(void *ctx, uint8_t *buf, size_t cap, size_t *got, uint64_t deadline_us)
{
    bus_host *h = ctx;
    *got = 0;
    if (h->fd < 0)
        return -ENOTCONN;
    return bus_host_fd_read(h->fd, buf, cap, got, deadline_us);
}

/* Drop whatever is queued without waiting (recv with MSG_DONTWAIT). */
static int u_flush(void *ctx)
{
    bus_host *h = ctx;
    if (h->fd < 0)
        return -ENOTCONN;
    return bus_host_fd_drain(h->fd, 1);
}

static int u_set_baud(void *ctx, uint32_t baud)
{
    bus_host *h = ctx;
    h->baud = baud;
    return 0;
}

/* A handle for a socket at path; fd and listen_fd set by the caller. */
static bus_host *new_handle(const char *path, char *err, size_t errcap)
{
    static const bus_transport ops = { .write = u_write,
                                       .read = u_read,
                                       .flush_input = u_flush,
                                       .set_baud = u_set_baud,
                                       .now_us = bus_host_tr_now };
    return bus_host_new(BUS_HOST_SOCKET, path, &ops, err, errcap);
}

static int make_addr(const char *path, struct sockaddr_un *a, char *err, size_t errcap)
{
    memset(a, 0, sizeof *a);
    a->sun_family = AF_UNIX;
    if (strlen(path) >= sizeof a->sun_path) {
        snprintf(err, errcap, "%s: socket path too long (at most %zu bytes)", path,
                 sizeof a->sun_path - 1);
        return -1;
    }
    memcpy(a->sun_path, path, strlen(path) + 1);
    return 0;
}

bus_host *bus_host_open_socket(const char *path, char *err, size_t errcap)
{
    struct sockaddr_un a;
    if (make_addr(path, &a, err, errcap) != 0)
        return NULL;
    int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd < 0) {
        snprintf(err, errcap, "%s: socket: %s", path, strerror(errno));
        return NULL;
    }
    if (connect(fd, (struct sockaddr *)&a, sizeof a) != 0) {
        snprintf(err, errcap, "%s: cannot connect: %s", path, strerror(errno));
        close(fd);
        return NULL;
    }
    fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK);
    bus_host *h = new_handle(path, err, errcap);
    if (!h) {
        close(fd);
        return NULL;
    }
    h->fd = fd;
    return h;
}

bus_host *bus_host_listen_socket(const char *path, char *err, size_t errcap)
{
    struct sockaddr_un a;
    if (make_addr(path, &a, err, errcap) != 0)
        return NULL;
    int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd < 0) {
        snprintf(err, errcap, "%s: socket: %s", path, strerror(errno));
        return NULL;
    }
    unlink(path); /* a stale socket file from an earlier run */
    if (bind(fd, (struct sockaddr *)&a, sizeof a) != 0 || listen(fd, 1) != 0) {
        snprintf(err, errcap, "%s: cannot listen: %s", path, strerror(errno));
        close(fd);
        return NULL;
    }
    bus_host *h = new_handle(path, err, errcap);
    if (!h) {
        close(fd);
        unlink(path);
        return NULL;
    }
    h->listen_fd = fd;
    return h;
}

int bus_host_accept(bus_host *h, int timeout_ms, char *err, size_t errcap)
{
    if (h->listen_fd < 0) {
        snprintf(err, errcap, "%s: not a listening socket", h->path);
        return -EINVAL;
    }
    struct pollfd p = { .fd = h->listen_fd, .events = POLLIN };
    int r;
    do
        r = poll(&p, 1, timeout_ms);
    while (r < 0 && errno == EINTR);
    if (r <= 0) {
        int e = r == 0 ? ETIMEDOUT : errno;
        snprintf(err, errcap, "%s: no client: %s", h->path, strerror(e));
        return -e;
    }
    int fd = accept(h->listen_fd, NULL, NULL);
    if (fd < 0) {
        int e = errno;
        snprintf(err, errcap, "%s: accept: %s", h->path, strerror(e));
        return -e;
    }
    fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK);
    if (h->fd >= 0)
        close(h->fd);
    h->fd = fd;
    return 0;
}
