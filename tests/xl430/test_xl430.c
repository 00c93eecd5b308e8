/* test_xl430.c: the control table against the ROBOTIS e-manual's XL430-W250 page
 * (emanual.robotis.com/docs/en/dxl/x/xl430-w250, transcribed here by hand), the write rules of
 * docs/protocol.md section 3.4, get/set, and round trips of the unit conversions. */
#include "test.h"
#include "xl430.h"

#include <string.h>

/* The e-manual's rows: address, size, access ('R' or 'W' for RW), initial value (-1 = "-"). */
typedef struct {
    int addr, size;
    char access;
    long init;
    const char *name;
} manual_row;

static const manual_row manual[] = {
    { 0, 2, 'R', 1060, "Model Number" },
    { 2, 4, 'R', -1, "Model Information" },
    { 6, 1, 'R', -1, "Firmware Version" },
    { 7, 1, 'W', 1, "ID" },
    { 8, 1, 'W', 1, "Baud Rate" },
    { 9, 1, 'W', 250, "Return Delay Time" },
    { 10, 1, 'W', 0, "Drive Mode" },
    { 11, 1, 'W', 3, "Operating Mode" },
    { 12, 1, 'W', 255, "Secondary(Shadow) ID" },
    { 13, 1, 'W', 2, "Protocol Type" },
    { 20, 4, 'W', 0, "Homing Offset" },
    { 24, 4, 'W', 10, "Moving Threshold" },
    { 31, 1, 'W', 72, "Temperature Limit" },
    { 32, 2, 'W', 140, "Max Voltage Limit" },
    { 34, 2, 'W', 60, "Min Voltage Limit" },
    { 36, 2, 'W', 885, "PWM Limit" },
    { 44, 4, 'W', 265, "Velocity Limit" },
    { 48, 4, 'W', 4095, "Max Position Limit" },
    { 52, 4, 'W', 0, "Min Position Limit" },
    { 60, 1, 'W', 0, "Startup Configuration" },
    { 63, 1, 'W', 52, "Shutdown" },
    { 64, 1, 'W', 0, "Torque Enable" },
    { 65, 1, 'W', 0, "LED" },
    { 68, 1, 'W', 2, "Status Return Level" },
    { 69, 1, 'R', 0, "Registered Instruction" },
    { 70, 1, 'R', 0, "Hardware Error Status" },
    { 76, 2, 'W', 1000, "Velocity I Gain" },
    { 78, 2, 'W', 100, "Velocity P Gain" },
    { 80, 2, 'W', 4000, "Position D Gain" },
    { 82, 2, 'W', 0, "Position I Gain" },
    { 84, 2, 'W', 640, "Position P Gain" },
    { 88, 2, 'W', 0, "Feedforward 2nd Gain" },
    { 90, 2, 'W', 0, "Feedforward 1st Gain" },
    { 98, 1, 'W', 0, "Bus Watchdog" },
    { 100, 2, 'W', -1, "Goal PWM" },
    { 104, 4, 'W', -1, "Goal Velocity" },
    { 108, 4, 'W', 0, "Profile Acceleration" },
    { 112, 4, 'W', 0, "Profile Velocity" },
    { 116, 4, 'W', -1, "Goal Position" },
    { 120, 2, 'R', -1, "Realtime Tick" },
    { 122, 1, 'R', 0, "Moving" },
    { 123, 1, 'R', 0, "Moving Status" },
    { 124, 2, 'R', -1, "Present PWM" },
    { 126, 2, 'R', -1, "Present Load" },
    { 128, 4, 'R', -1, "Present Velocity" },
    { 132, 4, 'R', -1, "Present Position" },
    { 136, 4, 'R', -1, "Velocity Trajectory" },
    { 140, 4, 'R', -1, "Position Trajectory" },
    { 144, 2, 'R', -1, "Present Input Voltage" },
    { 146, 1, 'R', -1, "Present Temperature" },
    { 147, 1, 'R', -1, "Backup Ready" },
};

