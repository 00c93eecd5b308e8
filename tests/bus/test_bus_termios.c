/* The termios transport on a real pty pair made here: bytes both ways in raw mode (no echo,
 * no newline translation), standard and custom line speeds read back from the master with
 * the kernel's own TCGETS2, input flush, the read deadline, and the automatic choice of
 * termios for a /dev/pts path and a symlink to it. */
#define _XOPEN_SOURCE 700
#include "bus_host.h"
#include "test.h"

#include <asm/termbits.h>
#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <time.h>
#include <unistd.h>

/* Let bytes written on the other side arrive. */
static void sleep_us(long us)
{
    struct timespec ts = { us / 1000000, (us % 1000000) * 1000 };
    nanosleep(&ts, NULL);
}

/* The slave's speed as the kernel reports it on the master (independent of bus_host). */
static uint32_t master_speed(int master)
{
    struct termios2 t;
    if (ioctl(master, TCGETS2, &t) != 0)
        return 0;
    return (uint32_t)t.c_ospeed;
}

static tcflag_t master_lflag(int master)
{
    struct termios2 t;
    if (ioctl(master, TCGETS2, &t) != 0)
        return (tcflag_t)~0u;
    return t.c_lflag;
}

/* Read what the master has within ms milliseconds. */
static size_t master_read(int master, uint8_t *buf, size_t cap, int ms)
{
    size_t got = 0;
    while (got < cap) {
        struct pollfd p = { .fd = master, .events = POLLIN };
        if (poll(&p, 1, ms) <= 0)
            break;
        ssize_t n = read(master, buf + got, cap - got);
        if (n <= 0)
            break;
        got += (size_t)n;
    }
    return got;
}

int main(void)
{
    int master = posix_openpt(O_RDWR | O_NOCTTY);
    CHECK(master >= 0);
    CHECK(grantpt(master) == 0 && unlockpt(master) == 0);
    const char *slave = ptsname(master);
    CHECK(slave != NULL);
    if (master < 0 || !slave)
        return test_summary();
    char slave_path[256];
    snprintf(slave_path, sizeof slave_path, "%s", slave);

    /* Automatic choice: a /dev/pts path gets termios, with the reason in the note. */
    char err[512] = "";
    bus_host *h = bus_host_open(slave_path, 57600, err, sizeof err);
    CHECK(h != NULL);
    if (!h) {
        fprintf(stderr, "open: %s\n", err);
        return test_summary();
    }
    CHECK_EQ(h->kind, BUS_HOST_TERMIOS);
    CHECK(strstr(h->note, "pseudo-terminal") != NULL);
    CHECK_EQ(master_speed(master), 57600);
    /* Raw: the slave's ECHO and ICANON are off. */
    CHECK((master_lflag(master) & (ECHO | ICANON | ISIG | IEXTEN)) == 0);
    const bus_transport *t = &h->transport;

    /* Host to master, every byte value (no output processing: \n stays \n). */
    uint8_t all[256], back[256];
    for (int i = 0; i < 256; i++)
        all[i] = (uint8_t)i;
    CHECK_EQ(t->write(t->ctx, all, sizeof all), 0);
    CHECK_EQ(master_read(master, back, sizeof back, 500), 256);
    CHECK(memcmp(all, back, sizeof all) == 0);

    /* Master to host, every byte value; nothing echoed back to the master. */
    CHECK_EQ(write(master, all, sizeof all), 256);
    size_t total = 0;
    while (total < sizeof back) {
        size_t got = 0;
        int r =
            t->read(t->ctx, back + total, sizeof back - total, &got, t->now_us(t->ctx) + 500000);
        if (r != 0 || got == 0)
            break;
        total += got;
    }
    CHECK_EQ(total, 256);
    CHECK(memcmp(all, back, sizeof all) == 0);
    CHECK_EQ(master_read(master, back, sizeof back, 50), 0);

    /* The deadline: nothing arrives, so the read returns no bytes, not before the deadline. */
    uint64_t deadline = t->now_us(t->ctx) + 30000;
    size_t got = 99;
    CHECK_EQ(t->read(t->ctx, back, sizeof back, &got, deadline), 0);
    CHECK_EQ(got, 0);
    CHECK(t->now_us(t->ctx) >= deadline);
    /* A deadline already past returns at once with what is there. */
    CHECK_EQ(write(master, "xy", 2), 2);
    sleep_us(20000);
    CHECK_EQ(t->read(t->ctx, back, sizeof back, &got, 0), 0);
    CHECK_EQ(got, 2);

    /* Flush drops unread input. */
    CHECK_EQ(write(master, "junk", 4), 4);
    sleep_us(20000);
    CHECK_EQ(t->flush_input(t->ctx), 0);
    CHECK_EQ(t->read(t->ctx, back, sizeof back, &got, t->now_us(t->ctx) + 20000), 0);
    CHECK_EQ(got, 0);

    /* Line speeds: a standard one and the XL430's 4.5 Mbaud (custom, BOTHER). */
    CHECK_EQ(t->set_baud(t->ctx, 1000000), 0);
    CHECK_EQ(master_speed(master), 1000000);
    CHECK_EQ(t->set_baud(t->ctx, 4500000), 0);
    CHECK_EQ(master_speed(master), 4500000);
    CHECK_EQ(h->baud, 4500000);
    uint32_t b = 0;
    CHECK_EQ(bus_host_tty_baud(master, &b), 0);
    CHECK_EQ(b, 4500000);
    /* bus_host_config: the baud, and no adapter latency for a pty. */
    bus_config c = bus_config_default();
    bus_host_config(h, &c);
    CHECK_EQ(c.baud, 4500000);
    CHECK_EQ(c.latency_us, 0);
    bus_host_close(h);

    /* A symlink to the pty (as `cilium mock --link PATH` makes) also gets termios. */
    char link_path[64];
    snprintf(link_path, sizeof link_path, "/tmp/cilium-test-pty-%d", (int)getpid());
    unlink(link_path);
    CHECK(symlink(slave_path, link_path) == 0);
    h = bus_host_open(link_path, 4500000, err, sizeof err);
    CHECK(h != NULL && h->kind == BUS_HOST_TERMIOS);
    CHECK_EQ(master_speed(master), 4500000);
    bus_host_close(h);
    unlink(link_path);

    /* libserialport itself cannot open a pty (docs/protocol.md section 5.4); the error names the
     * path. */
    h = bus_host_open_serialport(slave_path, 57600, err, sizeof err);
    CHECK(h == NULL);
    CHECK(strstr(err, slave_path) != NULL);
    bus_host_close(h);

    close(master);
    return test_summary();
}
