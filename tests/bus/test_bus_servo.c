/* The bus end to end against the virtual XL430 (sim/servo) on a virtual clock, through the
 * host's virtual-clock transport (host/transport/bus_virtual: the bus's bytes reach servo_bus_rx()
 * after their time on the wire, the servo's come back when servo_bus_tx() says they are due).
 * Independent truths: the e-manual's factory values of the control table
 * (docs/protocol.md section 3), values written and read back through the model's own API, and the
 * model's reply timing (Return Delay Time plus 10 bit times a byte) against the bus's timeout
 * formula with no margin and no latency.
 */
#include "bus.h"
#include "bus_virtual.h"
#include "servo.h"
#include "test.h"
#include "xl430.h"

#include <string.h>

/* the servo bus and the virtual line to it (host/transport/bus_virtual) */
static servo_bus SB;
static bus_virtual L;
static uint8_t work[BUS_WORK_SIZE];
static bus B;

/* Two factory-fresh servos (IDs 1 and 2, 57 600 baud) and a bus whose timeout has no latency
 * and a 5 us margin (the microsecond rounding of this virtual line and of the model's byte
 * times): only the line's own timing, which the model must keep within. */
static void setup(const servo_faults *f)
{
    servo_plant plant;
    servo_plant_default(&plant);
    servo_bus_init(&SB, &plant, f);
    CHECK(servo_bus_add(&SB, 1, 1) != NULL);
    CHECK(servo_bus_add(&SB, 2, 1) != NULL);
    bus_virtual_init(&L, &SB, 57600, 1000);
    bus_config c = bus_config_default();
    c.baud = 57600;
    c.latency_us = 0;
    c.margin_us = 5;
    c.return_delay_us = 500; /* Return Delay Time(9) = 250 */
    c.retries = 0;
    CHECK_EQ(bus_init(&B, &L.transport, work, sizeof work, &c), BUS_OK);
}

static servo_faults one_fault(servo_fault_kind k, int32_t arg)
{
    servo_faults f;
    memset(&f, 0, sizeof f);
    f.on[k] = 1;
    f.arg[k] = arg;
    return f;
}

/* Ping and reads of every width against the e-manual's factory values. */
static void test_factory_values(void)
{
    setup(NULL);
    bus_ping_info info;
    CHECK_EQ(bus_ping(&B, 1, &info), BUS_OK);
    CHECK_EQ(info.model, 1060);
    CHECK(info.firmware >= 45); /* Fast Sync Read needs v45 */
    CHECK_EQ(bus_ping(&B, 2, &info), BUS_OK);
    CHECK_EQ(bus_ping(&B, 3, NULL), BUS_ERR_TIMEOUT);
    /* Broadcast ping: both, in ascending ID order, within the default window. */
    bus_ping_reply found[4];
    size_t n = 0;
    CHECK_EQ(bus_ping_broadcast(&B, found, 4, &n, 0), BUS_OK);
    CHECK_EQ(n, 2);
    CHECK(found[0].id == 1 && found[1].id == 2);
    CHECK(found[0].info.model == 1060 && found[1].info.model == 1060);

    uint8_t v8 = 0;
    uint16_t v16 = 0;
    uint32_t v32 = 0;
    CHECK_EQ(bus_read16(&B, 1, 0, &v16), BUS_OK);
    CHECK_EQ(v16, 1060);
    CHECK_EQ(bus_read8(&B, 2, 7, &v8), BUS_OK);
    CHECK_EQ(v8, 2);
    CHECK_EQ(bus_read8(&B, 1, 8, &v8), BUS_OK);
    CHECK_EQ(v8, 1);
    CHECK_EQ(bus_read8(&B, 1, 9, &v8), BUS_OK);
    CHECK_EQ(v8, 250);
    CHECK_EQ(bus_read8(&B, 1, 11, &v8), BUS_OK);
    CHECK_EQ(v8, 3);
    CHECK_EQ(bus_read8(&B, 1, 63, &v8), BUS_OK);
    CHECK_EQ(v8, 52);
    CHECK_EQ(bus_read16(&B, 1, 36, &v16), BUS_OK);
    CHECK_EQ(v16, 885);
    CHECK_EQ(bus_read32(&B, 1, 44, &v32), BUS_OK);
    CHECK_EQ(v32, 265);
    CHECK_EQ(bus_read32(&B, 2, 48, &v32), BUS_OK);
    CHECK_EQ(v32, 4095);
    /* N bytes: the gains 76..85 in one read: 1000, 100, 4000, 0, 640. */
    uint8_t g[10];
    CHECK_EQ(bus_read(&B, 1, 76, g, 10), BUS_OK);
    CHECK_EQ(g[0] | g[1] << 8, 1000);
    CHECK_EQ(g[2] | g[3] << 8, 100);
    CHECK_EQ(g[4] | g[5] << 8, 4000);
    CHECK_EQ(g[6] | g[7] << 8, 0);
    CHECK_EQ(g[8] | g[9] << 8, 640);
    /* The whole table in one read. */
    static uint8_t table[XL430_TABLE_SIZE];
    CHECK_EQ(bus_read(&B, 2, 0, table, XL430_TABLE_SIZE), BUS_OK);
    CHECK_EQ(table[0] | table[1] << 8, 1060);
    CHECK_EQ(table[7], 2);
    CHECK_EQ(B.stats.retries, 0);
}

