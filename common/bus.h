/* bus.h: the Dynamixel Protocol 2.0 bus: a thin byte-transport interface and the
 * controller-side transactions over it (ping, broadcast ping, read, write, reg write/action,
 * sync write, sync read, fast sync read, bulk read, reboot, factory reset), with timeouts
 * computed from the line's timing, retries, resynchronisation and a precise reason for every
 * failure.
 * Shared by the host tool (transports in host/transport/bus_host.h) and the firmware (its UART
 * driver).
 *
 * Contract:
 * - Freestanding: no I/O of its own, no allocation, no globals, nothing printed. All state is
 *   in the caller-owned `bus` (configuration, statistics, details of the last failure) and in
 *   the caller-owned work buffer given to bus_init(). Not reentrant on one `bus`; distinct
 *   buses are independent. Not for ISRs (it blocks in transport->read until a deadline).
 * - Units: time in microseconds on the transport's monotonic clock (now_us), baud in bit/s,
 *   addresses and lengths in bytes of the control table, multi-byte values little-endian on
 *   the wire and native integers in the API.
 * - Errors: every transaction returns a bus_error; BUS_OK is 0. Details of the last
 *   transaction (status byte, the ID that answered, attempts, the transport's own code) are
 *   in bus.last. bus_error_name() gives a short constant text for each code.
 * - Replies: a transaction waits for a status packet only where the device sends one: not
 *   for the broadcast ID (0xFE) except ping and the group reads, and not for writes when the
 *   configured Status Return Level is below 2. A half-duplex adapter's echo of our own
 *   instruction packet and any packet that is not a status packet are skipped; garbage
 *   between packets is skipped byte by byte until a header is found (resynchronisation).
 *
 * Timeout of one attempt (bus_timeout_us(); the deadline counts from just before the write):
 *     timeout = latency_us + replies x return_delay_us
 *               + ceil((bytes_out + bytes_in) x 10 x 1e6 / baud) + margin_us
 *   bytes_out: the instruction packet as sent (stuffed); bytes_in: the expected reply bytes
 *   (11 + N per status packet with N parameters, plus the worst-case stuffing N/3 for
 *   stuffed replies); 10 bits per byte (8N1); replies: status packets expected (one per device
 *   of a group read; the devices answer one after another, each after its Return Delay
 *   Time). latency_us is the adapter's delivery delay (an FTDI U2D2 holds received bytes up
 *   to its latency timer, 16 ms by default, 1 ms when set; 0 for a UART or a pty); margin_us
 *   absorbs scheduling jitter. The vendor SDK instead uses 2 x 16 ms + 2 ms plus byte times.
 *
 * Retries: an attempt that fails on the line (timeout, CRC error, truncated or garbage
 * reply, wrong ID) is repeated up to config.retries more times, input flushed before each
 * write. A status error, an overflow, a transport error or a bad argument is not retried
 * (the device answered, or trying again cannot help). */
#ifndef CILIUM_BUS_H
#define CILIUM_BUS_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

/* Protocol 2.0 IDs. */
#define BUS_ID_MAX       252u  /* largest device ID */
#define BUS_ID_BROADCAST 0xFEu /* every device; answers only ping and the group reads */

/* Status packet ERR byte (docs/protocol.md section 2.4): bit 7 alert (Hardware Error Status(70) is
 * not zero), bits 6..0 the error number. */
#define BUS_STATUS_ALERT      0x80u
#define BUS_STATUS_ERROR_MASK 0x7Fu

/* Largest packet (header through CRC) the bus builds or accepts, as the vendor SDK and
 * Dynamixel2Arduino do; the XL430 control table (662 bytes) fits in one read. */
#define BUS_PACKET_MAX 1024u

/* Most devices in one group instruction (sync read/write, fast sync read, bulk read): the
 * bookkeeping of a group read lives on the stack (about 40 bytes per device). */
#define BUS_GROUP_MAX 32u

/* Work buffer that bus_init() needs so that any transaction within BUS_PACKET_MAX fits: one
 * instruction packet plus one received packet. A firmware with smaller transactions may
 * pass less: a transaction that does not fit fails with BUS_ERR_ARG before sending. */
#define BUS_WORK_SIZE (2u * BUS_PACKET_MAX)

/* Why a transaction failed. */
typedef enum {
    BUS_OK = 0,
    BUS_ERR_TIMEOUT,   /* no reply (nothing but skipped echo) before the deadline */
    BUS_ERR_CRC,       /* a reply was framed but its CRC did not match */
    BUS_ERR_WRONG_ID,  /* valid status packets came, but from an ID not asked (last.id) */
    BUS_ERR_STATUS,    /* the device answered with an error number (last.status, incl. alert) */
    BUS_ERR_ALERT,     /* the device answered with only the alert bit: data valid, hardware
                          error pending (read Hardware Error Status(70)) */
    BUS_ERR_TRUNCATED, /* a reply started but ended early, or had fewer parameters than asked */
    BUS_ERR_OVERFLOW,  /* a reply with more parameters than asked, or longer than the buffer */
    BUS_ERR_GARBAGE,   /* bytes came but no packet could be framed (often a baud mismatch) */
    BUS_ERR_TRANSPORT, /* the transport failed (last.transport_code holds its code) */
    BUS_ERR_ARG,       /* bad arguments: ID, length, NULL, or too big for the work buffer */
    BUS_ERR_COUNT
} bus_error;