static void test_against_manual(void)
{
    for (size_t i = 0; i < sizeof manual / sizeof manual[0]; i++) {
        const manual_row *m = &manual[i];
        const xl430_item *it = xl430_item_at((uint16_t)m->addr);
        if (!CHECK(it != NULL)) {
            fprintf(stderr, "    no item at %d (%s)\n", m->addr, m->name);
            continue;
        }
        CHECK(!strcmp(it->name, m->name));
        CHECK_EQ(it->size, m->size);
        CHECK_EQ(it->access, m->access == 'R' ? XL430_ACCESS_R : XL430_ACCESS_RW);
        CHECK_EQ(it->area, m->addr < 64 ? XL430_AREA_EEPROM : XL430_AREA_RAM);
        if (m->init >= 0)
            CHECK_EQ(it->init, m->init);
    }
    /* Indirect slots: address k at 168+2(k-1) (init 224+k-1) and 578+2(k-29) (init 634+k-29);
     * data k at 224+k-1 and 634+k-29, 1 byte, init 0; all RW. */
    for (int k = 1; k <= 56; k++) {
        int aa = k <= 28 ? 168 + 2 * (k - 1) : 578 + 2 * (k - 29);
        int da = k <= 28 ? 224 + (k - 1) : 634 + (k - 29);
        const xl430_item *ia = xl430_item_at((uint16_t)aa), *id = xl430_item_at((uint16_t)da);
        CHECK(ia && id);
        if (!ia || !id)
            continue;
        CHECK_EQ(ia->size, 2);
        CHECK_EQ(ia->init, da);
        CHECK_EQ(ia->min, 64);
        CHECK_EQ(ia->max, 661);
        CHECK_EQ(id->size, 1);
        CHECK_EQ(id->init, 0);
        CHECK_EQ(xl430_indirect_data_slot((uint16_t)da), k);
    }
    /* Manual ranges that the rules rely on. */
    CHECK_EQ(xl430_item_at(7)->max, 252);
    CHECK_EQ(xl430_item_at(9)->max, 254);
    CHECK_EQ(xl430_item_at(20)->min, -1044479);
    CHECK_EQ(xl430_item_at(20)->max, 1044479);
    CHECK_EQ(xl430_item_at(32)->min, 60);
    CHECK_EQ(xl430_item_at(36)->max, 885);
    CHECK_EQ(xl430_item_at(44)->max, 1023);
    CHECK_EQ(xl430_item_at(48)->max, 4095);
    CHECK_EQ(xl430_item_at(112)->max, 32767);
}

/* Rows tile 0..661; the reserved gaps are exactly docs/protocol.md section 3.2's list. */
static void test_tiling_and_gaps(void)
{
    static const int gaps[][2] = { { 14, 19 },   { 28, 30 },   { 38, 43 },  { 56, 59 }, { 61, 62 },
                                   { 66, 67 },   { 71, 75 },   { 86, 87 },  { 92, 97 }, { 99, 99 },
                                   { 102, 103 }, { 148, 167 }, { 252, 577 } };
    unsigned next = 0;
    size_t ngaps = 0;
    for (size_t i = 0; i < xl430_item_count; i++) {
        CHECK_EQ(xl430_items[i].addr, next);
        next += xl430_items[i].size;
        if (xl430_items[i].access == XL430_ACCESS_NONE) {
            if (CHECK(ngaps < sizeof gaps / sizeof gaps[0])) {
                CHECK_EQ(xl430_items[i].addr, gaps[ngaps][0]);
                CHECK_EQ(xl430_items[i].addr + xl430_items[i].size - 1, gaps[ngaps][1]);
            }
            ngaps++;
        }
    }
    CHECK_EQ(next, XL430_TABLE_SIZE);
    CHECK_EQ(ngaps, sizeof gaps / sizeof gaps[0]);
    for (unsigned a = 0; a < XL430_TABLE_SIZE; a++) {
        const xl430_item *it = xl430_find((uint16_t)a);
        CHECK(it && it->addr <= a && a < (unsigned)it->addr + it->size);
    }
    CHECK(xl430_find(662) == NULL);
    CHECK(xl430_item_at(117) == NULL); /* inside Goal Position */
    CHECK(xl430_item_at(14) == NULL);  /* gap */
    CHECK_EQ(XL430_ADDR_GOAL_POSITION, 116);
    CHECK_EQ(XL430_ADDR_PRESENT_POSITION, 132);
    CHECK_EQ(XL430_MODEL_NUMBER, 0x0424);
}

