/* xl430.c: the XL430-W250 control table, its write rules and its units (see xl430.h). */
#include "xl430.h"

#include <math.h>

/* The control table: every address 0..661, sorted, gaps included
 * (docs/protocol.md sections 3.1-3.2; the indirect slots are one row each). Init "-" in the manual
 * is 0 here, except Goal PWM, which starts at PWM Limit. Present-value rows carry the type's range;
 * it is never checked (R). */
const xl430_item xl430_items[] = {
    { 0, 2, XL430_ACCESS_R, XL430_AREA_EEPROM, 0, XL430_RULE_NONE, "Model Number", 1060, 0, 65535,
      "" },
    { 2, 4, XL430_ACCESS_R, XL430_AREA_EEPROM, 0, XL430_RULE_NONE, "Model Information", 0, 0, 0,
      "" },
    { 6, 1, XL430_ACCESS_R, XL430_AREA_EEPROM, 0, XL430_RULE_NONE, "Firmware Version", 0, 0, 255,
      "" },
    { 7, 1, XL430_ACCESS_RW, XL430_AREA_EEPROM, 0, XL430_RULE_NONE, "ID", 1, 0, 252, "" },
    { 8, 1, XL430_ACCESS_RW, XL430_AREA_EEPROM, 0, XL430_RULE_NONE, "Baud Rate", 1, 0, 7, "" },
    { 9, 1, XL430_ACCESS_RW, XL430_AREA_EEPROM, 0, XL430_RULE_NONE, "Return Delay Time", 250, 0,
      254, "2 us" },
    { 10, 1, XL430_ACCESS_RW, XL430_AREA_EEPROM, 0, XL430_RULE_BITS, "Drive Mode", 0, 0, 13, "" },
    { 11, 1, XL430_ACCESS_RW, XL430_AREA_EEPROM, 0, XL430_RULE_OPERATING_MODE, "Operating Mode", 3,
      1, 16, "" },
    { 12, 1, XL430_ACCESS_RW, XL430_AREA_EEPROM, 0, XL430_RULE_NONE, "Secondary(Shadow) ID", 255, 0,
      255, "" },
    { 13, 1, XL430_ACCESS_RW, XL430_AREA_EEPROM, 0, XL430_RULE_NONE, "Protocol Type", 2, 1, 2, "" },
    { 14, 6, XL430_ACCESS_NONE, XL430_AREA_EEPROM, 0, XL430_RULE_NONE, "Reserved", 0, 0, 0, "" },
    { 20, 4, XL430_ACCESS_RW, XL430_AREA_EEPROM, 1, XL430_RULE_NONE, "Homing Offset", 0, -1044479,
      1044479, "1 pulse" },
    { 24, 4, XL430_ACCESS_RW, XL430_AREA_EEPROM, 0, XL430_RULE_NONE, "Moving Threshold", 10, 0,
      1023, "0.229 rpm" },
    { 28, 3, XL430_ACCESS_NONE, XL430_AREA_EEPROM, 0, XL430_RULE_NONE, "Reserved", 0, 0, 0, "" },
    { 31, 1, XL430_ACCESS_RW, XL430_AREA_EEPROM, 0, XL430_RULE_NONE, "Temperature Limit", 72, 0,
      100, "1 C" },
    { 32, 2, XL430_ACCESS_RW, XL430_AREA_EEPROM, 0, XL430_RULE_NONE, "Max Voltage Limit", 140, 60,
      140, "0.1 V" },
    { 34, 2, XL430_ACCESS_RW, XL430_AREA_EEPROM, 0, XL430_RULE_NONE, "Min Voltage Limit", 60, 60,
      140, "0.1 V" },
    { 36, 2, XL430_ACCESS_RW, XL430_AREA_EEPROM, 0, XL430_RULE_NONE, "PWM Limit", 885, 0, 885,
      "0.113 %" },
    { 38, 6, XL430_ACCESS_NONE, XL430_AREA_EEPROM, 0, XL430_RULE_NONE, "Reserved", 0, 0, 0, "" },
    { 44, 4, XL430_ACCESS_RW, XL430_AREA_EEPROM, 0, XL430_RULE_NONE, "Velocity Limit", 265, 0, 1023,
      "0.229 rpm" },
    { 48, 4, XL430_ACCESS_RW, XL430_AREA_EEPROM, 0, XL430_RULE_NONE, "Max Position Limit", 4095, 0,
      4095, "1 pulse" },
    { 52, 4, XL430_ACCESS_RW, XL430_AREA_EEPROM, 0, XL430_RULE_NONE, "Min Position Limit", 0, 0,
      4095, "1 pulse" },
    { 56, 4, XL430_ACCESS_NONE, XL430_AREA_EEPROM, 0, XL430_RULE_NONE, "Reserved", 0, 0, 0, "" },
    { 60, 1, XL430_ACCESS_RW, XL430_AREA_EEPROM, 0, XL430_RULE_BITS, "Startup Configuration", 0, 0,
      3, "" },
    { 61, 2, XL430_ACCESS_NONE, XL430_AREA_EEPROM, 0, XL430_RULE_NONE, "Reserved", 0, 0, 0, "" },
    { 63, 1, XL430_ACCESS_RW, XL430_AREA_EEPROM, 0, XL430_RULE_BITS, "Shutdown", 52, 0, 61, "" },
    { 64, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Torque Enable", 0, 0, 1, "" },
    { 65, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "LED", 0, 0, 1, "" },
    { 66, 2, XL430_ACCESS_NONE, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Reserved", 0, 0, 0, "" },
    { 68, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Status Return Level", 2, 0, 2,
      "" },
    { 69, 1, XL430_ACCESS_R, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Registered Instruction", 0, 0, 1,
      "" },
    { 70, 1, XL430_ACCESS_R, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Hardware Error Status", 0, 0, 255,
      "" },
    { 71, 5, XL430_ACCESS_NONE, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Reserved", 0, 0, 0, "" },
    { 76, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Velocity I Gain", 1000, 0, 16383,
      "" },
    { 78, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Velocity P Gain", 100, 0, 16383,
      "" },
    { 80, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Position D Gain", 4000, 0, 16383,
      "" },
    { 82, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Position I Gain", 0, 0, 16383,
      "" },
    { 84, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Position P Gain", 640, 0, 16383,
      "" },
    { 86, 2, XL430_ACCESS_NONE, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Reserved", 0, 0, 0, "" },
    { 88, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Feedforward 2nd Gain", 0, 0,
      16383, "" },
    { 90, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Feedforward 1st Gain", 0, 0,
      16383, "" },
    { 92, 6, XL430_ACCESS_NONE, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Reserved", 0, 0, 0, "" },
    { 98, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Bus Watchdog", 0, 0, 127,
      "20 ms" },
    { 99, 1, XL430_ACCESS_NONE, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Reserved", 0, 0, 0, "" },
    { 100, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 1, XL430_RULE_GOAL_PWM, "Goal PWM", 885, -885, 885,
      "0.113 %" },
    { 102, 2, XL430_ACCESS_NONE, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Reserved", 0, 0, 0, "" },
    { 104, 4, XL430_ACCESS_RW, XL430_AREA_RAM, 1, XL430_RULE_GOAL_VELOCITY, "Goal Velocity", 0,
      -1023, 1023, "0.229 rpm" },
    { 108, 4, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_PROFILE_ACCEL, "Profile Acceleration",
      0, 0, 32767, "214.577 rev/min^2 or 1 ms" },
    { 112, 4, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Profile Velocity", 0, 0, 32767,
      "0.229 rpm or 1 ms" },
    { 116, 4, XL430_ACCESS_RW, XL430_AREA_RAM, 1, XL430_RULE_GOAL_POSITION, "Goal Position", 0,
      -1048575, 1048575, "1 pulse" },
    { 120, 2, XL430_ACCESS_R, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Realtime Tick", 0, 0, 32767,
      "1 ms" },
    { 122, 1, XL430_ACCESS_R, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Moving", 0, 0, 1, "" },
    { 123, 1, XL430_ACCESS_R, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Moving Status", 0, 0, 255, "" },
    { 124, 2, XL430_ACCESS_R, XL430_AREA_RAM, 1, XL430_RULE_NONE, "Present PWM", 0, -885, 885,
      "0.113 %" },
    { 126, 2, XL430_ACCESS_R, XL430_AREA_RAM, 1, XL430_RULE_NONE, "Present Load", 0, -1000, 1000,
      "0.1 %" },
    { 128, 4, XL430_ACCESS_R, XL430_AREA_RAM, 1, XL430_RULE_NONE, "Present Velocity", 0, INT32_MIN,
      2147483647, "0.229 rpm" },
    { 132, 4, XL430_ACCESS_R, XL430_AREA_RAM, 1, XL430_RULE_NONE, "Present Position", 0, INT32_MIN,
      2147483647, "1 pulse" },
    { 136, 4, XL430_ACCESS_R, XL430_AREA_RAM, 1, XL430_RULE_NONE, "Velocity Trajectory", 0,
      INT32_MIN, 2147483647, "0.229 rpm" },
    { 140, 4, XL430_ACCESS_R, XL430_AREA_RAM, 1, XL430_RULE_NONE, "Position Trajectory", 0,
      INT32_MIN, 2147483647, "1 pulse" },
    { 144, 2, XL430_ACCESS_R, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Present Input Voltage", 0, 0,
      65535, "0.1 V" },
    { 146, 1, XL430_ACCESS_R, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Present Temperature", 0, 0, 255,
      "1 C" },
    { 147, 1, XL430_ACCESS_R, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Backup Ready", 0, 0, 1, "" },
    { 148, 20, XL430_ACCESS_NONE, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Reserved", 0, 0, 0, "" },
    { 168, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 1",
      224, 64, 661, "" },
    { 170, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 2",
      225, 64, 661, "" },
    { 172, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 3",
      226, 64, 661, "" },
    { 174, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 4",
      227, 64, 661, "" },
    { 176, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 5",
      228, 64, 661, "" },
    { 178, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 6",
      229, 64, 661, "" },
    { 180, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 7",
      230, 64, 661, "" },
    { 182, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 8",
      231, 64, 661, "" },
    { 184, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 9",
      232, 64, 661, "" },
    { 186, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 10",
      233, 64, 661, "" },
    { 188, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 11",
      234, 64, 661, "" },
    { 190, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 12",
      235, 64, 661, "" },
    { 192, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 13",
      236, 64, 661, "" },
    { 194, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 14",
      237, 64, 661, "" },
    { 196, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 15",
      238, 64, 661, "" },
    { 198, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 16",
      239, 64, 661, "" },
    { 200, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 17",
      240, 64, 661, "" },
    { 202, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 18",
      241, 64, 661, "" },
    { 204, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 19",
      242, 64, 661, "" },
    { 206, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 20",
      243, 64, 661, "" },
    { 208, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 21",
      244, 64, 661, "" },
    { 210, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 22",
      245, 64, 661, "" },
    { 212, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 23",
      246, 64, 661, "" },
    { 214, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 24",
      247, 64, 661, "" },
    { 216, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 25",
      248, 64, 661, "" },
    { 218, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 26",
      249, 64, 661, "" },
    { 220, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 27",
      250, 64, 661, "" },
    { 222, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 28",
      251, 64, 661, "" },
    { 224, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 1", 0, 0, 255,
      "" },
    { 225, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 2", 0, 0, 255,
      "" },
    { 226, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 3", 0, 0, 255,
      "" },
    { 227, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 4", 0, 0, 255,
      "" },
    { 228, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 5", 0, 0, 255,
      "" },
    { 229, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 6", 0, 0, 255,
      "" },
    { 230, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 7", 0, 0, 255,
      "" },
    { 231, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 8", 0, 0, 255,
      "" },
    { 232, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 9", 0, 0, 255,
      "" },
    { 233, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 10", 0, 0, 255,
      "" },
    { 234, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 11", 0, 0, 255,
      "" },
    { 235, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 12", 0, 0, 255,
      "" },
    { 236, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 13", 0, 0, 255,
      "" },
    { 237, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 14", 0, 0, 255,
      "" },
    { 238, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 15", 0, 0, 255,
      "" },
    { 239, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 16", 0, 0, 255,
      "" },
    { 240, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 17", 0, 0, 255,
      "" },
    { 241, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 18", 0, 0, 255,
      "" },
    { 242, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 19", 0, 0, 255,
      "" },
    { 243, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 20", 0, 0, 255,
      "" },
    { 244, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 21", 0, 0, 255,
      "" },
    { 245, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 22", 0, 0, 255,
      "" },
    { 246, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 23", 0, 0, 255,
      "" },
    { 247, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 24", 0, 0, 255,
      "" },
    { 248, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 25", 0, 0, 255,
      "" },
    { 249, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 26", 0, 0, 255,
      "" },
    { 250, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 27", 0, 0, 255,
      "" },
    { 251, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 28", 0, 0, 255,
      "" },
    { 252, 326, XL430_ACCESS_NONE, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Reserved", 0, 0, 0, "" },
    { 578, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 29",
      634, 64, 661, "" },
    { 580, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 30",
      635, 64, 661, "" },
    { 582, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 31",
      636, 64, 661, "" },
    { 584, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 32",
      637, 64, 661, "" },
    { 586, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 33",
      638, 64, 661, "" },
    { 588, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 34",
      639, 64, 661, "" },
    { 590, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 35",
      640, 64, 661, "" },
    { 592, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 36",
      641, 64, 661, "" },
    { 594, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 37",
      642, 64, 661, "" },
    { 596, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 38",
      643, 64, 661, "" },
    { 598, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 39",
      644, 64, 661, "" },
    { 600, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 40",
      645, 64, 661, "" },
    { 602, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 41",
      646, 64, 661, "" },
    { 604, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 42",
      647, 64, 661, "" },
    { 606, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 43",
      648, 64, 661, "" },
    { 608, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 44",
      649, 64, 661, "" },
    { 610, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 45",
      650, 64, 661, "" },
    { 612, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 46",
      651, 64, 661, "" },
    { 614, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 47",
      652, 64, 661, "" },
    { 616, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 48",
      653, 64, 661, "" },
    { 618, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 49",
      654, 64, 661, "" },
    { 620, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 50",
      655, 64, 661, "" },
    { 622, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 51",
      656, 64, 661, "" },
    { 624, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 52",
      657, 64, 661, "" },
    { 626, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 53",
      658, 64, 661, "" },
    { 628, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 54",
      659, 64, 661, "" },
    { 630, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 55",
      660, 64, 661, "" },
    { 632, 2, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_INDIRECT_ADDR, "Indirect Address 56",
      661, 64, 661, "" },
    { 634, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 29", 0, 0, 255,
      "" },
    { 635, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 30", 0, 0, 255,
      "" },
    { 636, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 31", 0, 0, 255,
      "" },
    { 637, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 32", 0, 0, 255,
      "" },
    { 638, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 33", 0, 0, 255,
      "" },
    { 639, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 34", 0, 0, 255,
      "" },
    { 640, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 35", 0, 0, 255,
      "" },
    { 641, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 36", 0, 0, 255,
      "" },
    { 642, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 37", 0, 0, 255,
      "" },
    { 643, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 38", 0, 0, 255,
      "" },
    { 644, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 39", 0, 0, 255,
      "" },
    { 645, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 40", 0, 0, 255,
      "" },
    { 646, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 41", 0, 0, 255,
      "" },
    { 647, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 42", 0, 0, 255,
      "" },
    { 648, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 43", 0, 0, 255,
      "" },
    { 649, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 44", 0, 0, 255,
      "" },
    { 650, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 45", 0, 0, 255,
      "" },
    { 651, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 46", 0, 0, 255,
      "" },
    { 652, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 47", 0, 0, 255,
      "" },
    { 653, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 48", 0, 0, 255,
      "" },
    { 654, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 49", 0, 0, 255,
      "" },
    { 655, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 50", 0, 0, 255,
      "" },
    { 656, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 51", 0, 0, 255,
      "" },
    { 657, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 52", 0, 0, 255,
      "" },
    { 658, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 53", 0, 0, 255,
      "" },
    { 659, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 54", 0, 0, 255,
      "" },
    { 660, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 55", 0, 0, 255,
      "" },
    { 661, 1, XL430_ACCESS_RW, XL430_AREA_RAM, 0, XL430_RULE_NONE, "Indirect Data 56", 0, 0, 255,
      "" },
};
const size_t xl430_item_count = sizeof xl430_items / sizeof xl430_items[0];

/* ---- Lookup ---- */
const xl430_item *xl430_find(uint16_t addr)
{
    if (addr >= XL430_TABLE_SIZE)
        return NULL;
    /* Binary search for the last row starting at or before addr (rows tile 0..661). */
    size_t lo = 0, hi = xl430_item_count;
    while (hi - lo > 1) {
        size_t mid = lo + (hi - lo) / 2;
        if (xl430_items[mid].addr <= addr)
            lo = mid;
        else
            hi = mid;
    }
    return &xl430_items[lo];
}

const xl430_item *xl430_item_at(uint16_t addr)
{
    const xl430_item *it = xl430_find(addr);
    if (!it || it->addr != addr || it->access == XL430_ACCESS_NONE)
        return NULL;
    return it;
}

/* ---- Generic little-endian access ---- */
uint32_t xl430_get(const uint8_t *table, uint16_t addr, unsigned size)
{
    uint32_t v = 0;
    if ((size != 1 && size != 2 && size != 4) || (unsigned)addr + size > XL430_TABLE_SIZE)
        return 0;
    for (unsigned k = size; k-- > 0;)
        v = (v << 8) | table[addr + k];
    return v;
}

/* Sign-extend the low size bytes of v. */
static int32_t sign_extend(uint32_t v, unsigned size)
{
    if (size >= 4)
        return (int32_t)v; /* two's complement on every target we build for */
    uint32_t sign = 1u << (8u * size - 1u);
    uint32_t mask = (1u << (8u * size)) - 1u;
    v &= mask;
    return (v & sign) ? (int32_t)v - (int32_t)(mask + 1u) : (int32_t)v;
}

int32_t xl430_get_signed(const uint8_t *table, uint16_t addr, unsigned size)
{
    return sign_extend(xl430_get(table, addr, size), size);
}

void xl430_set(uint8_t *table, uint16_t addr, unsigned size, uint32_t value)
{
    if ((size != 1 && size != 2 && size != 4) || (unsigned)addr + size > XL430_TABLE_SIZE)
        return;
    for (unsigned k = 0; k < size; k++)
        table[addr + k] = (uint8_t)(value >> (8u * k));
}

int32_t xl430_item_value(const uint8_t *table, const xl430_item *item)
{
    uint32_t v = xl430_get(table, item->addr, item->size);
    return item->is_signed ? sign_extend(v, item->size) : (int32_t)v;
}

/* ---- Initial values ---- */
static void init_rows(uint8_t *table, uint16_t from)
{
    for (size_t i = 0; i < xl430_item_count; i++) {
        const xl430_item *it = &xl430_items[i];
        if (it->addr < from)
            continue;
        if (it->access == XL430_ACCESS_NONE) {
            for (unsigned k = 0; k < it->size; k++)
                table[it->addr + k] = 0;
        } else {
            xl430_set(table, it->addr, it->size, (uint32_t)it->init);
        }
    }
    /* Goal PWM starts at the configured PWM Limit (as after a mode change). */
    xl430_set(table, XL430_ADDR_GOAL_PWM, 2, xl430_get(table, XL430_ADDR_PWM_LIMIT, 2));
}

void xl430_table_init(uint8_t *table, uint8_t firmware_version)
{
    init_rows(table, 0);
    table[XL430_ADDR_FIRMWARE_VERSION] = firmware_version;
}

void xl430_table_reset_ram(uint8_t *table)
{
    init_rows(table, XL430_EEPROM_END);
}

/* ---- Indirect slots ---- */
unsigned xl430_indirect_data_slot(uint16_t addr)
{
    if (addr >= XL430_ADDR_INDIRECT_DATA_1 && addr < XL430_ADDR_INDIRECT_DATA_1 + 28u)
        return (unsigned)(addr - XL430_ADDR_INDIRECT_DATA_1) + 1u;
    if (addr >= XL430_ADDR_INDIRECT_DATA_29 && addr < XL430_ADDR_INDIRECT_DATA_29 + 28u)
        return (unsigned)(addr - XL430_ADDR_INDIRECT_DATA_29) + 29u;
    return 0;
}

/* Address of indirect address slot k (1..56). */
static uint16_t indirect_address_addr(unsigned k)
{
    return k <= 28 ? (uint16_t)(XL430_ADDR_INDIRECT_ADDRESS_1 + 2u * (k - 1u))
                   : (uint16_t)(XL430_ADDR_INDIRECT_ADDRESS_29 + 2u * (k - 29u));
}

uint16_t xl430_resolve(const uint8_t *table, uint16_t addr)
{
    unsigned k = xl430_indirect_data_slot(addr);
    if (!k)
        return addr;
    return (uint16_t)xl430_get(table, indirect_address_addr(k), 2);
}

/* ---- Write checks ---- */

/* Index in the span (addr, len) of the byte that lands on control-table address target after
 * resolving indirect slots (the last one wins, as the bytes are applied in order); -1 if none. */
static long span_byte_for(const uint8_t *table, uint16_t addr, uint16_t len, uint16_t target)
{
    long found = -1;
    for (uint16_t j = 0; j < len; j++)
        if (xl430_resolve(table, (uint16_t)(addr + j)) == target)
            found = (long)j;
    return found;
}

/* Value of register (reg, size, signedness) after the write: bytes from the span where the
 * span writes them, the table's otherwise. */
static int64_t value_after(const uint8_t *table, uint16_t addr, const uint8_t *data, uint16_t len,
                           uint16_t reg, unsigned size, int is_signed)
{
    uint32_t v = 0;
    for (unsigned k = size; k-- > 0;) {
        long j = span_byte_for(table, addr, len, (uint16_t)(reg + k));
        uint8_t b = j >= 0 ? data[j] : table[reg + k];
        v = (v << 8) | b;
    }
    return is_signed ? (int64_t)sign_extend(v, size) : (int64_t)v;
}

/* Range and limit rules of one item whose new value is v. */
static xl430_error check_item(const uint8_t *table, uint16_t addr, const uint8_t *data,
                              uint16_t len, const xl430_item *it, int64_t v)
{
    int is_goal = it->rule == XL430_RULE_GOAL_POSITION || it->rule == XL430_RULE_GOAL_VELOCITY ||
                  it->rule == XL430_RULE_GOAL_PWM;
    /* Goals are read-only while the bus watchdog has tripped: Data Range Error. */
    if (is_goal && table[XL430_ADDR_BUS_WATCHDOG] == XL430_BUS_WATCHDOG_TRIPPED)
        return XL430_ERR_DATA_RANGE;
    switch ((xl430_rule)it->rule) {
    case XL430_RULE_BITS:
        return ((uint64_t)v & ~(uint64_t)(uint32_t)it->max) ? XL430_ERR_DATA_RANGE : XL430_OK;
    case XL430_RULE_OPERATING_MODE:
        return (v == 1 || v == 3 || v == 4 || v == 16) ? XL430_OK : XL430_ERR_DATA_RANGE;
    case XL430_RULE_PROFILE_ACCEL: {
        int64_t mode = value_after(table, addr, data, len, XL430_ADDR_DRIVE_MODE, 1, 0);
        int64_t max = (mode & XL430_DRIVE_TIME_BASED) ? 32737 : it->max;
        return (v < it->min || v > max) ? XL430_ERR_DATA_RANGE : XL430_OK;
    }
    default:
        break;
    }
    if (v < it->min || v > it->max)
        return XL430_ERR_DATA_RANGE;
    if (it->rule == XL430_RULE_GOAL_POSITION) {
        int64_t mode = value_after(table, addr, data, len, XL430_ADDR_OPERATING_MODE, 1, 0);
        if (mode == XL430_MODE_POSITION) {
            int64_t lo = value_after(table, addr, data, len, XL430_ADDR_MIN_POSITION_LIMIT, 4, 0);
            int64_t hi = value_after(table, addr, data, len, XL430_ADDR_MAX_POSITION_LIMIT, 4, 0);
            if (v < lo || v > hi)
                return XL430_ERR_DATA_LIMIT;
        }
    } else if (it->rule == XL430_RULE_GOAL_VELOCITY) {
        int64_t lim = value_after(table, addr, data, len, XL430_ADDR_VELOCITY_LIMIT, 4, 0);
        if (v > lim || v < -lim)
            return XL430_ERR_DATA_LIMIT;
    } else if (it->rule == XL430_RULE_GOAL_PWM) {
        int64_t lim = value_after(table, addr, data, len, XL430_ADDR_PWM_LIMIT, 2, 0);
        if (v > lim || v < -lim)
            return XL430_ERR_DATA_LIMIT;
    }
    return XL430_OK;
}

xl430_error xl430_check_write(const uint8_t *table, uint16_t addr, const uint8_t *data,
                              uint16_t len, unsigned flags)
{
    if (len == 0)
        return XL430_ERR_DATA_LENGTH;
    if ((unsigned)addr + len > XL430_TABLE_SIZE)
        return XL430_ERR_ACCESS;
    int eeprom_locked =
        table[XL430_ADDR_TORQUE_ENABLE] != 0 || (flags & XL430_WRITE_VIA_SECONDARY) != 0;

    /* 1. Access: every byte, and the byte an indirect slot stands for, must be writable. */
    for (uint16_t j = 0; j < len; j++) {
        uint16_t a = (uint16_t)(addr + j);
        const xl430_item *it = xl430_find(a);
        if (it->access != XL430_ACCESS_RW)
            return XL430_ERR_ACCESS;
        uint16_t t = xl430_resolve(table, a);
        const xl430_item *tt = xl430_find(t);
        if (!tt || tt->access != XL430_ACCESS_RW)
            return XL430_ERR_ACCESS;
        if (tt->area == XL430_AREA_EEPROM && eeprom_locked)
            return XL430_ERR_ACCESS;
    }
    /* 2. Length: every item touched must be written whole. */
    for (uint16_t j = 0; j < len; j++) {
        const xl430_item *tt = xl430_find(xl430_resolve(table, (uint16_t)(addr + j)));
        for (unsigned k = 0; k < tt->size; k++)
            if (span_byte_for(table, addr, len, (uint16_t)(tt->addr + k)) < 0)
                return XL430_ERR_DATA_LENGTH;
    }
    /* 3. Range and limits of each item's new value (once per item: at its first byte). */
    for (uint16_t j = 0; j < len; j++) {
        uint16_t t = xl430_resolve(table, (uint16_t)(addr + j));
        const xl430_item *tt = xl430_find(t);
        if (t != tt->addr)
            continue;
        int64_t v = value_after(table, addr, data, len, tt->addr, tt->size, tt->is_signed);
        xl430_error e = check_item(table, addr, data, len, tt, v);
        if (e != XL430_OK)
            return e;
    }
    return XL430_OK;
}

xl430_error xl430_write(uint8_t *table, uint16_t addr, const uint8_t *data, uint16_t len,
                        unsigned flags)
{
    xl430_error e = xl430_check_write(table, addr, data, len, flags);
    if (e != XL430_OK)
        return e;
    /* Resolve every byte first: the span may also rewrite indirect address slots, and the
     * check above was made against the mapping in force when the packet arrived. */
    for (uint16_t j = 0; j < len; j++) {
        uint16_t a = (uint16_t)(addr + j);
        if (xl430_indirect_data_slot(a))
            table[xl430_resolve(table, a)] = data[j];
    }
    for (uint16_t j = 0; j < len; j++) {
        uint16_t a = (uint16_t)(addr + j);
        if (!xl430_indirect_data_slot(a))
            table[a] = data[j];
    }
    return XL430_OK;
}

xl430_error xl430_check_read(uint16_t addr, uint16_t len)
{
    if (len == 0)
        return XL430_ERR_DATA_LENGTH;
    if ((unsigned)addr + len > XL430_TABLE_SIZE)
        return XL430_ERR_ACCESS;
    return XL430_OK;
}

void xl430_read(const uint8_t *table, uint16_t addr, uint16_t len, uint8_t *out)
{
    for (uint16_t j = 0; j < len; j++) {
        uint16_t t = xl430_resolve(table, (uint16_t)(addr + j));
        out[j] = t < XL430_TABLE_SIZE ? table[t] : 0;
    }
}

/* ---- Baud rate ---- */
static const uint32_t baud_table[8] = { 9600u,    57600u,   115200u,  1000000u,
                                        2000000u, 3000000u, 4000000u, 4500000u };

uint32_t xl430_baud_bps(uint8_t value)
{
    return value < 8 ? baud_table[value] : 0;
}

int xl430_baud_value(uint32_t bps)
{
    for (int i = 0; i < 8; i++)
        if (baud_table[i] == bps)
            return i;
    return -1;
}

/* ---- Units ---- */
/* Round to nearest, saturating to int32. */
static int32_t round_sat(double x)
{
    if (!(x == x))
        return 0;
    double r = floor(x + 0.5);
    if (r >= 2147483647.0)
        return INT32_MAX;
    if (r <= -2147483648.0)
        return INT32_MIN;
    return (int32_t)r;
}

double xl430_ticks_to_rad(int32_t ticks)
{
    return ((double)ticks - XL430_POSITION_CENTRE) * XL430_RAD_PER_TICK;
}

int32_t xl430_rad_to_ticks(double rad)
{
    return round_sat(rad / XL430_RAD_PER_TICK + XL430_POSITION_CENTRE);
}

double xl430_vel_to_rad_s(int32_t units)
{
    return (double)units * XL430_VELOCITY_UNIT_RAD_S;
}

int32_t xl430_rad_s_to_vel(double rad_s)
{
    return round_sat(rad_s / XL430_VELOCITY_UNIT_RAD_S);
}

double xl430_accel_to_rad_s2(int32_t units)
{
    return (double)units * XL430_ACCEL_UNIT_RAD_S2;
}

int32_t xl430_rad_s2_to_accel(double rad_s2)
{
    return round_sat(rad_s2 / XL430_ACCEL_UNIT_RAD_S2);
}

double xl430_pwm_to_fraction(int32_t units)
{
    return (double)units / XL430_PWM_FULL;
}

int32_t xl430_fraction_to_pwm(double fraction)
{
    return round_sat(fraction * XL430_PWM_FULL);
}

double xl430_load_to_fraction(int32_t units)
{
    return (double)units / XL430_LOAD_FULL;
}

int32_t xl430_fraction_to_load(double fraction)
{
    return round_sat(fraction * XL430_LOAD_FULL);
}

double xl430_voltage_to_v(int32_t units)
{
    return (double)units * XL430_VOLTAGE_UNIT_V;
}

int32_t xl430_v_to_voltage(double volts)
{
    return round_sat(volts / XL430_VOLTAGE_UNIT_V);
}

uint32_t xl430_return_delay_us(uint8_t value)
{
    return (uint32_t)value * XL430_RETURN_DELAY_UNIT_US;
}
