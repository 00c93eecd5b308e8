/* bus_serialport.c: the libserialport transport (bus_host.h) for real adapters: U2D2
 * (FTDI, ttyUSB) and OpenCR's USB CDC port (ttyACM). Opens 8N1 without flow control at any
 * rate libserialport and the driver accept (on Linux it sets non-standard rates such as
 * 4.5 Mbaud through termios2). Reads wait on the port's descriptor with poll, so that the
 * deadline has the same microsecond meaning as in the other transports. */
#include "bus_host.h"

#include <errno.h>
#include <libserialport.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* libserialport's description of its last failure r. */
static void sp_reason(enum sp_return r, char *out, size_t cap)
{
    if (r == SP_ERR_FAIL) {
        char *m = sp_last_error_message();
        snprintf(out, cap, "%s", m ? m : "failed");
        if (m)
            sp_free_error_message(m);
    } else {
        snprintf(out, cap, "%s",
                 r == SP_ERR_ARG    ? "invalid argument or device not found"
                 : r == SP_ERR_MEM  ? "out of memory"
                 : r == SP_ERR_SUPP ? "not supported"
                                    : "error");
    }
}

/* Map a libserialport result to 0 or -errno. */
static int sp_code(enum sp_return r)
{
    if (r >= 0)
        return 0;
    if (r == SP_ERR_FAIL) {
        int e = sp_last_error_code();
        return e > 0 ? -e : -EIO;
    }
    return r == SP_ERR_MEM ? -ENOMEM : r == SP_ERR_SUPP ? -ENOTSUP : -EINVAL;
}

static int s_write(void *ctx, const uint8_t *data, size_t n)
{
    bus_host *h = ctx;
    enum sp_return r = sp_blocking_write(h->sp, data, n, 1000);
    if (r < 0)
        return sp_code(r);
    return (size_t)r == n ? 0 : -ETIMEDOUT;
}

static int s_flush(void *ctx)
{
    bus_host *h = ctx;
    return sp_code(sp_flush(h->sp, SP_BUF_INPUT));
}

static int s_set_baud(void *ctx, uint32_t baud)
{
    bus_host *h = ctx;
    if (baud > (uint32_t)0x7fffffff)
        return -EINVAL;
    int r = sp_code(sp_set_baudrate(h->sp, (int)baud));
    /* libserialport reports success even when the driver kept its old rate: check. */
    if (r == 0)
        r = bus_host_tty_baud_check(h->fd, baud, NULL);
    if (r == 0)
        h->baud = baud;
    return r;
}

bus_host *bus_host_open_serialport(const char *path, uint32_t baud, char *err, size_t errcap)
{
    char why[200];
    struct sp_port *port = NULL;
    enum sp_return r = sp_get_port_by_name(path, &port);
    if (r != SP_OK) {
        sp_reason(r, why, sizeof why);
        snprintf(err, errcap, "%s: %s", path, why);
        return NULL;
    }
    /* Open, then 8N1 without flow control, then the rate; the first failing step is named. */
    const char *step = "open";
    r = sp_open(port, SP_MODE_READ_WRITE);
    bool opened = r == SP_OK;
    struct sp_port_config *cfg = NULL;
    if (r == SP_OK) {
        step = "set 8N1";
        r = sp_new_config(&cfg);
    }
    if (r == SP_OK) {
        sp_set_config_bits(cfg, 8);
        sp_set_config_parity(cfg, SP_PARITY_NONE);
        sp_set_config_stopbits(cfg, 1);
        sp_set_config_flowcontrol(cfg, SP_FLOWCONTROL_NONE);
        r = sp_set_config(port, cfg);
    }
    if (cfg)
        sp_free_config(cfg);
    if (r == SP_OK) {
        step = "set the baud rate";
        r = baud > (uint32_t)0x7fffffff ? SP_ERR_ARG : sp_set_baudrate(port, (int)baud);
    }
    int fd = -1;
    if (r == SP_OK) {
        step = "get the descriptor";
        r = sp_get_port_handle(port, &fd);
    }
    if (r != SP_OK) {
        sp_reason(r, why, sizeof why);
        snprintf(err, errcap, "%s: cannot %s: %s", path, step, why);
        if (opened)
            sp_close(port);
        sp_free_port(port);
        return NULL;
    }
    /* libserialport reports success even when the driver kept its old rate: check. */
    uint32_t actual = 0;
    if (bus_host_tty_baud_check(fd, baud, &actual) != 0) {
        snprintf(err, errcap, "%s: cannot set %u baud: the driver runs at %u baud", path,
                 (unsigned)baud, (unsigned)actual);
        sp_close(port);
        sp_free_port(port);
        return NULL;
    }
    sp_flush(port, SP_BUF_BOTH);

    static const bus_transport ops = { .write = s_write,
                                       .read = bus_host_tr_read,
                                       .flush_input = s_flush,
                                       .set_baud = s_set_baud,
                                       .now_us = bus_host_tr_now };
    bus_host *h = bus_host_new(BUS_HOST_SERIALPORT, path, &ops, err, errcap);
    if (!h) {
        sp_close(port);
        sp_free_port(port);
        return NULL;
    }
    h->sp = port;
    h->fd = fd;
    h->out_fd = fd;
    h->baud = baud;
    h->latency_ms = bus_host_ftdi_latency_ms(NULL, path);
    return h;
}