static void test_get_set_init(void)
{
    uint8_t t[XL430_TABLE_SIZE];
    xl430_table_init(t, 46);
    CHECK_EQ(t[0], 0x24);
    CHECK_EQ(t[1], 0x04);
    CHECK_EQ(xl430_get(t, 0, 2), 1060);
    CHECK_EQ(t[6], 46);
    CHECK_EQ(xl430_get(t, 84, 2), 640);
    CHECK_EQ(xl430_get(t, 100, 2), 885); /* Goal PWM = PWM Limit */
    CHECK_EQ(xl430_get(t, 168, 2), 224);
    CHECK_EQ(xl430_get(t, 632, 2), 661);
    xl430_set(t, 116, 4, 0xFDFFFF00u);
    CHECK_EQ(t[116], 0x00);
    CHECK_EQ(t[117], 0xFF);
    CHECK_EQ(t[118], 0xFF);
    CHECK_EQ(t[119], 0xFD);
    CHECK_EQ(xl430_get(t, 116, 4), 0xFDFFFF00u);
    xl430_set(t, 126, 2, (uint32_t)-1000);
    CHECK_EQ(xl430_get_signed(t, 126, 2), -1000);
    CHECK_EQ(xl430_item_value(t, xl430_item_at(126)), -1000);
    xl430_set(t, 98, 1, 0xFF);
    CHECK_EQ(xl430_get_signed(t, 98, 1), -1);
    CHECK_EQ(xl430_get(t, 661, 4), 0); /* out of the table */
    /* RAM reset keeps EEPROM. */
    t[7] = 9;
    t[65] = 1;
    xl430_table_reset_ram(t);
    CHECK_EQ(t[7], 9);
    CHECK_EQ(t[65], 0);
    CHECK_EQ(t[98], 0);
}

static xl430_error wr(uint8_t *t, uint16_t addr, unsigned size, int32_t v, unsigned flags)
{
    uint8_t d[4];
    for (unsigned k = 0; k < size; k++)
        d[k] = (uint8_t)((uint32_t)v >> (8 * k));
    return xl430_write(t, addr, d, (uint16_t)size, flags);
}

