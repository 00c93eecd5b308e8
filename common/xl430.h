/* xl430.h: the Dynamixel XL430-W250 control table as data, its write rules, and its units.
 * Shared by the mock servo (sim/servo), the firmware (which drives a real one) and the host.
 *
 * What it gives:
 *   - xl430_items[]: ONE const table of every address 0..661 (docs/protocol.md sections 3.1-3.2):
 *     each named item with its size, access (R/RW), area (EEPROM/RAM), initial value, own range and
 *     unit, and the reserved gaps as XL430_ACCESS_NONE rows, so that the rows tile 0..661 exactly.
 *     The 56 indirect address slots and 56 indirect data slots are rows of their own.
 *   - lookup by address (xl430_find), generic little-endian get/set of 1, 2 or 4 bytes on a
 *     caller-owned table image of XL430_TABLE_SIZE (662) bytes;
 *   - xl430_check_write(): the error a real servo returns for a WRITE
 *     (docs/protocol.md sections 3.4, 2.4), resolving indirect data slots to the bytes they map;
 *     xl430_check_read() likewise;
 *   - address constants, the model number, the baud rate table and unit conversions with the
 *     exact constants of docs/protocol.md section 4.1.
 *
 * Contract: pure functions over caller-owned memory; no I/O, no allocation, no globals; every
 * function is reentrant and safe in an ISR. A table image is uint8_t[XL430_TABLE_SIZE], byte k
 * is control-table address k, multi-byte items little-endian, negative values two's
 * complement. Angles are in rad, times in s unless a name says otherwise (_us, _ms). */
#ifndef CILIUM_XL430_H
#define CILIUM_XL430_H

#include <stddef.h>
#include <stdint.h>

#define XL430_TABLE_SIZE   662u  /* addresses 0..661 */
#define XL430_MODEL_NUMBER 1060u /* 0x0424 */
#define XL430_EEPROM_END   64u   /* addresses below this are EEPROM */
/* Firmware version the mock reports: >= 45 has every feature used here
 * (docs/protocol.md section 3.2). */
#define XL430_FIRMWARE_VERSION_DEFAULT 46u

/* ---- Addresses (docs/protocol.md sections 3.1, 3.2) ---- */
#define XL430_ADDR_MODEL_NUMBER           0u
#define XL430_ADDR_MODEL_INFORMATION      2u
#define XL430_ADDR_FIRMWARE_VERSION       6u
#define XL430_ADDR_ID                     7u
#define XL430_ADDR_BAUD_RATE              8u
#define XL430_ADDR_RETURN_DELAY_TIME      9u
#define XL430_ADDR_DRIVE_MODE             10u
#define XL430_ADDR_OPERATING_MODE         11u
#define XL430_ADDR_SECONDARY_ID           12u
#define XL430_ADDR_PROTOCOL_TYPE          13u
#define XL430_ADDR_HOMING_OFFSET          20u
#define XL430_ADDR_MOVING_THRESHOLD       24u
#define XL430_ADDR_TEMPERATURE_LIMIT      31u
#define XL430_ADDR_MAX_VOLTAGE_LIMIT      32u
#define XL430_ADDR_MIN_VOLTAGE_LIMIT      34u
#define XL430_ADDR_PWM_LIMIT              36u
#define XL430_ADDR_VELOCITY_LIMIT         44u
#define XL430_ADDR_MAX_POSITION_LIMIT     48u
#define XL430_ADDR_MIN_POSITION_LIMIT     52u
#define XL430_ADDR_STARTUP_CONFIGURATION  60u
#define XL430_ADDR_SHUTDOWN               63u
#define XL430_ADDR_TORQUE_ENABLE          64u
#define XL430_ADDR_LED                    65u
#define XL430_ADDR_STATUS_RETURN_LEVEL    68u
#define XL430_ADDR_REGISTERED_INSTRUCTION 69u
#define XL430_ADDR_HARDWARE_ERROR_STATUS  70u
#define XL430_ADDR_VELOCITY_I_GAIN        76u
#define XL430_ADDR_VELOCITY_P_GAIN        78u
#define XL430_ADDR_POSITION_D_GAIN        80u
#define XL430_ADDR_POSITION_I_GAIN        82u
#define XL430_ADDR_POSITION_P_GAIN        84u
#define XL430_ADDR_FEEDFORWARD_2ND_GAIN   88u
#define XL430_ADDR_FEEDFORWARD_1ST_GAIN   90u
#define XL430_ADDR_BUS_WATCHDOG           98u
#define XL430_ADDR_GOAL_PWM               100u
#define XL430_ADDR_GOAL_VELOCITY          104u
#define XL430_ADDR_PROFILE_ACCELERATION   108u
#define XL430_ADDR_PROFILE_VELOCITY       112u
#define XL430_ADDR_GOAL_POSITION          116u
#define XL430_ADDR_REALTIME_TICK          120u
#define XL430_ADDR_MOVING                 122u
#define XL430_ADDR_MOVING_STATUS          123u
#define XL430_ADDR_PRESENT_PWM            124u
#define XL430_ADDR_PRESENT_LOAD           126u
#define XL430_ADDR_PRESENT_VELOCITY       128u
#define XL430_ADDR_PRESENT_POSITION       132u
#define XL430_ADDR_VELOCITY_TRAJECTORY    136u
#define XL430_ADDR_POSITION_TRAJECTORY    140u
#define XL430_ADDR_PRESENT_INPUT_VOLTAGE  144u
#define XL430_ADDR_PRESENT_TEMPERATURE    146u
#define XL430_ADDR_BACKUP_READY           147u
#define XL430_ADDR_INDIRECT_ADDRESS_1     168u /* slots 1..28: 168 + 2(k-1) */
#define XL430_ADDR_INDIRECT_DATA_1        224u /* slots 1..28: 224 + (k-1) */
#define XL430_ADDR_INDIRECT_ADDRESS_29    578u /* slots 29..56: 578 + 2(k-29) */
#define XL430_ADDR_INDIRECT_DATA_29       634u /* slots 29..56: 634 + (k-29) */
#define XL430_INDIRECT_SLOTS              56u

