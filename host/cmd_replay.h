/* cmd_replay.h: `cilium replay LOG [--out DIR]`: re-run the lockstep simulators from a drive's
 * exact log (host/drive/drive.h: format 2, every field and the tick sequence checked) and write
 * the same CSV, metrics and plots; on the same build the predictions are bit for bit those of
 * the drive. Exit 0 ok, 1 the run failed, 2 bad input (a damaged log, its line named). */
#ifndef CILIUM_CMD_REPLAY_H
#define CILIUM_CMD_REPLAY_H

int cmd_replay(int argc, char **argv);

#endif