static void test_write_rules(void)
{
    uint8_t t[XL430_TABLE_SIZE];
    xl430_table_init(t, 46);
    /* 1. Outside the table, reserved gaps. */
    CHECK_EQ(wr(t, 660, 4, 0, 0), XL430_ERR_ACCESS);
    CHECK_EQ(wr(t, 14, 1, 0, 0), XL430_ERR_ACCESS);
    CHECK_EQ(wr(t, 102, 2, 0, 0), XL430_ERR_ACCESS); /* Goal Current exists only on the XM430 */
    /* 2. Read-only. */
    CHECK_EQ(wr(t, 0, 2, 1, 0), XL430_ERR_ACCESS);
    CHECK_EQ(wr(t, 132, 4, 0, 0), XL430_ERR_ACCESS);
    CHECK_EQ(wr(t, 69, 1, 1, 0), XL430_ERR_ACCESS);
    /* A span that crosses a read-only byte is rejected whole, nothing applied. */
    {
        uint8_t d[6] = { 1, 1, 0, 0, 9, 9 }; /* 64, 65, 66(gap)... */
        CHECK_EQ(xl430_write(t, 64, d, 6, 0), XL430_ERR_ACCESS);
        CHECK_EQ(t[64], 0);
        CHECK_EQ(t[65], 0);
    }
    /* 3. EEPROM lock: torque on, or via the secondary ID. */
    CHECK_EQ(wr(t, 7, 1, 5, XL430_WRITE_VIA_SECONDARY), XL430_ERR_ACCESS);
    CHECK_EQ(wr(t, 7, 1, 5, 0), XL430_OK);
    CHECK_EQ(t[7], 5);
    CHECK_EQ(wr(t, 64, 1, 1, 0), XL430_OK);
    CHECK_EQ(wr(t, 7, 1, 6, 0), XL430_ERR_ACCESS);
    CHECK_EQ(wr(t, 48, 4, 3000, 0), XL430_ERR_ACCESS);
    CHECK_EQ(wr(t, 65, 1, 1, XL430_WRITE_VIA_SECONDARY), XL430_OK); /* RAM is fine */
    CHECK_EQ(wr(t, 64, 1, 0, 0), XL430_OK);
    /* 4. Part of an item. */
    CHECK_EQ(wr(t, 116, 2, 100, 0), XL430_ERR_DATA_LENGTH);
    CHECK_EQ(wr(t, 117, 1, 1, 0), XL430_ERR_DATA_LENGTH);
    CHECK_EQ(wr(t, 84, 1, 1, 0), XL430_ERR_DATA_LENGTH);
    /* 5. Own range. */
    CHECK_EQ(wr(t, 7, 1, 253, 0), XL430_ERR_DATA_RANGE);
    CHECK_EQ(wr(t, 8, 1, 8, 0), XL430_ERR_DATA_RANGE);
    CHECK_EQ(wr(t, 9, 1, 255, 0), XL430_ERR_DATA_RANGE);
    CHECK_EQ(wr(t, 11, 1, 2, 0), XL430_ERR_DATA_RANGE);
    CHECK_EQ(wr(t, 11, 1, 16, 0), XL430_OK);
    CHECK_EQ(wr(t, 11, 1, 3, 0), XL430_OK);
    CHECK_EQ(wr(t, 10, 1, 2, 0), XL430_ERR_DATA_RANGE); /* bit 1 does not exist */
    CHECK_EQ(wr(t, 10, 1, 13, 0), XL430_OK);
    CHECK_EQ(wr(t, 10, 1, 0, 0), XL430_OK);
    CHECK_EQ(wr(t, 32, 2, 59, 0), XL430_ERR_DATA_RANGE);
    CHECK_EQ(wr(t, 20, 4, 1044480, 0), XL430_ERR_DATA_RANGE);
    CHECK_EQ(wr(t, 20, 4, -1044479, 0), XL430_OK);
    CHECK_EQ(wr(t, 84, 2, 16384, 0), XL430_ERR_DATA_RANGE);
    CHECK_EQ(wr(t, 64, 1, 2, 0), XL430_ERR_DATA_RANGE);
    CHECK_EQ(wr(t, 168, 2, 63, 0), XL430_ERR_DATA_RANGE);
    CHECK_EQ(wr(t, 108, 4, 32767, 0), XL430_OK);
    CHECK_EQ(wr(t, 10, 1, XL430_DRIVE_TIME_BASED, 0), XL430_OK);
    CHECK_EQ(wr(t, 108, 4, 32767, 0), XL430_ERR_DATA_RANGE); /* time-based: max 32737 */
    CHECK_EQ(wr(t, 108, 4, 32737, 0), XL430_OK);
    CHECK_EQ(wr(t, 10, 1, 0, 0), XL430_OK);
    /* 6. Limit registers. */
    CHECK_EQ(wr(t, 52, 4, 1000, 0), XL430_OK);
    CHECK_EQ(wr(t, 48, 4, 3000, 0), XL430_OK);
    CHECK_EQ(wr(t, 116, 4, 999, 0), XL430_ERR_DATA_LIMIT);
    CHECK_EQ(wr(t, 116, 4, 3001, 0), XL430_ERR_DATA_LIMIT);
    CHECK_EQ(wr(t, 116, 4, 3000, 0), XL430_OK);
    CHECK_EQ(wr(t, 11, 1, 4, 0), XL430_OK); /* extended: limits ignored, +-1048575 */
    CHECK_EQ(wr(t, 116, 4, -500000, 0), XL430_OK);
    CHECK_EQ(wr(t, 116, 4, 1048576, 0), XL430_ERR_DATA_RANGE);
    CHECK_EQ(wr(t, 11, 1, 3, 0), XL430_OK);
    CHECK_EQ(wr(t, 104, 4, 265, 0), XL430_OK);
    CHECK_EQ(wr(t, 104, 4, -266, 0), XL430_ERR_DATA_LIMIT);
    CHECK_EQ(wr(t, 104, 4, 1024, 0), XL430_ERR_DATA_RANGE);
    CHECK_EQ(wr(t, 36, 2, 500, 0), XL430_OK);
    CHECK_EQ(wr(t, 100, 2, -501, 0), XL430_ERR_DATA_LIMIT);
    CHECK_EQ(wr(t, 100, 2, -500, 0), XL430_OK);
    /* A limit written in the same packet counts with its new value. */
    {
        uint8_t d[8] = { 0 };
        xl430_set(d, 0, 4, 4095); /* 48: Max Position Limit */
        xl430_set(d, 4, 4, 0);    /* 52: Min Position Limit */
        CHECK_EQ(xl430_write(t, 48, d, 8, 0), XL430_OK);
    }
    /* Bus watchdog tripped: goals give Data Range. */
    t[98] = XL430_BUS_WATCHDOG_TRIPPED;
    CHECK_EQ(wr(t, 116, 4, 2000, 0), XL430_ERR_DATA_RANGE);
    CHECK_EQ(wr(t, 104, 4, 0, 0), XL430_ERR_DATA_RANGE);
    CHECK_EQ(wr(t, 98, 1, 0, 0), XL430_OK);
    CHECK_EQ(wr(t, 116, 4, 2000, 0), XL430_OK);
    CHECK_EQ(wr(t, 98, 1, 128, 0), XL430_ERR_DATA_RANGE);
    /* A write of 0 bytes. */
    CHECK_EQ(xl430_write(t, 65, NULL, 0, 0), XL430_ERR_DATA_LENGTH);
}

