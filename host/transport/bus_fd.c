/* bus_fd.c: the descriptor-pair transport (bus_host.h): pipes to a child such as
 * `cilium mock --stdio`, or this process's stdin/stdout ("-"). No line speed: the baud is only
 * recorded, for the timeouts. End of input reads as -EPIPE. */
#include "bus_host.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static int f_write(void *ctx, const uint8_t *data, size_t n)
{
    bus_host *h = ctx;
    return bus_host_fd_write(h->out_fd, data, n);
}

/* Drop what is queued without waiting (in_fd is non-blocking: read). */
static int f_flush(void *ctx)
{
    bus_host *h = ctx;
    return bus_host_fd_drain(h->fd, 0);
}

static int f_baud(void *ctx, uint32_t baud)
{
    bus_host *h = ctx;
    h->baud = baud;
    return 0;
}

bus_host *bus_host_open_fds(int in_fd, int out_fd, const char *name, char *err, size_t errcap)
{
    int fl = fcntl(in_fd, F_GETFL);
    if (fl < 0 || fcntl(out_fd, F_GETFL) < 0) {
        snprintf(err, errcap, "%s: bad descriptor: %s", name, strerror(errno));
        return NULL;
    }
    if (fcntl(in_fd, F_SETFL, fl | O_NONBLOCK) != 0) {
        snprintf(err, errcap, "%s: cannot make input non-blocking: %s", name, strerror(errno));
        return NULL;
    }
    static const bus_transport ops = { .write = f_write,
                                       .read = bus_host_tr_read,
                                       .flush_input = f_flush,
                                       .set_baud = f_baud,
                                       .now_us = bus_host_tr_now };
    bus_host *h = bus_host_new(BUS_HOST_FD, name, &ops, err, errcap);
    if (!h)
        return NULL;
    h->fd = in_fd;
    h->out_fd = out_fd;
    return h;
}