/* Writes of every width, read back through the bus and through the model's own API. */
static void test_writes(void)
{
    setup(NULL);
    servo_unit *u1 = servo_bus_unit(&SB, 1), *u2 = servo_bus_unit(&SB, 2);
    uint8_t v8 = 0;
    uint16_t v16 = 0;
    uint32_t v32 = 0;
    CHECK_EQ(bus_write8(&B, 1, XL430_ADDR_LED, 1), BUS_OK);
    CHECK_EQ(bus_read8(&B, 1, XL430_ADDR_LED, &v8), BUS_OK);
    CHECK_EQ(v8, 1);
    CHECK_EQ(servo_unit_read_value(u1, XL430_ADDR_LED, 1), 1);
    CHECK_EQ(bus_write16(&B, 2, XL430_ADDR_POSITION_P_GAIN, 900), BUS_OK);
    CHECK_EQ(bus_read16(&B, 2, XL430_ADDR_POSITION_P_GAIN, &v16), BUS_OK);
    CHECK_EQ(v16, 900);
    CHECK_EQ(servo_unit_read_value(u2, XL430_ADDR_POSITION_P_GAIN, 2), 900);
    CHECK_EQ(bus_write32(&B, 1, XL430_ADDR_GOAL_POSITION, 3000), BUS_OK);
    CHECK_EQ(bus_read32(&B, 1, XL430_ADDR_GOAL_POSITION, &v32), BUS_OK);
    CHECK_EQ(v32, 3000);
    CHECK_EQ(servo_unit_read_value(u1, XL430_ADDR_GOAL_POSITION, 4), 3000);
    /* A signed 4-byte item: Homing Offset -1000 (EEPROM, torque off). */
    CHECK_EQ(bus_write32(&B, 1, XL430_ADDR_HOMING_OFFSET, (uint32_t)-1000), BUS_OK);
    CHECK_EQ(servo_unit_read_value(u1, XL430_ADDR_HOMING_OFFSET, 4), -1000);

    /* Reg write is held until ACTION; Registered Instruction(69) shows it. */
    uint8_t one = 1;
    CHECK_EQ(bus_reg_write(&B, 2, XL430_ADDR_LED, &one, 1), BUS_OK);
    CHECK_EQ(bus_read8(&B, 2, XL430_ADDR_LED, &v8), BUS_OK);
    CHECK_EQ(v8, 0);
    CHECK_EQ(bus_read8(&B, 2, XL430_ADDR_REGISTERED_INSTRUCTION, &v8), BUS_OK);
    CHECK_EQ(v8, 1);
    CHECK_EQ(bus_action(&B, 2), BUS_OK);
    CHECK_EQ(bus_read8(&B, 2, XL430_ADDR_LED, &v8), BUS_OK);
    CHECK_EQ(v8, 1);
    /* ACTION with nothing registered: Instruction Error. */
    CHECK_EQ(bus_action(&B, 2), BUS_ERR_STATUS);
    CHECK_EQ(B.last.status, 0x02);

    /* Errors the device reports: a value out of range (Operating Mode 2), EEPROM while torque
     * is on (Access Error). */
    CHECK_EQ(bus_write8(&B, 1, XL430_ADDR_OPERATING_MODE, 2), BUS_ERR_STATUS);
    CHECK_EQ(B.last.status & BUS_STATUS_ERROR_MASK, 0x04);
    CHECK_EQ(bus_write8(&B, 1, XL430_ADDR_TORQUE_ENABLE, 1), BUS_OK);
    CHECK_EQ(bus_write8(&B, 1, XL430_ADDR_OPERATING_MODE, 4), BUS_ERR_STATUS);
    CHECK_EQ(B.last.status & BUS_STATUS_ERROR_MASK, 0x07);

    /* Reboot: RAM back to its initial values (LED 0, torque off). */
    CHECK_EQ(bus_reboot(&B, 1), BUS_OK);
    CHECK_EQ(bus_read8(&B, 1, XL430_ADDR_LED, &v8), BUS_OK);
    CHECK_EQ(v8, 0);
    CHECK_EQ(bus_read8(&B, 1, XL430_ADDR_TORQUE_ENABLE, &v8), BUS_OK);
    CHECK_EQ(v8, 0);
    /* Factory reset keeping ID and baud: the P gain written above comes back to 640, and the
     * homing offset to 0. */
    CHECK_EQ(bus_factory_reset(&B, 1, 0x02), BUS_OK);
    CHECK_EQ(bus_read32(&B, 1, XL430_ADDR_HOMING_OFFSET, &v32), BUS_OK);
    CHECK_EQ(v32, 0);
    CHECK_EQ(B.stats.timeouts, 0);
}

