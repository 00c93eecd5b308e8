/* fw.h: the cilium firmware application, the same source for every board: host-link command
 * interpreter, XL430 bring-up, the fixed-rate profile streaming loop, stop, and the safety
 * rules (any servo error stops streaming, turns torque off and reports why; watchdog).
 * The line protocol is documented in docs/firmware.md section 5. All state is static in
 * fw_app.c; no malloc. */
#ifndef CILIUM_FW_H
#define CILIUM_FW_H

/* Run forever (returns only through board_exit: `quit` on the host link, the watchdog, or a
 * fault handler). Call after board_init(). */
void fw_run(void) __attribute__((noreturn));

#endif
