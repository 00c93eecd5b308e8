/* drive_signal.h: the signals that end a drive session, and what they mean for the servo.
 *
 * SIGINT, SIGTERM, SIGHUP (the terminal or ssh session went away), SIGQUIT and SIGPIPE (whoever
 * read our output went away) all ask for the same thing: leave the tick loop at its next check
 * and run the safe stop (torque off read back, or hold the centre with --hold-centre), then
 * write the summary. None of them kills the process while the servo may be powered: their
 * handlers only record the signal. A write to a closed stdout or stderr then fails with EPIPE,
 * which the drive tolerates (its progress and report are best effort; its files are not on
 * those descriptors).
 *
 * A second terminating signal (any of the above but a repeated SIGPIPE) is urgent: the safe
 * stop skips holding the centre and switches torque off at once, and a servo already left
 * holding is switched off too.
 *
 * Contract: drive_signals_install() saves the previous dispositions into *s and resets the
 * record; drive_signals_restore() puts them back. One session at a time per process (the
 * record is process-wide, as signals are). drive_stdio_guard() makes sure descriptors 0, 1 and
 * 2 are open (on /dev/null if not), so that no port or file opened later takes their numbers
 * and receives the progress text. */
#ifndef CILIUM_DRIVE_SIGNAL_H
#define CILIUM_DRIVE_SIGNAL_H

#include <signal.h>

#define DRIVE_NSIGNALS 5

typedef struct {
    struct sigaction old[DRIVE_NSIGNALS];
    int installed;
} drive_signals;

void drive_signals_install(drive_signals *s);
void drive_signals_restore(drive_signals *s);

/* The first signal received since the install (0 none). */
int drive_signal_stop(void);
/* Whether a second terminating signal has arrived (torque off at once). */
int drive_signal_urgent(void);
/* "SIGINT", "SIGTERM", "SIGHUP", "SIGQUIT", "SIGPIPE", or "signal N" (static text). */
const char *drive_signal_name(int sig);

void drive_stdio_guard(void);

#endif