/* Sync write, sync read, fast sync read and bulk read over both servos. */
static void test_group(void)
{
    setup(NULL);
    const uint8_t ids[2] = { 2, 1 };
    uint8_t goals[8];
    dxl_put_u32(goals, 1234);
    dxl_put_u32(goals + 4, 3840);
    CHECK_EQ(bus_sync_write(&B, XL430_ADDR_GOAL_POSITION, 4, ids, 2, goals), BUS_OK);
    CHECK_EQ(servo_unit_read_value(servo_bus_unit(&SB, 2), XL430_ADDR_GOAL_POSITION, 4), 1234);
    CHECK_EQ(servo_unit_read_value(servo_bus_unit(&SB, 1), XL430_ADDR_GOAL_POSITION, 4), 3840);

    uint8_t data[8];
    bus_reply rep[2];
    CHECK_EQ(bus_sync_read(&B, XL430_ADDR_GOAL_POSITION, 4, ids, 2, data, rep), BUS_OK);
    CHECK_EQ(dxl_get_u32(data), 1234);
    CHECK_EQ(dxl_get_u32(data + 4), 3840);
    memset(data, 0, sizeof data);
    CHECK_EQ(bus_fast_sync_read(&B, XL430_ADDR_GOAL_POSITION, 4, ids, 2, data, rep), BUS_OK);
    CHECK_EQ(dxl_get_u32(data), 1234);
    CHECK_EQ(dxl_get_u32(data + 4), 3840);
    CHECK(rep[0].error == BUS_OK && rep[1].error == BUS_OK);

    /* Present Position of both (signed 4 bytes) agrees with the model's shaft. */
    CHECK_EQ(bus_sync_read(&B, XL430_ADDR_PRESENT_POSITION, 4, ids, 2, data, rep), BUS_OK);
    CHECK_EQ((int32_t)dxl_get_u32(data),
             servo_unit_read_value(servo_bus_unit(&SB, 2), XL430_ADDR_PRESENT_POSITION, 4));

    uint8_t a[4], b[1];
    bus_bulk_item items[2] = { { 1, XL430_ADDR_GOAL_POSITION, 4, a, { BUS_OK, 0 } },
                               { 2, XL430_ADDR_ID, 1, b, { BUS_OK, 0 } } };
    CHECK_EQ(bus_bulk_read(&B, items, 2), BUS_OK);
    CHECK_EQ(dxl_get_u32(a), 3840);
    CHECK_EQ(b[0], 2);

    /* A listed servo that is absent: sync read names it; a fast sync read is cut there and the
     * first servo's block still arrives. */
    const uint8_t ids3[3] = { 1, 9, 2 };
    uint8_t d3[12];
    bus_reply r3[3];
    CHECK_EQ(bus_sync_read(&B, XL430_ADDR_GOAL_POSITION, 4, ids3, 3, d3, r3), BUS_ERR_TIMEOUT);
    CHECK_EQ(B.last.id, 9);
    CHECK(r3[0].error == BUS_OK && r3[2].error == BUS_OK);
    memset(d3, 0, sizeof d3);
    CHECK_EQ(bus_fast_sync_read(&B, XL430_ADDR_GOAL_POSITION, 4, ids3, 3, d3, r3),
             BUS_ERR_TRUNCATED);
    CHECK_EQ(B.last.id, 9);
    CHECK_EQ(r3[0].error, BUS_OK);
    CHECK_EQ(dxl_get_u32(d3), 3840);
}

