/* beam_report.h: the outputs of a beam run (sim/beam.h) in a directory: summary.json (scene
 * echo, run info, every requested metric, solver statistics, warnings), tip.csv (t,y),
 * envelope.csv (x,amplitude,amplitude_pos,amplitude_neg,mean,t_pos,t_neg: the
 * excursions and the phase times of their maxima), snapshots.csv (t,x,y_minus_mean)
 * and, when plots are asked for, beat.png and centred.png (the paper's Fig. 2a-d: the beat
 * over the last period, and its deviation from the mean with the envelope dashed) drawn with
 * PLplot (host/plot.h: plot_page).
 *
 * Contract: reads the caller's params, result and (optional) scene tree, writes files only in
 * dir (created when missing); nothing is kept. Returns 0, or -1 with a message naming the
 * file in err. Not thread-safe (PLplot's global state). */
#ifndef CILIUM_BEAM_REPORT_H
#define CILIUM_BEAM_REPORT_H

#include <stddef.h>

#include "beam.h"
#include "out.h"

#include <stdio.h>

struct cJSON;

/* The summary as a cJSON tree (caller deletes it): what summary.json holds. */
struct cJSON *beam_report_summary(const beam_params *p, const beam_result *r,
                                  const struct cJSON *scene);

/* Write every output the params ask for into dir. */
int beam_report_write(const char *dir, const beam_params *p, const beam_result *r,
                      const struct cJSON *scene, char *err, size_t errlen);

/* The whole of `cilium sim` for a "model": "beam" scene (a tree the scene loader has already
 * given its defaults and overrides): scene_build_beam, beam_run, beam_report_write into
 * dir, the scene echoed in summary.json. Returns the exit status: 0 done, 1 the work failed
 * (solver or files; err says what), 2 bad input (err names the key path). Warnings, if any,
 * are in summary.json; *nwarnings (may be NULL) gets their count. */
int beam_report_run_scene(const struct cJSON *scene, const char *dir, int *nwarnings, char *err,
                          size_t errlen);

/* The same into an output directory the caller prepared (out.h: checked writes, the files
 * listed in summary.json); warnings also go to warn (may be NULL). stop (may be NULL) is the
 * run's stop request (beam_run_stop; cilium sim's SIGINT/SIGTERM): a stopped run writes what
 * it reached (tip.csv whole rows, summary.json with run.status "stopped" and run.stopped_by
 * "signal") and returns 0. */
int beam_report_run(const struct cJSON *scene, out_dir *od, int *nwarnings, FILE *warn,
                    int (*stop)(void *ctx), void *stop_ctx, char *err, size_t errlen);

#endif