/* The byte transport. Every function gets `ctx`; every function pointer is required except
 * set_baud (NULL: the transport's speed is fixed; bus_set_baud() then fails with
 * BUS_ERR_TRANSPORT). Return 0 on success and a negative transport-specific code on failure
 * (host transports use -errno); the code is kept in bus.last.transport_code. */
typedef struct {
    void *ctx;
    /* Queue all n bytes for sending (may return before they are on the wire). */
    int (*write)(void *ctx, const uint8_t *data, size_t n);
    /* Wait until at least one byte is available or now_us() >= deadline_us, then store up to
     * cap available bytes in buf and their count in *got (0 at the deadline is not an error). */
    int (*read)(void *ctx, uint8_t *buf, size_t cap, size_t *got, uint64_t deadline_us);
    /* Discard every byte received and not yet read. */
    int (*flush_input)(void *ctx);
    /* Change the line speed (bit/s). */
    int (*set_baud)(void *ctx, uint32_t baud);
    /* Monotonic time in microseconds. */
    uint64_t (*now_us)(void *ctx);
} bus_transport;

/* Timing and policy; bus_config_default() gives the values in brackets. */
typedef struct {
    uint32_t baud;            /* line speed (bit/s), for the timeout [57600] */
    uint32_t latency_us;      /* adapter latency (see the formula above) [16000] */
    uint32_t return_delay_us; /* the servos' Return Delay Time(9) x 2 us [500] */
    uint32_t margin_us;       /* added to every timeout [3000] */
    uint8_t retries;          /* extra attempts after a failed one on the line [2] */
    uint8_t return_level;     /* the servos' Status Return Level(68): 0 only ping answers,
                                 1 ping and read, 2 everything [2] */
} bus_config;

/* Counters since bus_init() (or since the caller zeroed them). */
typedef struct {
    uint32_t transactions;  /* transactions started */
    uint32_t attempts;      /* instruction packets sent */
    uint32_t retries;       /* attempts after the first */
    uint32_t timeouts;      /* attempts that ended without a reply */
    uint32_t crc_errors;    /* packets framed with a bad CRC */
    uint32_t wrong_ids;     /* status packets from an ID not asked */
    uint32_t truncated;     /* replies cut short or with too few parameters */
    uint32_t echoes;        /* non-status packets skipped (our own echo included) */
    uint32_t garbage_bytes; /* bytes skipped while looking for a header */
    uint32_t status_errors; /* replies with a non-zero ERR byte (alert included) */
    uint32_t transport_errors;
} bus_stats;

/* Details of the last transaction. */
typedef struct {
    bus_error error;    /* what the transaction returned */
    uint8_t status;     /* ERR byte of the reply behind BUS_ERR_STATUS/ALERT, else 0 */
    uint8_t id;         /* the device concerned: for BUS_ERR_WRONG_ID the ID that answered */
    uint8_t attempts;   /* attempts made (1 + retries used) */
    int transport_code; /* for BUS_ERR_TRANSPORT: the transport's negative code */
} bus_last;

/* One bus: transport, configuration, statistics and the work buffer (all caller-owned). */
typedef struct {
    const bus_transport *transport;
    bus_config config;
    bus_stats stats;
    bus_last last;
    uint8_t *work; /* instruction packet, then received bytes */
    size_t work_cap;
} bus;

/* A status packet's answer for one device of a group read. */
typedef struct {
    bus_error error; /* BUS_OK, BUS_ERR_STATUS/ALERT (status), or why it is missing */
    uint8_t status;  /* the device's ERR byte (0 when none came) */
} bus_reply;

/* One device of a bulk read: what to read and where to put it. */
typedef struct {
    uint8_t id;
    uint16_t addr;
    uint16_t len;
    uint8_t *data;   /* len bytes, caller-owned */
    bus_reply reply; /* filled by bus_bulk_read() */
} bus_bulk_item;

/* Ping reply. */
typedef struct {
    uint16_t model;   /* model number (XL430-W250: 1060) */
    uint8_t firmware; /* firmware version */
} bus_ping_info;

/* One device's answer to a broadcast ping. */
typedef struct {
    uint8_t id;
    uint8_t status; /* its ERR byte (0x80: alert) */
    bus_ping_info info;
} bus_ping_reply;

/* The defaults above. */
bus_config bus_config_default(void);

/* Set up b over transport t with work buffer work[cap] (BUS_WORK_SIZE covers every
 * transaction) and config (NULL: defaults). Statistics and last are zeroed. Returns BUS_ERR_ARG
 * when a pointer or a required transport function is missing. */
