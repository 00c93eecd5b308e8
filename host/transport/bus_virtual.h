/* bus_virtual.h: a bus_transport (common/bus.h) to a virtual XL430 bus (sim/servo) on a virtual
 * clock, the one place where the host's bus talks to the servo model without a wire: bytes from
 * the host take their time on the line (10 bits each at the line's baud) and reach the model
 * together at the end of the last one; a read jumps the clock to the next reply byte the model
 * has due (or to the deadline) and hands out what is due. Nothing sleeps, so a run is
 * deterministic and as fast as the host computes. Used by `cilium drive --port mock:virtual`,
 * the benchmark and the bus tests.
 *
 * Contract: the caller owns the servo_bus and the bus_virtual (both outlive the transport's
 * use); bus_virtual_init() sets the transport with ctx = v. Times in us from the caller's
 * origin. The disconnect fault shows as -EPIPE on write and -EIO on read (what a pty that hung
 * up gives). set_baud changes the line's rate and tells the model which rate the client is at
 * (a servo at another rate does not hear it). Not thread-safe. */
#ifndef CILIUM_BUS_VIRTUAL_H
#define CILIUM_BUS_VIRTUAL_H

#include "bus.h"
#include "servo.h"

#include <stdint.h>

typedef struct {
    bus_transport transport; /* give &v->transport to bus_init() */
    servo_bus *sb;
    uint64_t now_us; /* the virtual clock */
    uint32_t baud;   /* line rate, bit/s */
    unsigned writes; /* write calls so far */
} bus_virtual;

void bus_virtual_init(bus_virtual *v, servo_bus *sb, uint32_t baud, uint64_t now_us);

/* Let time pass to t_us (no-op when it is past) and run the model up to it. */
void bus_virtual_advance(bus_virtual *v, uint64_t t_us);

#endif