/* Torque on and a goal: the servo moves; reading Present Position on the bus tracks it. */
static void test_motion(void)
{
    setup(NULL);
    CHECK_EQ(bus_write8(&B, 1, XL430_ADDR_TORQUE_ENABLE, 1), BUS_OK);
    uint32_t start = 0, pos = 0;
    CHECK_EQ(bus_read32(&B, 1, XL430_ADDR_PRESENT_POSITION, &start), BUS_OK);
    CHECK_EQ(bus_write32(&B, 1, XL430_ADDR_GOAL_POSITION, start + 500u), BUS_OK);
    /* Poll for up to 2 s of virtual time. */
    uint64_t until = L.now_us + 2000000u;
    uint8_t moving = 1;
    while (L.now_us < until) {
        L.now_us += 10000;
        CHECK_EQ(bus_read32(&B, 1, XL430_ADDR_PRESENT_POSITION, &pos), BUS_OK);
        CHECK_EQ(bus_read8(&B, 1, XL430_ADDR_MOVING, &moving), BUS_OK);
        if (!moving && (int32_t)(pos - start) > 400)
            break;
    }
    CHECK((int32_t)(pos - start) > 480 && (int32_t)(pos - start) < 520);
    CHECK_EQ(B.stats.timeouts, 0);
}