static void test_indirect(void)
{
    uint8_t t[XL430_TABLE_SIZE];
    xl430_table_init(t, 46);
    /* Map Goal Position (116..119) to Indirect Data 1..4, LED to 5, Present Position to 29..32. */
    for (int k = 0; k < 4; k++)
        CHECK_EQ(wr(t, (uint16_t)(168 + 2 * k), 2, 116 + k, 0), XL430_OK);
    CHECK_EQ(wr(t, 176, 2, 65, 0), XL430_OK);
    for (int k = 0; k < 4; k++)
        CHECK_EQ(wr(t, (uint16_t)(578 + 2 * k), 2, 132 + k, 0), XL430_OK);
    CHECK_EQ(xl430_resolve(t, 224), 116);
    CHECK_EQ(xl430_resolve(t, 634), 132);
    /* Write the goal through data 1..4: lands in 116. */
    CHECK_EQ(wr(t, 224, 4, 1234, 0), XL430_OK);
    CHECK_EQ(xl430_get(t, 116, 4), 1234);
    /* Half of it: Data Length; a goal beyond the limit: Data Limit; LED 2: Data Range. */
    CHECK_EQ(wr(t, 224, 2, 7, 0), XL430_ERR_DATA_LENGTH);
    CHECK_EQ(wr(t, 224, 4, 5000, 0), XL430_ERR_DATA_LIMIT);
    CHECK_EQ(wr(t, 228, 1, 2, 0), XL430_ERR_DATA_RANGE);
    CHECK_EQ(wr(t, 228, 1, 1, 0), XL430_OK);
    CHECK_EQ(t[65], 1);
    /* Read through 634..637 sees Present Position; writing it is an Access Error. */
    xl430_set(t, 132, 4, 0x01020304u);
    uint8_t out[4];
    CHECK_EQ(xl430_check_read(634, 4), XL430_OK);
    xl430_read(t, 634, 4, out);
    CHECK_EQ(out[0], 4);
    CHECK_EQ(out[3], 1);
    CHECK_EQ(wr(t, 634, 4, 0, 0), XL430_ERR_ACCESS);
    /* Reads. */
    CHECK_EQ(xl430_check_read(0, 662), XL430_OK);
    CHECK_EQ(xl430_check_read(661, 2), XL430_ERR_ACCESS);
    CHECK_EQ(xl430_check_read(700, 1), XL430_ERR_ACCESS);
    CHECK_EQ(xl430_check_read(10, 0), XL430_ERR_DATA_LENGTH);
}

