/* cmd_mock.h: `cilium mock`, a virtual XL430-W250 bus (sim/servo) that any Protocol 2.0 client
 * can talk to, on one of four transports:
 *   --pty (default)      a pseudo-terminal; the slave path is printed on stdout as the first
 *                        line (and symlinked at --link PATH). The slave is made raw through the
 *                        master; the mock holds a slave fd of its own so that a client may close
 *                        and reopen the port (the DynamixelSDK does so in setBaudRate) without
 *                        the master seeing EIO; the client's baud is read from the slave's
 *                        termios (TCGETS2, so custom rates such as 4.5 M are seen).
 *   --listen SOCKPATH    a unix stream socket server, one client at a time.
 *   --connect SOCKPATH   a unix stream socket client, e.g. to QEMU's
 *                        `-serial unix:PATH,server=on` (retries for 10 s while it comes up).
 *   --stdio              bytes on stdin, replies on stdout.
 * The plant runs on CLOCK_MONOTONIC; replies leave at their due times (return delay plus byte
 * times at the servo's baud): the server is host/transport/bus_serve. SIGINT/SIGTERM end it cleanly
 * (link and socket removed). Exit status: 0 success, 1 a transport failure, 2 bad usage. */
#ifndef CILIUM_CMD_MOCK_H
#define CILIUM_CMD_MOCK_H

#include <stdint.h>

/* Run `cilium mock ...`; argv[0] is "mock". */
int cmd_mock(int argc, char **argv);

#endif