/* The line's faults, as the bus sees them. */
static void test_faults(void)
{
    uint32_t v = 0;
    /* Echo of every instruction: skipped. */
    servo_faults f = one_fault(SERVO_FAULT_ECHO, 0);
    setup(&f);
    CHECK_EQ(bus_read32(&B, 1, XL430_ADDR_VELOCITY_LIMIT, &v), BUS_OK);
    CHECK_EQ(v, 265);
    CHECK(B.stats.echoes >= 1);
    uint8_t data[8];
    CHECK_EQ(bus_fast_sync_read(&B, XL430_ADDR_VELOCITY_LIMIT, 4, (const uint8_t[]){ 1, 2 }, 2,
                                data, NULL),
             BUS_OK);
    /* A flipped bit in every reply's ERR byte: CRC error. */
    f = one_fault(SERVO_FAULT_CORRUPT, 8);
    setup(&f);
    B.config.retries = 2;
    CHECK_EQ(bus_ping(&B, 1, NULL), BUS_ERR_CRC);
    CHECK_EQ(B.last.attempts, 3);
    CHECK_EQ(B.stats.crc_errors, 3);
    /* Every second reply dropped: replies 2, 4, 6, ... never come, so every read after the first
     * loses its first reply and gets the next one on its retry. */
    f = one_fault(SERVO_FAULT_DROP, 2);
    setup(&f);
    B.config.retries = 1;
    for (int i = 0; i < 6; i++)
        CHECK_EQ(bus_read32(&B, 1, XL430_ADDR_VELOCITY_LIMIT, &v), BUS_OK);
    CHECK_EQ(B.stats.retries, 5);
    CHECK_EQ(B.stats.timeouts, 5);
    /* Replies with the wrong ID. */
    f = one_fault(SERVO_FAULT_WRONG_ID, 5);
    setup(&f);
    CHECK_EQ(bus_ping(&B, 1, NULL), BUS_ERR_WRONG_ID);
    CHECK_EQ(B.last.id, 5);
    /* Late by 40 ms: a timeout with the line's timing only; taken with a 50 ms margin. */
    f = one_fault(SERVO_FAULT_LATE, 40);
    setup(&f);
    CHECK_EQ(bus_ping(&B, 1, NULL), BUS_ERR_TIMEOUT);
    B.config.margin_us = 50000;
    CHECK_EQ(bus_ping(&B, 1, NULL), BUS_OK);
    /* Overload: the alert bit on every reply; data still valid; Hardware Error Status 0x20. */
    f = one_fault(SERVO_FAULT_OVERLOAD, 0);
    setup(&f);
    L.now_us += 5000;
    CHECK_EQ(bus_read32(&B, 1, XL430_ADDR_VELOCITY_LIMIT, &v), BUS_ERR_ALERT);
    CHECK_EQ(v, 265);
    CHECK(B.last.status & BUS_STATUS_ALERT);
    uint8_t hw = 0;
    CHECK_EQ(bus_read8(&B, 1, XL430_ADDR_HARDWARE_ERROR_STATUS, &hw), BUS_ERR_ALERT);
    CHECK_EQ(hw, 0x20);
}

/* Baud: the servo's register and the line must agree. */
static void test_baud(void)
{
    servo_faults f = one_fault(SERVO_FAULT_BAUD, 0);
    setup(&f);
    servo_bus_set_client_baud(&SB, 57600);
    /* Baud Rate(8) = 3 is 1 Mbps: the reply still comes at 57 600, then the servo switches. */
    CHECK_EQ(bus_write8(&B, 1, XL430_ADDR_BAUD_RATE, 3), BUS_OK);
    CHECK_EQ(bus_ping(&B, 1, NULL), BUS_ERR_TIMEOUT); /* we are still at 57 600 */
    CHECK_EQ(bus_set_baud(&B, 1000000), BUS_OK);
    CHECK_EQ(B.config.baud, 1000000);
    CHECK_EQ(bus_ping(&B, 1, NULL), BUS_OK);
    CHECK_EQ(bus_ping(&B, 2, NULL), BUS_ERR_TIMEOUT); /* servo 2 is still at 57 600 */
    /* At 1 Mbps and Return Delay Time 0, the formula still covers the whole-table reply. */
    CHECK_EQ(bus_write8(&B, 1, XL430_ADDR_RETURN_DELAY_TIME, 0), BUS_OK);
    B.config.return_delay_us = 0;
    uint8_t table[XL430_TABLE_SIZE];
    CHECK_EQ(bus_read(&B, 1, 0, table, XL430_TABLE_SIZE), BUS_OK);
    CHECK_EQ(table[XL430_ADDR_BAUD_RATE], 3);
}

int main(void)
{
    test_factory_values();
    test_writes();
    test_group();
    test_motion();
    test_faults();
    test_baud();
    return test_summary();
}
