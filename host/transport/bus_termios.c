/* bus_termios.c: the termios transport (bus_host.h) for pseudo-terminals and ttys that
 * libserialport cannot open. Raw 8N1 at any rate through Linux's termios2 (TCGETS2/TCSETS2
 * with BOTHER), so 4.5 Mbaud works wherever the driver allows it. <asm/termbits.h> clashes
 * with glibc's <termios.h>, so this file uses only the kernel's ioctl interface. */
#include "bus_host.h"

#include <asm/termbits.h>
#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <unistd.h>

int bus_host_tty_baud(int fd, uint32_t *baud)
{
    struct termios2 t;
    if (ioctl(fd, TCGETS2, &t) != 0)
        return -errno;
    *baud = (uint32_t)t.c_ospeed;
    return 0;
}

int bus_host_tty_baud_check(int fd, uint32_t want, uint32_t *actual)
{
    uint32_t got = 0;
    int r = bus_host_tty_baud(fd, &got);
    if (actual)
        *actual = r == 0 ? got : 0;
    if (r != 0)
        return 0; /* cannot tell: take the driver's word */
    uint32_t diff = got > want ? got - want : want - got;
    return diff <= want / 50u ? 0 : -EINVAL;
}

/* Raw mode, 8N1, no flow control, receiver on, modem lines ignored, both speeds `baud`. */
static int set_raw(int fd, uint32_t baud)
{
    struct termios2 t;
    if (ioctl(fd, TCGETS2, &t) != 0)
        return -errno;
    t.c_iflag = IGNPAR;
    t.c_oflag = 0;
    t.c_lflag = 0;
    t.c_cflag = CS8 | CREAD | CLOCAL | BOTHER | (BOTHER << IBSHIFT);
    t.c_ispeed = baud;
    t.c_ospeed = baud;
    memset(t.c_cc, 0, sizeof t.c_cc);
    t.c_cc[VMIN] = 0;
    t.c_cc[VTIME] = 0;
    if (ioctl(fd, TCSETS2, &t) != 0)
        return -errno;
    /* A driver may keep its old rate and still report success (an 8250 UART asked for more
     * than its clock allows): check what it really runs at. */
    return bus_host_tty_baud_check(fd, baud, NULL);
}

static int t_write(void *ctx, const uint8_t *data, size_t n)
{
    bus_host *h = ctx;
    return bus_host_fd_write(h->fd, data, n);
}

static int t_flush(void *ctx)
{
    bus_host *h = ctx;
    return ioctl(h->fd, TCFLSH, TCIFLUSH) == 0 ? 0 : -errno;
}

static int t_set_baud(void *ctx, uint32_t baud)
{
    bus_host *h = ctx;
    int r = set_raw(h->fd, baud);
    if (r == 0)
        h->baud = baud;
    return r;
}

bus_host *bus_host_open_termios(const char *path, uint32_t baud, char *err, size_t errcap)
{
    int fd = open(path, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) {
        snprintf(err, errcap, "%s: cannot open: %s", path, strerror(errno));
        return NULL;
    }
    struct termios2 probe;
    if (ioctl(fd, TCGETS2, &probe) != 0) {
        snprintf(err, errcap, "%s: not a serial device (%s)", path, strerror(errno));
        close(fd);
        return NULL;
    }
    int r = set_raw(fd, baud);
    if (r != 0) {
        uint32_t actual = 0;
        bus_host_tty_baud_check(fd, baud, &actual);
        if (r == -EINVAL && actual)
            snprintf(err, errcap, "%s: cannot set %u baud: the driver runs at %u baud", path,
                     (unsigned)baud, (unsigned)actual);
        else
            snprintf(err, errcap, "%s: cannot set raw mode at %u baud: %s", path, (unsigned)baud,
                     strerror(-r));
        close(fd);
        return NULL;
    }
    ioctl(fd, TCFLSH, TCIOFLUSH);
    static const bus_transport ops = { .write = t_write,
                                       .read = bus_host_tr_read,
                                       .flush_input = t_flush,
                                       .set_baud = t_set_baud,
                                       .now_us = bus_host_tr_now };
    bus_host *h = bus_host_new(BUS_HOST_TERMIOS, path, &ops, err, errcap);
    if (!h) {
        close(fd);
        return NULL;
    }
    h->fd = fd;
    h->out_fd = fd;
    h->baud = baud;
    h->latency_ms = bus_host_ftdi_latency_ms(NULL, path);
    return h;
}