static void test_units(void)
{
    CHECK_NEAR(xl430_ticks_to_rad(2048), 0.0, 0);
    CHECK_NEAR(xl430_ticks_to_rad(2048 + 1024), XL430_PI / 2, 1e-15);
    CHECK_NEAR(xl430_ticks_to_rad(0), -XL430_PI, 1e-15);
    for (int32_t k = -300000; k <= 300000; k += 997)
        CHECK_EQ(xl430_rad_to_ticks(xl430_ticks_to_rad(k)), k);
    CHECK_EQ(xl430_rad_to_ticks(1e30), INT32_MAX);
    /* 1 velocity unit = 0.229 rpm = 1/64 pulse/ms. */
    CHECK_NEAR(XL430_VELOCITY_UNIT_RPM, 0.229, 0.0003);
    CHECK_NEAR(xl430_vel_to_rad_s(1) * 60.0 / (2 * XL430_PI), 60000.0 / (64 * 4096), 1e-15);
    CHECK_NEAR(xl430_vel_to_rad_s(64), 1000.0 * XL430_RAD_PER_TICK, 1e-13); /* 1 pulse/ms */
    /* 265 units ~ 60.7 rpm (the default Velocity Limit). */
    CHECK_NEAR(xl430_vel_to_rad_s(265) * 60 / (2 * XL430_PI), 60.65, 0.01);
    for (int32_t v = -1023; v <= 1023; v++)
        CHECK_EQ(xl430_rad_s_to_vel(xl430_vel_to_rad_s(v)), v);
    /* 1 acceleration unit = 214.577 rev/min^2 = 1/4096 pulse/ms^2. */
    CHECK_NEAR(XL430_ACCEL_UNIT_REV_MIN2, 214.577, 0.0005);
    CHECK_NEAR(xl430_accel_to_rad_s2(1) * 3600 / (2 * XL430_PI), 214.577, 0.0005);
    CHECK_NEAR(xl430_accel_to_rad_s2(4096), 1e6 * XL430_RAD_PER_TICK, 1e-8);
    for (int32_t a = 0; a <= 32767; a += 7)
        CHECK_EQ(xl430_rad_s2_to_accel(xl430_accel_to_rad_s2(a)), a);
    CHECK_NEAR(xl430_pwm_to_fraction(885), 1.0, 0);
    CHECK_NEAR(xl430_pwm_to_fraction(1) * 100, 0.113, 0.0001);
    for (int32_t p = -885; p <= 885; p++)
        CHECK_EQ(xl430_fraction_to_pwm(xl430_pwm_to_fraction(p)), p);
    CHECK_NEAR(xl430_load_to_fraction(-1000), -1.0, 0);
    CHECK_EQ(xl430_fraction_to_load(0.123), 123);
    CHECK_NEAR(xl430_voltage_to_v(120), 12.0, 1e-12);
    CHECK_EQ(xl430_v_to_voltage(11.1), 111);
    CHECK_EQ(xl430_return_delay_us(250), 500);
    CHECK_EQ(xl430_return_delay_us(254), 508);
    /* Baud table (docs/protocol.md section 3.3). */
    static const uint32_t bps[8] = { 9600,    57600,   115200,  1000000,
                                     2000000, 3000000, 4000000, 4500000 };
    for (uint8_t i = 0; i < 8; i++) {
        CHECK_EQ(xl430_baud_bps(i), bps[i]);
        CHECK_EQ(xl430_baud_value(bps[i]), i);
    }
    CHECK_EQ(xl430_baud_bps(8), 0);
    CHECK_EQ(xl430_baud_value(38400), -1);
}

int main(void)
{
    test_against_manual();
    test_tiling_and_gaps();
    test_get_set_init();
    test_write_rules();
    test_indirect();
    test_units();
    return test_summary();
}