/* ---- Bit fields (docs/protocol.md section 3.3) ---- */
#define XL430_DRIVE_REVERSE        0x01u /* Drive Mode: reverse direction */
#define XL430_DRIVE_TIME_BASED     0x04u /* Drive Mode: time-based profile */
#define XL430_DRIVE_TORQUE_ON_GOAL 0x08u /* Drive Mode: goal write turns torque on */
#define XL430_DRIVE_VALID_BITS     0x0Du

#define XL430_MODE_VELOCITY 1u
#define XL430_MODE_POSITION 3u
#define XL430_MODE_EXTENDED 4u
#define XL430_MODE_PWM      16u

/* Hardware Error Status(70) and Shutdown(63) share these bits. */
#define XL430_HW_INPUT_VOLTAGE 0x01u
#define XL430_HW_OVERHEATING   0x04u
#define XL430_HW_ENCODER       0x08u
#define XL430_HW_ELECTRICAL    0x10u
#define XL430_HW_OVERLOAD      0x20u
#define XL430_HW_VALID_BITS    0x3Du

#define XL430_MOVING_IN_POSITION 0x01u
#define XL430_MOVING_PROFILE     0x02u
#define XL430_MOVING_FOLLOWING   0x08u
#define XL430_MOVING_TYPE_SHIFT  4u /* bits 4-5: 3 trapezoid, 2 triangle, 1 rectangle, 0 step */

#define XL430_BUS_WATCHDOG_TRIPPED  0xFFu   /* register 98 reads -1 after a trip */
#define XL430_EXTENDED_POSITION_MAX 1048575 /* Goal Position range in extended mode: +-this */

/* Status packet error numbers (docs/protocol.md section 2.4); the alert bit is or-ed on top. */
typedef enum {
    XL430_OK = 0,
    XL430_ERR_RESULT_FAIL = 1,
    XL430_ERR_INSTRUCTION = 2,
    XL430_ERR_CRC = 3,
    XL430_ERR_DATA_RANGE = 4,
    XL430_ERR_DATA_LENGTH = 5,
    XL430_ERR_DATA_LIMIT = 6,
    XL430_ERR_ACCESS = 7,
} xl430_error;
#define XL430_ERR_ALERT 0x80u

/* ---- The table ---- */
typedef enum {
    XL430_ACCESS_NONE = 0, /* reserved gap: any read or write is an Access Error */
    XL430_ACCESS_R = 1,
    XL430_ACCESS_RW = 3,
} xl430_access;

