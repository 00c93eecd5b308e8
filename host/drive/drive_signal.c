/* drive_signal.c: the drive's signal record (see drive_signal.h). */
#include "drive_signal.h"

#include <fcntl.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

static const int signals[DRIVE_NSIGNALS] = { SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGPIPE };

static volatile sig_atomic_t first_signal, signal_count, pipe_seen;

/* Async-signal-safe: only the record. A broken pipe counts once (every later write to the same
 * closed reader raises it again, and that is not a second request). */
static void on_signal(int sig)
{
    if (sig == SIGPIPE) {
        if (pipe_seen)
            return;
        pipe_seen = 1;
    }
    if (!first_signal)
        first_signal = sig;
    if (signal_count < 100)
        signal_count++;
}

void drive_signals_install(drive_signals *s)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    for (int i = 0; i < DRIVE_NSIGNALS; i++)
        sigaddset(&sa.sa_mask, signals[i]);
    first_signal = 0;
    signal_count = 0;
    pipe_seen = 0;
    for (int i = 0; i < DRIVE_NSIGNALS; i++)
        sigaction(signals[i], &sa, &s->old[i]);
    s->installed = 1;
}

void drive_signals_restore(drive_signals *s)
{
    if (!s->installed)
        return;
    /* what is still buffered for stdout goes out now, while a broken pipe is harmless */
    fflush(stdout);
    for (int i = 0; i < DRIVE_NSIGNALS; i++)
        sigaction(signals[i], &s->old[i], NULL);
    s->installed = 0;
}

int drive_signal_stop(void)
{
    return first_signal;
}

int drive_signal_urgent(void)
{
    return signal_count >= 2;
}

const char *drive_signal_name(int sig)
{
    switch (sig) {
    case SIGINT:
        return "SIGINT";
    case SIGTERM:
        return "SIGTERM";
    case SIGHUP:
        return "SIGHUP";
    case SIGQUIT:
        return "SIGQUIT";
    case SIGPIPE:
        return "SIGPIPE";
    default:
        return "signal";
    }
}

void drive_stdio_guard(void)
{
    for (int fd = 0; fd < 3; fd++) {
        if (fcntl(fd, F_GETFD) != -1)
            continue;
        int n = open("/dev/null", fd == 0 ? O_RDONLY : O_WRONLY);
        if (n >= 0 && n != fd) {
            dup2(n, fd);
            close(n);
        }
    }
}
