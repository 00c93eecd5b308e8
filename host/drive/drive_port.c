/* drive_port.c: the servo end of `cilium drive` (see drive_port.h). */
#include "drive_port.h"

#include "bus_host.h"
#include "bus_serve.h"
#include "bus_virtual.h"
#include "servo.h"
#include "xl430.h"

#include <errno.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

struct drive_port {
    drive_port_kind kind;
    bus_virtual vt;   /* the virtual-clock transport (DRIVE_PORT_VIRTUAL) */
    bus_host *host;   /* path, or the pty slave (DRIVE_PORT_MOCK) */
    servo_bus *sb;    /* mock kinds */
    servo_unit *unit; /* the servo (its slot does not move) */
    uint8_t id;
    uint32_t baud;
    /* pty mock */
    pthread_t thr;
    int thr_started;
    pthread_mutex_t mu;
    atomic_int stop;
    int master, slave_hold;
    bus_serve *serve; /* the server of the pty's master end */
    char desc[1024];
};

/* ---- the pty mock: a thread serving the model on the master side (host/transport/bus_serve) ----
 */

static uint64_t mono_us(void)
{
    return bus_host_now_us();
}

static void *mock_thread(void *arg)
{
    drive_port *p = arg;
    while (!atomic_load(&p->stop)) {
        if (bus_serve_step(p->serve) == BUS_SERVE_DISCONNECT) {
            /* the disconnect fault: hang up (the slave then reads EIO / 0) */
            close(p->master);
            close(p->slave_hold);
            p->master = p->slave_hold = -1;
            return NULL;
        }
    }
    return NULL;
}

drive_port *drive_port_open(const drive_opts *o, char *err, size_t errlen)
{
    drive_port *p = calloc(1, sizeof *p);
    if (!p) {
        snprintf(err, errlen, "out of memory");
        return NULL;
    }
    p->id = o->id;
    p->baud = o->baud;
    p->master = p->slave_hold = -1;
    int is_virtual = !strcmp(o->port, "mock:virtual");
    int is_mock = !strcmp(o->port, "mock");
    if (!is_virtual && !is_mock) {
        p->kind = DRIVE_PORT_PATH;
        p->host = bus_host_open(o->port, o->baud, err, errlen);
        if (!p->host) {
            free(p);
            return NULL;
        }
        snprintf(p->desc, sizeof p->desc, "%s via %s%s%s", p->host->path,
                 bus_host_kind_name(p->host->kind), p->host->note[0] ? ": " : "", p->host->note);
        return p;
    }
    /* the in-process mock: one XL430 at the drive's ID and baud */
    int bv = xl430_baud_value(o->baud);
    if (bv < 0) {
        snprintf(err, errlen,
                 "--baud %u: not an XL430 rate (9600, 57600, 115200, 1000000, "
                 "2000000, 3000000, 4000000, 4500000)",
                 (unsigned)o->baud);
        free(p);
        return NULL;
    }
    p->sb = malloc(sizeof *p->sb);
    if (!p->sb) {
        snprintf(err, errlen, "out of memory");
        free(p);
        return NULL;
    }
    servo_plant plant;
    servo_plant_default(&plant);
    plant.ideal = o->ideal;
    servo_bus_init(p->sb, &plant, &o->faults);
    p->unit = servo_bus_add(p->sb, o->id, (uint8_t)bv);
    if (!p->unit) {
        snprintf(err, errlen, "mock: cannot add servo ID %u", (unsigned)o->id);
        free(p->sb);
        free(p);
        return NULL;
    }
    if (is_virtual) {
        p->kind = DRIVE_PORT_VIRTUAL;
        bus_virtual_init(&p->vt, p->sb, o->baud, 0);
        snprintf(p->desc, sizeof p->desc,
                 "in-process mock XL430 on a virtual clock (bytes at %u bit/s)", (unsigned)o->baud);
        return p;
    }
    p->kind = DRIVE_PORT_MOCK;
    pthread_mutex_init(&p->mu, NULL);
    char slave_path[128], perr[300];
    int ok = bus_serve_open_pty(o->baud, &p->master, &p->slave_hold, slave_path, sizeof slave_path,
                                perr, sizeof perr) == 0;
    if (!ok)
        snprintf(err, errlen, "mock: %s", perr);
    p->host = ok ? bus_host_open_termios(slave_path, o->baud, err, errlen) : NULL;
    if (!p->host) {
        drive_port_close(p);
        return NULL;
    }
    p->serve = malloc(sizeof *p->serve);
    if (!p->serve) {
        snprintf(err, errlen, "out of memory");
        drive_port_close(p);
        return NULL;
    }
    /* short sleeps: the drive's thread changes the load between the mock's steps */
    bus_serve_init(p->serve, p->sb, p->master, p->master);
    p->serve->is_pty = 1;
    p->serve->mu = &p->mu;
    p->serve->max_wait_us = 2000;
    p->serve->out_wait_us = 500;
    atomic_store(&p->stop, 0);
    if (pthread_create(&p->thr, NULL, mock_thread, p) != 0) {
        snprintf(err, errlen, "mock: cannot start its thread");
        drive_port_close(p);
        return NULL;
    }
    p->thr_started = 1;
    snprintf(p->desc, sizeof p->desc, "in-process mock XL430 on pty %s via termios (real time)",
             slave_path);
    return p;
}

