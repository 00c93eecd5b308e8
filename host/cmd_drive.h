/* cmd_drive.h: `cilium drive --port PORT SCENE [...]`: drive an XL430 with the scene's basal
 * profile, the simulator in lockstep, and report (host/drive/drive.h). Exit 0 the run
 * completed, 1 it failed or was stopped (outputs so far kept, summary.json says why), 2 bad
 * usage or input. */
#ifndef CILIUM_CMD_DRIVE_H
#define CILIUM_CMD_DRIVE_H

int cmd_drive(int argc, char **argv);

#endif
