/* bus_virtual.c: the virtual-clock transport to sim/servo (see bus_virtual.h). */
#include "bus_virtual.h"

#include <errno.h>

static int v_write(void *ctx, const uint8_t *data, size_t n)
{
    bus_virtual *v = ctx;
    v->writes++;
    if (servo_bus_disconnected(v->sb))
        return -EPIPE;
    v->now_us += ((uint64_t)n * 10u * 1000000u + v->baud - 1u) / v->baud;
    servo_bus_rx(v->sb, data, n, v->now_us);
    return 0;
}

/* Jump the clock to the next reply byte (or the deadline) and hand out what is due. */
static int v_read(void *ctx, uint8_t *buf, size_t cap, size_t *got, uint64_t deadline_us)
{
    bus_virtual *v = ctx;
    *got = 0;
    for (;;) {
        if (servo_bus_disconnected(v->sb))
            return -EIO;
        size_t n = servo_bus_tx(v->sb, v->now_us, buf, cap);
        if (n) {
            *got = n;
            return 0;
        }
        uint64_t next = servo_bus_next_tx_us(v->sb);
        if (next == UINT64_MAX || next > deadline_us) {
            bus_virtual_advance(v, deadline_us);
            return 0;
        }
        if (next > v->now_us)
            v->now_us = next;
    }
}

static int v_flush(void *ctx)
{
    bus_virtual *v = ctx;
    uint8_t junk[256];
    while (servo_bus_tx(v->sb, v->now_us, junk, sizeof junk) > 0) {
    }
    return 0;
}

static int v_baud(void *ctx, uint32_t baud)
{
    bus_virtual *v = ctx;
    v->baud = baud;
    servo_bus_set_client_baud(v->sb, baud);
    return 0;
}

static uint64_t v_now(void *ctx)
{
    return ((bus_virtual *)ctx)->now_us;
}

void bus_virtual_init(bus_virtual *v, servo_bus *sb, uint32_t baud, uint64_t now_us)
{
    v->sb = sb;
    v->now_us = now_us;
    v->baud = baud;
    v->writes = 0;
    v->transport.ctx = v;
    v->transport.write = v_write;
    v->transport.read = v_read;
    v->transport.flush_input = v_flush;
    v->transport.set_baud = v_baud;
    v->transport.now_us = v_now;
}

void bus_virtual_advance(bus_virtual *v, uint64_t t_us)
{
    if (t_us > v->now_us)
        v->now_us = t_us;
    servo_bus_advance(v->sb, v->now_us);
}