typedef enum {
    XL430_AREA_EEPROM = 0,
    XL430_AREA_RAM = 1,
} xl430_area;

/* Extra rule beyond the item's own min/max (checked by xl430_check_write). */
typedef enum {
    XL430_RULE_NONE = 0,
    XL430_RULE_GOAL_POSITION, /* mode 3: Min..Max Position Limit (limit error); mode 4: +-1048575 */
    XL430_RULE_GOAL_VELOCITY, /* |v| <= Velocity Limit(44) (limit error) */
    XL430_RULE_GOAL_PWM,      /* |pwm| <= PWM Limit(36) (limit error) */
    XL430_RULE_PROFILE_ACCEL, /* time-based profile: max 32737 instead of 32767 */
    XL430_RULE_OPERATING_MODE, /* one of 1, 3, 4, 16 */
    XL430_RULE_BITS,           /* value & ~max must be 0 (max is the mask of valid bits) */
    XL430_RULE_INDIRECT_ADDR,  /* 64..661 */
} xl430_rule;

typedef struct {
    uint16_t addr;     /* first address */
    uint16_t size;     /* bytes: 1, 2 or 4 (gaps: length of the gap) */
    uint8_t access;    /* xl430_access */
    uint8_t area;      /* xl430_area */
    uint8_t is_signed; /* 1: two's complement */
    uint8_t rule;      /* xl430_rule */
    const char *name;  /* e-manual name; "Reserved" for gaps */
    int32_t init;      /* factory value (0 where the manual gives "-") */
    int32_t min, max;  /* own range (Data Range Error outside); for XL430_RULE_BITS max is a mask */
    const char *unit;  /* e-manual unit, "" if none */
} xl430_item;

/* Every row, sorted by address, tiling 0..661 without overlap. */
extern const xl430_item xl430_items[];
extern const size_t xl430_item_count;

/* The row covering address addr (a named item or a gap), NULL when addr >= 662. */
const xl430_item *xl430_find(uint16_t addr);

/* Row for the named item starting exactly at addr; NULL if addr is not an item's first byte. */
const xl430_item *xl430_item_at(uint16_t addr);

/* ---- Generic access on a caller-owned image (no checks beyond bounds) ---- */
/* Little-endian unsigned value of size bytes (1, 2 or 4) at addr; 0 if out of the table. */
uint32_t xl430_get(const uint8_t *table, uint16_t addr, unsigned size);
/* Same, sign-extended from size bytes. */
int32_t xl430_get_signed(const uint8_t *table, uint16_t addr, unsigned size);
/* Store the low size bytes of value at addr, little-endian; ignored if out of the table. */
void xl430_set(uint8_t *table, uint16_t addr, unsigned size, uint32_t value);
/* Value of an item (sign-extended when the item is signed). */
int32_t xl430_item_value(const uint8_t *table, const xl430_item *item);

/* Fill the whole image with factory values: every item's init, gaps 0, Model Number 1060,
 * the given firmware version, Goal PWM = PWM Limit. */
void xl430_table_init(uint8_t *table, uint8_t firmware_version);
/* Reset only the RAM area (64..661) to its power-up values (reboot), keeping EEPROM; Goal PWM
 * becomes the (EEPROM) PWM Limit. Present values, Backup Ready and Goal Position are then the
 * caller's to set from its plant. */
void xl430_table_reset_ram(uint8_t *table);

/* Indirect data slot k (1..56) for address addr, 0 if addr is not an indirect data byte. */
unsigned xl430_indirect_data_slot(uint16_t addr);
/* The control-table address byte addr stands for: for an indirect data byte, the address held
 * in its indirect address slot; otherwise addr itself. */
uint16_t xl430_resolve(const uint8_t *table, uint16_t addr);

/* ---- Rules (docs/protocol.md section 3.4) ---- */
#define XL430_WRITE_VIA_SECONDARY 0x01u /* the packet was addressed to the secondary ID */

/* The error a real servo returns for WRITE of len bytes data[] at addr to this table, in the
 * manual's order: outside the table / reserved / read-only / EEPROM locked (torque on or via
 * secondary ID) -> Access; span covers part of an item (after resolving indirect slots) ->
 * Data Length; value outside the item's range -> Data Range; Goal Position/Velocity/PWM
 * outside their limit registers -> Data Limit; a goal while the bus watchdog is tripped ->
 * Data Range. XL430_OK means the whole write may be applied; nothing is ever half-applied.
 * flags: XL430_WRITE_VIA_SECONDARY. */