void drive_port_close(drive_port *p)
{
    if (!p)
        return;
    if (p->thr_started) {
        atomic_store(&p->stop, 1);
        pthread_join(p->thr, NULL);
    }
    bus_host_close(p->host);
    if (p->master >= 0)
        close(p->master);
    if (p->slave_hold >= 0)
        close(p->slave_hold);
    if (p->kind == DRIVE_PORT_MOCK)
        pthread_mutex_destroy(&p->mu);
    free(p->serve);
    free(p->sb);
    free(p);
}

drive_port_kind drive_port_kind_of(const drive_port *p)
{
    return p->kind;
}

const bus_transport *drive_port_transport(drive_port *p)
{
    return p->kind == DRIVE_PORT_VIRTUAL ? &p->vt.transport : &p->host->transport;
}

void drive_port_bus_config(const drive_port *p, bus_config *c)
{
    if (p->kind == DRIVE_PORT_VIRTUAL) {
        c->baud = p->baud;
        c->latency_us = 0;
        return;
    }
    bus_host_config(p->host, c);
}

const char *drive_port_describe(const drive_port *p)
{
    return p->desc;
}

uint64_t drive_port_now_us(drive_port *p)
{
    return p->kind == DRIVE_PORT_VIRTUAL ? p->vt.now_us : mono_us();
}

int drive_port_sleep_until(drive_port *p, uint64_t t_us)
{
    if (p->kind == DRIVE_PORT_VIRTUAL) {
        bus_virtual_advance(&p->vt, t_us);
        return 0;
    }
    struct timespec ts = { (time_t)(t_us / 1000000u), (long)(t_us % 1000000u) * 1000 };
    int r = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL);
    return r == 0 ? 0 : -1;
}

void drive_port_set_load(drive_port *p, double torque_nm)
{
    if (p->kind == DRIVE_PORT_PATH)
        return;
    if (p->kind == DRIVE_PORT_MOCK)
        pthread_mutex_lock(&p->mu);
    servo_unit_set_load(p->unit, torque_nm);
    if (p->kind == DRIVE_PORT_MOCK)
        pthread_mutex_unlock(&p->mu);
}

int drive_port_model_value(drive_port *p, uint16_t addr)
{
    if (p->kind == DRIVE_PORT_PATH)
        return -1;
    if (p->kind == DRIVE_PORT_MOCK)
        pthread_mutex_lock(&p->mu);
    int v = (int)servo_unit_read_value(p->unit, addr, 1);
    if (p->kind == DRIVE_PORT_MOCK)
        pthread_mutex_unlock(&p->mu);
    return v;
}

int drive_port_model_torque(drive_port *p)
{
    return drive_port_model_value(p, XL430_ADDR_TORQUE_ENABLE);
}

int drive_port_model_hw_error(drive_port *p)
{
    return drive_port_model_value(p, XL430_ADDR_HARDWARE_ERROR_STATUS);
}

int drive_port_mock_stats(drive_port *p, servo_stats *out)
{
    memset(out, 0, sizeof *out);
    if (p->kind == DRIVE_PORT_PATH)
        return 0;
    if (p->kind == DRIVE_PORT_MOCK)
        pthread_mutex_lock(&p->mu);
    *out = p->sb->stats;
    if (p->kind == DRIVE_PORT_MOCK)
        pthread_mutex_unlock(&p->mu);
    return 1;
}
