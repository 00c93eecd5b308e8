/* bus_serve.h: the servo end of a real byte stream: a virtual XL430 bus (sim/servo) served on a
 * pair of descriptors in real time (CLOCK_MONOTONIC), the one server behind `cilium mock` (pty,
 * unix socket, stdio) and the in-process mock of `cilium drive --port mock` (a pty served by a
 * thread). Replies leave when the model has them due (return delay plus byte times at the
 * servo's baud); between bytes the server sleeps until the next one is due, at most
 * max_wait_us, so that timed faults fire on time.
 *
 * bus_serve_open_pty() makes the pseudo-terminal: a raw slave at the given rate, the master
 * non-blocking, and a slave descriptor of the server's own so that the master never sees EIO
 * while a client closes and reopens the slave (the DynamixelSDK does so to change the baud).
 *
 * Contract: the caller owns the servo_bus and the descriptors (bus_serve closes none of them)
 * and calls bus_serve_step() in a loop from one thread. When mu is not NULL every call into the
 * model is made holding it, so another thread may touch the model (the drive's load). Errors
 * are returned, never printed; the traffic log (when log is not NULL) gets one line per chunk:
 * time in s, "rx" or "tx", the count and the bytes in hex. */
#ifndef CILIUM_BUS_SERVE_H
#define CILIUM_BUS_SERVE_H

#include "servo.h"

#include <pthread.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

typedef enum {
    BUS_SERVE_OK = 0,
    BUS_SERVE_CLOSED,       /* the input ended (read 0) or failed (err_no) */
    BUS_SERVE_DISCONNECT,   /* the model's disconnect fault: hang up */
    BUS_SERVE_GONE,         /* nobody on the other end of the output: the bytes were dropped */
    BUS_SERVE_WRITE_FAILED, /* another write error (err_no) */
    BUS_SERVE_POLL_FAILED,  /* err_no */
    BUS_SERVE_DONE,         /* after input_ended: everything due has been sent */
    BUS_SERVE_ACCEPTED,     /* a client was accepted on accept_fd (rfd = wfd = it) */
} bus_serve_event;

typedef struct {
    servo_bus *b;
    int rfd, wfd;         /* input and output (the same fd for a pty or a socket); -1 none */
    int accept_fd;        /* a listening socket polled while rfd < 0, else -1 */
    int is_pty;           /* the client's baud is read from the pty (TCGETS2) on each input */
    int input_ended;      /* set by the caller after CLOSED to drain the output, then DONE */
    uint64_t t0;          /* CLOCK_MONOTONIC us at the model's time 0 */
    pthread_mutex_t *mu;  /* NULL, or held around every call into the model */
    FILE *log;            /* NULL, or the traffic log */
    uint32_t max_wait_us; /* longest sleep between steps */
    uint32_t out_wait_us; /* longest sleep while output is pending (the fd was full) */
    int err_no;           /* errno of the last failure */
    size_t out_len;
    uint8_t out[SERVO_OUT_CAP];
} bus_serve;

/* A server for b on descriptors rfd/wfd (accept_fd -1, no log, no mutex, 20 ms and 1 ms
 * waits, time 0 now). */
void bus_serve_init(bus_serve *s, servo_bus *b, int rfd, int wfd);

/* One round: send what is due, sleep until input or the next byte due, feed the input. */
bus_serve_event bus_serve_step(bus_serve *s);

/* A pty pair at bps (8N1 raw; a rate without a termios constant is left at 57600 and is seen
 * by the client's own setting): *master (non-blocking) and *slave_hold, the slave's path in
 * name[cap]. 0, or -1 with the reason in err. */
int bus_serve_open_pty(uint32_t bps, int *master, int *slave_hold, char *name, size_t cap,
                       char *err, size_t errlen);

/* The mocks' command-line set-up (cilium mock, with or without --board): the traffic log
 * (path "-": stderr; else a file, line-buffered; NULL path: no log) opened into *log, and
 * SIGINT/SIGTERM routed to on_stop with SIGPIPE ignored. Returns 0, or -1 with the reason in
 * err when the log cannot be opened (nothing installed then). Close a log that is not stderr
 * with bus_serve_close_log. */
int bus_serve_cli_setup(const char *log_path, FILE **log, void (*on_stop)(int), char *err,
                        size_t errlen);
void bus_serve_close_log(FILE *log);

/* One traffic-log line: time (s), dir ("rx" or "tx"), the count and the bytes in hex (nothing
 * when log is NULL or n is 0). The mock servo's and the virtual bootloader's logs alike. */
void bus_serve_log_bytes(FILE *log, uint64_t t_us, const char *dir, const uint8_t *p, size_t n);

#endif
