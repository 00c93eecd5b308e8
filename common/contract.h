/* contract.h: checks of programmer errors (a broken precondition, never bad input: untrusted
 * bytes, JSON and options get an error code that names what is wrong, see each module).
 *
 * CONTRACT(cond) calls contract_failed(file, line, text of cond) when cond is false. The one
 * hook is a link-time choice, not a mutable pointer: each program links exactly one
 * definition. The host's (common/host/contract_host.c, linked with cilium_common) prints
 * "cilium: contract broken at FILE:LINE: COND" on stderr and aborts; the firmware's
 * (firmware/boards/common/startup.c) ends through board_exit(BOARD_EXIT_FAULT), which fails a
 * QEMU test at once and resets a real board with the servo's torque off.
 *
 * Freestanding: no I/O here; contract_failed does not return. */
#ifndef CILIUM_CONTRACT_H
#define CILIUM_CONTRACT_H

void contract_failed(const char *file, int line, const char *cond) __attribute__((noreturn));

#define CONTRACT(cond) ((cond) ? (void)0 : contract_failed(__FILE__, __LINE__, #cond))

#endif
