/* drive_port.h: the servo end of `cilium drive` (see drive.h for the kinds): a bus_transport,
 * the tick clock (now, sleep until an absolute deadline), and for the in-process mock the load
 * input and a look at the model's Torque Enable.
 *
 * Contract: drive_port_open() allocates, drive_port_close() frees and stops the mock thread.
 * Times in us on the port's clock: CLOCK_MONOTONIC for real ports, virtual time (from 0) for
 * mock:virtual. The functions are called from one thread (the drive's); the pty mock's own
 * thread shares the servo model under a mutex. */
#ifndef CILIUM_DRIVE_PORT_H
#define CILIUM_DRIVE_PORT_H

#include "bus.h"
#include "drive.h"

#include <stddef.h>
#include <stdint.h>

typedef enum {
    DRIVE_PORT_PATH = 0, /* a device or socket path through host/transport/bus_host */
    DRIVE_PORT_MOCK,     /* in-process mock on a pty pair, real time */
    DRIVE_PORT_VIRTUAL,  /* in-process mock on a virtual clock */
} drive_port_kind;

typedef struct drive_port drive_port;

/* Open the port o->port at o->baud (mock kinds: one XL430 with ID o->id at that baud, with
 * o->faults and o->ideal). NULL with the reason in err. */
drive_port *drive_port_open(const drive_opts *o, char *err, size_t errlen);
void drive_port_close(drive_port *p);

drive_port_kind drive_port_kind_of(const drive_port *p);
const bus_transport *drive_port_transport(drive_port *p);
/* Adapt the bus timing to the port (latency of the adapter, baud). */
void drive_port_bus_config(const drive_port *p, bus_config *c);
/* Text for the summary: the transport and why. */
const char *drive_port_describe(const drive_port *p);

uint64_t drive_port_now_us(drive_port *p);
/* Sleep until the absolute time (returns early, -1, when a signal interrupts a real sleep). */
int drive_port_sleep_until(drive_port *p, uint64_t t_us);

/* Mock kinds: external torque on the shaft (N m, CCW positive); no-op for a path. */
void drive_port_set_load(drive_port *p, double torque_nm);
/* Mock kinds: the model's Torque Enable (0/1) and hardware error status; -1 for a path. */
int drive_port_model_torque(drive_port *p);
int drive_port_model_hw_error(drive_port *p);
/* Mock kinds: any 1-byte register of the model; -1 for a path. */
int drive_port_model_value(drive_port *p, uint16_t addr);
/* Mock kinds: replies the mock dropped by the drop fault, and its stats; 0 for a path. */
int drive_port_mock_stats(drive_port *p, servo_stats *out);

#endif