bus_error bus_init(bus *b, const bus_transport *t, uint8_t *work, size_t cap,
                   const bus_config *config);

/* Short constant name of an error code ("timeout", "CRC error", ...); never NULL. */
const char *bus_error_name(bus_error e);

/* Timeout of one attempt in microseconds by the formula in the header comment. Saturates at
 * UINT32_MAX. */
uint32_t bus_timeout_us(const bus_config *c, size_t bytes_out, size_t bytes_in, unsigned replies);

/* Change the line speed through the transport and the timeout's baud (config.baud). This does
 * not change the servo's Baud Rate(8) register: write that first, then call this. */
bus_error bus_set_baud(bus *b, uint32_t baud);

/* PING id (0..252). info may be NULL. */
bus_error bus_ping(bus *b, uint8_t id, bus_ping_info *info);

/* Broadcast PING: every device on the line answers (docs/protocol.md section 2.2). Waits the whole
 * window (window_us, or 0 for bus_scan_window_us()) and stores the first cap answers in found[] in
 * order of arrival; *count gets how many came (more than cap: BUS_ERR_OVERFLOW, the first cap
 * kept). The same ID twice means two devices share it. BUS_OK when at least one answered, else why
 * none did (timeout, garbage: perhaps another baud, CRC: answers that collided). Not retried. */
bus_error bus_ping_broadcast(bus *b, bus_ping_reply *found, size_t cap, size_t *count,
                             uint32_t window_us);

/* Default window of a broadcast ping: the timeout formula for 253 answers plus 3 ms a device,
 * the vendor SDK's allowance for ID-dependent answer slots (unverified on hardware). */
uint32_t bus_scan_window_us(const bus_config *c);

/* READ len (1..BUS_PACKET_MAX - 11) bytes at addr from id into data. */
bus_error bus_read(bus *b, uint8_t id, uint16_t addr, uint8_t *data, uint16_t len);
/* READ of a 1-, 2- or 4-byte item, decoded little-endian; *value untouched on failure. */
bus_error bus_read8(bus *b, uint8_t id, uint16_t addr, uint8_t *value);
bus_error bus_read16(bus *b, uint8_t id, uint16_t addr, uint16_t *value);
bus_error bus_read32(bus *b, uint8_t id, uint16_t addr, uint32_t *value);

/* WRITE len bytes to addr of id (or broadcast: no reply). */
bus_error bus_write(bus *b, uint8_t id, uint16_t addr, const uint8_t *data, uint16_t len);
bus_error bus_write8(bus *b, uint8_t id, uint16_t addr, uint8_t value);
bus_error bus_write16(bus *b, uint8_t id, uint16_t addr, uint16_t value);
bus_error bus_write32(bus *b, uint8_t id, uint16_t addr, uint32_t value);

/* REG_WRITE (stored until ACTION) and ACTION (applies it; broadcast: every device). */
bus_error bus_reg_write(bus *b, uint8_t id, uint16_t addr, const uint8_t *data, uint16_t len);
bus_error bus_action(bus *b, uint8_t id);

/* SYNC_WRITE len bytes at addr to n (1..BUS_GROUP_MAX) devices: device ids[k] gets
 * data[k*len .. k*len+len-1]. Broadcast; no reply. */
bus_error bus_sync_write(bus *b, uint16_t addr, uint16_t len, const uint8_t *ids, size_t n,
                         const uint8_t *data);

/* SYNC_READ (one status packet per device, in list order) or FAST_SYNC_READ (one combined
 * packet) of len bytes at addr from n (1..BUS_GROUP_MAX) distinct devices: device ids[k]'s
 * bytes go to data[k*len ..]. replies (n entries, may be NULL) gets each device's outcome.
 * Returns BUS_OK when every device answered without error, else the first failing device's
 * error in list order (the other devices' data is valid where their reply says BUS_OK or
 * BUS_ERR_ALERT); last.id names that device. Normal replies are matched by ID, in any order;
 * a fast reply cut short by a silent device still delivers the blocks before it. */
bus_error bus_sync_read(bus *b, uint16_t addr, uint16_t len, const uint8_t *ids, size_t n,
                        uint8_t *data, bus_reply *replies);
bus_error bus_fast_sync_read(bus *b, uint16_t addr, uint16_t len, const uint8_t *ids, size_t n,
                             uint8_t *data, bus_reply *replies);

/* BULK_READ: items[k] (n of them, 1..BUS_GROUP_MAX) reads its own addr/len from its own
 * (distinct) ID into items[k].data; items[k].reply gets its outcome. Returns as
 * bus_sync_read(). */
bus_error bus_bulk_read(bus *b, bus_bulk_item *items, size_t n);

/* REBOOT id (the device answers, then restarts; give it time before the next packet). */
bus_error bus_reboot(bus *b, uint8_t id);

/* FACTORY_RESET id with option 0xFF (everything), 0x01 (all but ID) or 0x02 (all but ID and
 * baud). */
bus_error bus_factory_reset(bus *b, uint8_t id, uint8_t option);

#endif
