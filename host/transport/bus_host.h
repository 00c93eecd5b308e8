/* bus_host.h: the host's byte transports for the Protocol 2.0 bus (common/bus.h):
 *   serialport  libserialport, for real adapters (U2D2 = FTDI ttyUSB, OpenCR's USB CDC ttyACM)
 *   termios     POSIX termios with Linux TCSETS2/BOTHER for any rate, for pseudo-terminals
 *               (the mock, QEMU's -serial pty) and ttys libserialport cannot open
 *   socket      a Unix stream socket, client or server (the firmware under QEMU, tests)
 *   fd          a pair of descriptors, e.g. pipes to `cilium mock --stdio`, or "-" for this
 *               process's stdin and stdout
 * bus_host_open() picks one for a path: "-" is stdin/stdout; "unix:PATH" is a socket client;
 * /dev/pts/N or a symlink to it is termios (libserialport cannot open a pty,
 * docs/protocol.md section 5.4); anything else tries libserialport and falls back to termios,
 * keeping libserialport's reason in the note; the note also warns when an FTDI latency timer is 16
 * ms or more.
 *
 * Contract: a bus_host is allocated by an open function and freed by bus_host_close(); its
 * `transport` is ready for bus_init() and stays valid until the close. Errors are returned as
 * text in the caller's buffer (naming the path and the reason), never printed. The clock is
 * CLOCK_MONOTONIC. A transport's functions return 0 or -errno (the socket transport reports
 * a peer that closed as -EPIPE). Not thread-safe per handle. */
#ifndef CILIUM_BUS_HOST_H
#define CILIUM_BUS_HOST_H

#include "bus.h"

#include <stddef.h>
#include <stdint.h>

typedef enum {
    BUS_HOST_SERIALPORT,
    BUS_HOST_TERMIOS,
    BUS_HOST_SOCKET,
    BUS_HOST_FD,
} bus_host_kind;

/* An open transport. Fields other than `transport` are for reading. */
typedef struct bus_host {
    bus_transport transport; /* give &h->transport to bus_init() */
    bus_host_kind kind;
    char path[256]; /* as opened ("unix:" stripped for sockets) */
    char note[512]; /* why this transport was chosen (e.g. the fallback's reason); "" */
    int latency_ms; /* FTDI latency timer from sysfs, -1 unknown or not FTDI */
    uint32_t baud;  /* current line speed (bit/s); sockets only record it */
    int fd;         /* termios, socket: the descriptor; serialport: its handle; fd: input */
    int out_fd;     /* fd: output; termios, serialport: same as fd; socket: unused (-1) */
    void *sp;       /* serialport: struct sp_port * */
    int listen_fd;  /* socket server: the listening socket, else -1 */
} bus_host;

/* Short name of a kind: "serialport", "termios", "socket", "fd". */
const char *bus_host_kind_name(bus_host_kind k);

/* Open PATH at baud (8N1, raw) with the transport chosen as above. NULL on failure with the
 * reason in err[errcap] (e.g. "/dev/ttyUSB99: no such device (No such file or directory)"). */
bus_host *bus_host_open(const char *path, uint32_t baud, char *err, size_t errcap);

/* Open with one given transport. */
bus_host *bus_host_open_serialport(const char *path, uint32_t baud, char *err, size_t errcap);
bus_host *bus_host_open_termios(const char *path, uint32_t baud, char *err, size_t errcap);
bus_host *bus_host_open_socket(const char *path, char *err, size_t errcap);

/* A transport over descriptors in_fd (read) and out_fd (write), owned by the handle from now on
 * (closed at close; in_fd is made non-blocking). A line speed is only recorded. Writing to a
 * pipe whose reader is gone raises SIGPIPE: a program using pipes should ignore it. */
bus_host *bus_host_open_fds(int in_fd, int out_fd, const char *name, char *err, size_t errcap);

/* Socket server: bus_host_listen_socket() binds and listens on path (an existing socket file
 * is replaced); bus_host_accept() then waits up to timeout_ms (-1 forever) for a client and
 * makes the handle talk to it (a previous client is dropped), 0 or -errno. The transport
 * fails with -ENOTCONN until a client is accepted. The socket file is removed at close. */
bus_host *bus_host_listen_socket(const char *path, char *err, size_t errcap);
int bus_host_accept(bus_host *h, int timeout_ms, char *err, size_t errcap);

/* Close and free (NULL is fine). */
void bus_host_close(bus_host *h);

/* Adapt a bus_config to the handle: baud, and latency_us from the FTDI latency timer when
 * known (else 0 for ptys and sockets, 16 ms for other serial ports, the safe assumption). */
void bus_host_config(const bus_host *h, bus_config *c);

/* The FTDI latency timer (ms) of the tty behind path (a symlink such as /dev/serial/by-id/...
 * is resolved), read from SYSFS/bus/usb-serial/devices/<ttyname>/latency_timer; sysfs NULL is
 * "/sys". -1 when there is no such file (not an FTDI usb-serial device). */
int bus_host_ftdi_latency_ms(const char *sysfs, const char *path);

/* Read the line speed of a tty fd with TCGETS2 (works on a pty master: it reports the slave's
 * settings). 0 or -errno. */
int bus_host_tty_baud(int fd, uint32_t *baud);

/* Whether the tty behind fd really runs at want (within 2 %, the vendor SDK's tolerance for a
 * divisor): 0, or -EINVAL with the rate it reports in *actual (may be NULL). A driver may keep
 * its old rate and still report success, and libserialport passes that on. 0 when fd is no
 * tty that can tell. */
int bus_host_tty_baud_check(int fd, uint32_t want, uint32_t *actual);

/* Wait on fd until readable or deadline_us (CLOCK_MONOTONIC), then read up to cap bytes
 * without blocking. The shared read path of the fd-based transports. */
int bus_host_fd_read(int fd, uint8_t *buf, size_t cap, size_t *got, uint64_t deadline_us);

/* Write all n bytes to fd (waiting with poll while it is full; -ETIMEDOUT after 1 s stuck). */
int bus_host_fd_write(int fd, const uint8_t *data, size_t n);
/* The same; is_socket sends with MSG_NOSIGNAL (a closed peer gives -EPIPE, never SIGPIPE). */
int bus_host_fd_write_all(int fd, const uint8_t *data, size_t n, int is_socket);

/* Drop whatever input is queued on fd without waiting: 0 when nothing is left, -EPIPE at end of
 * input, else -errno. is_socket drains with recv(MSG_DONTWAIT), so it never blocks whatever the
 * descriptor's O_NONBLOCK; otherwise with read(), so fd must be non-blocking. */
int bus_host_fd_drain(int fd, int is_socket);

/* CLOCK_MONOTONIC in microseconds. */
uint64_t bus_host_now_us(void);

/* The transport functions every fd-based kind shares (ctx is the bus_host): read with
 * bus_host_fd_read() on h->fd, and the clock. */
int bus_host_tr_read(void *ctx, uint8_t *buf, size_t cap, size_t *got, uint64_t deadline_us);
uint64_t bus_host_tr_now(void *ctx);

/* A new handle of kind for path (copied into h->path), for the open functions: fd, out_fd and
 * listen_fd -1, latency_ms -1 (unknown), baud 57600, and the transport set from ops with
 * ctx = the handle. The caller fills in the rest. NULL with "<path>: out of memory" in err. */
bus_host *bus_host_new(bus_host_kind kind, const char *path, const bus_transport *ops, char *err,
                       size_t errcap);

#endif
