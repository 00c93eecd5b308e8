/* fw_servo.h: the XL430-W250 as the firmware drives it, over common/bus.h on the board's
 * Dynamixel UART: bring-up (identify, configure, torque on), one control cycle's goal write
 * and state read, torque off.
 *
 * Contract: fw_servo owns its bus, transport and work buffer (static in the caller; no
 * malloc). Every call blocks for at most one bus transaction per step (timeout from
 * fw_config.h, retries by the bus layer) and returns the bus layer's error unchanged. Units:
 * positions in ticks (0..4095, 2048 = 0 rad), velocity in 0.229 rpm units, load in 0.1 %
 * (control table units, docs/protocol.md section 3.2). Main loop only. */
#ifndef CILIUM_FW_SERVO_H
#define CILIUM_FW_SERVO_H

#include <stdbool.h>
#include <stdint.h>

#include "bus.h"
#include "fw_config.h"

/* What bring-up writes. */
typedef struct {
    uint8_t id;
    uint32_t baud;                 /* bus speed (the servo's Baud Rate register must match) */
    uint8_t return_delay;          /* Return Delay Time(9), 2 us units */
    uint8_t drive_mode;            /* Drive Mode(10) */
    uint32_t profile_velocity;     /* Profile Velocity(112); 0 = unlimited */
    uint32_t profile_acceleration; /* Profile Acceleration(108); 0 = unlimited */
    int32_t min_ticks, max_ticks;  /* Min/Max Position Limit(52/48): the rig's clamps */
} fw_servo_config;

/* Bring-up steps, in order (also the step a failure names). */
typedef enum {
    FW_STEP_PING = 0,
    FW_STEP_MODEL,
    FW_STEP_FIRMWARE,
    FW_STEP_TORQUE_OFF,
    FW_STEP_OPERATING_MODE,
    FW_STEP_DRIVE_MODE,
    FW_STEP_PROFILE_VELOCITY,
    FW_STEP_PROFILE_ACCELERATION,
    FW_STEP_MAX_POSITION_LIMIT,
    FW_STEP_MIN_POSITION_LIMIT,
    FW_STEP_RETURN_DELAY,
    FW_STEP_TORQUE_ON,
    FW_STEP_DONE
} fw_step;

typedef struct {
    bus bus;
    bus_transport transport;
    uint8_t work[2u * FW_DXL_PACKET_MAX];
    uint16_t model;   /* from the last bring-up's Model Number read */
    uint8_t firmware; /* Firmware Version */
} fw_servo;

/* Present state read each cycle (one READ of 126..135). */
typedef struct {
    int32_t position; /* Present Position(132), ticks */
    int32_t velocity; /* Present Velocity(128) */
    int16_t load;     /* Present Load(126) */
} fw_servo_state;

/* Set up the bus over the board's UART (no bus traffic). */
void fw_servo_init(fw_servo *s, const fw_servo_config *c);

/* Bring-up: ping, read model and firmware version, refuse anything but an XL430-W250,
 * torque off, operating mode 3, drive mode, profile velocity and acceleration, position
 * limits, return delay, torque on. Returns FW_STEP_DONE on success, else the failing step
 * with *err its bus error (BUS_OK with step FW_STEP_MODEL: the model number is wrong). */
fw_step fw_servo_bringup(fw_servo *s, const fw_servo_config *c, bus_error *err);

bus_error fw_servo_set_goal(fw_servo *s, uint8_t id, int32_t ticks);
bus_error fw_servo_read_state(fw_servo *s, uint8_t id, fw_servo_state *st);
bus_error fw_servo_torque(fw_servo *s, uint8_t id, bool on);
/* Read Torque Enable(64) back (alert replies carry valid data: success here). */
bus_error fw_servo_torque_state(fw_servo *s, uint8_t id, bool *on);
/* Hardware Error Status(70); the alert bit in the reply is expected, so BUS_ERR_ALERT with
 * the data read counts as success here. */
bus_error fw_servo_hw_error(fw_servo *s, uint8_t id, uint8_t *bits);

/* Short name of a step ("ping", "model", ...). */
const char *fw_step_name(fw_step step);

#endif