xl430_error xl430_check_write(const uint8_t *table, uint16_t addr, const uint8_t *data,
                              uint16_t len, unsigned flags);

/* Check, then apply (through indirect slots) if OK. Side effects of particular registers
 * (torque, mode changes, watchdog) are the caller's (sim/servo). */
xl430_error xl430_write(uint8_t *table, uint16_t addr, const uint8_t *data, uint16_t len,
                        unsigned flags);

/* READ of len bytes at addr: Access Error if any byte lies outside 0..661 (the newer manual);
 * reserved bytes inside the span read as 0 (docs/protocol.md section 3.2, [?]). len 0 is a Data
 * Length Error. */
xl430_error xl430_check_read(uint16_t addr, uint16_t len);

/* Copy len bytes at addr into out, resolving indirect data slots; call after
 * xl430_check_read() == XL430_OK. */
void xl430_read(const uint8_t *table, uint16_t addr, uint16_t len, uint8_t *out);

/* ---- Baud rate (register 8) ---- */
/* bit/s for register value 0..7, 0 if invalid. */
uint32_t xl430_baud_bps(uint8_t value);
/* Register value for exactly this bit/s, -1 if none. */
int xl430_baud_value(uint32_t bps);

/* ---- Units (docs/protocol.md section 4.1; exact) ---- */
#define XL430_TICKS_PER_REV     4096.0
#define XL430_POSITION_CENTRE   2048 /* ticks at 0 rad */
#define XL430_PI                3.14159265358979323846
#define XL430_RAD_PER_TICK      (2.0 * XL430_PI / XL430_TICKS_PER_REV)
#define XL430_VELOCITY_UNIT_RPM (60000.0 / (64.0 * 4096.0)) /* 0.2288818... rpm = 1/64 pulse/ms */
/* rad/s per velocity unit: (1000/64) pulse/s * rad/pulse */
#define XL430_VELOCITY_UNIT_RAD_S (1000.0 / 64.0 * XL430_RAD_PER_TICK)
/* rad/s^2 per acceleration unit: (1e6/4096) pulse/s^2 * rad/pulse (214.577 rev/min^2) */
#define XL430_ACCEL_UNIT_RAD_S2    (1.0e6 / 4096.0 * XL430_RAD_PER_TICK)
#define XL430_ACCEL_UNIT_REV_MIN2  (3.6e9 / (4096.0 * 4096.0))
#define XL430_PWM_FULL             885  /* Goal/Present PWM 885 = 100 % */
#define XL430_LOAD_FULL            1000 /* Present Load 1000 = 100 % of maximum torque */
#define XL430_VOLTAGE_UNIT_V       0.1
#define XL430_TEMPERATURE_UNIT_C   1.0 /* Present Temperature, Temperature Limit: 1 C */
#define XL430_RETURN_DELAY_UNIT_US 2u

/* Position ticks <-> rad, 2048 ticks = 0 rad (centre), CCW positive. */
double xl430_ticks_to_rad(int32_t ticks);
/* Nearest tick to rad, saturated to the int32 range. */
int32_t xl430_rad_to_ticks(double rad);
/* Velocity units <-> rad/s; the int version rounds to nearest and saturates. */
double xl430_vel_to_rad_s(int32_t units);
int32_t xl430_rad_s_to_vel(double rad_s);
/* Acceleration units (Profile Acceleration, velocity-based) <-> rad/s^2. */
double xl430_accel_to_rad_s2(int32_t units);
int32_t xl430_rad_s2_to_accel(double rad_s2);
/* PWM units <-> fraction of full duty (-1..1 for -885..885). */
double xl430_pwm_to_fraction(int32_t units);
int32_t xl430_fraction_to_pwm(double fraction);
/* Present Load units <-> fraction of maximum torque. */
double xl430_load_to_fraction(int32_t units);
int32_t xl430_fraction_to_load(double fraction);
/* Present Input Voltage units (0.1 V) <-> V. */
double xl430_voltage_to_v(int32_t units);
int32_t xl430_v_to_voltage(double volts);
/* Return Delay Time register (2 us units) -> microseconds. */
uint32_t xl430_return_delay_us(uint8_t value);

#endif
