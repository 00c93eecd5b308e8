/* bench_util.h: the machinery shared by the simulator benchmarks (bench_links.c, bench_beam.c,
 * bench_all.c): clocks and medians of repeated runs, the on-disk cache of reference solutions,
 * a table of result rows printed as text and written as CSV and JSON, the machine's
 * description, and the work-precision plot (PLplot, host/plot.h).
 *
 * Reference cache: a reference (tight tolerance, refined discretisation) is a vector of
 * doubles keyed by a text describing the scene and the reference settings plus the build id
 * (a hash of the running executable), so a rebuilt simulator never reuses a stale reference.
 * Files: DIR/<16 hex digits>.ref holding the key on the first line and the values in %.17g;
 * DIR is bench_cache_dir() ($CILIUM_BENCH_CACHE, else $XDG_CACHE_HOME/cilium/bench, else
 * build/bench-cache under the current directory). A read compares the whole key.
 *
 * Rows (bench_row): one measured configuration. section "wp" (work-precision: param = the
 * tolerance, err = the error against the reference, time = median wall ms per simulated
 * period, cpu = median CPU ms per period, steps/rhs per period, events per run), "rhs" (one
 * right-hand side: param = N, time = microseconds per call, ratio = ns per link), "skip"
 * (method = the skip; err = answer difference skip on vs off, time = ms with the skip on,
 * ratio = time off / time on), "output" (method = the outputs of a `cilium sim` run; time = its
 * ms, cpu = ms of the bare integration, ratio = time / cpu - 1). Caller owns the table
 * (bench_table_free). Not thread-safe (the cache counters and PLplot are process-wide). */
#ifndef CILIUM_BENCH_UTIL_H
#define CILIUM_BENCH_UTIL_H

#include "cli_log.h"

#include <stddef.h>
#include <stdio.h>

/* --quiet and --verbose of every benchmark (cli_log.h): --quiet drops the text around the
 * tables (title, machine, explanations), --verbose adds details on stderr (the machine; each
 * reference read from the cache or computed). Process-wide, like the cache counters. */
extern cli_log bench_log;
/* Start a benchmark's option parsing: the level back to normal, the tag "cilium bench NAME". */
void bench_log_begin(const char *name);
/* The machine (bench_machine_json) as a detail line. */
void bench_log_machine(void);

double bench_wall_now(void); /* s, monotonic */
double bench_cpu_now(void);  /* s of process CPU time */
/* Median of v[n] (sorts v in place); NAN for n == 0. */
double bench_median(double *v, size_t n);

/* ---- reference cache ---- */
const char *bench_cache_dir(void);
/* Override the directory (NULL: back to the default). The string must outlive its use. */
void bench_cache_set_dir(const char *dir);
/* 0 and v[n] filled when a reference with exactly this key (and n values) is cached, else -1. */
int bench_cache_get(const char *key, double *v, size_t n);
/* Store; 0 or -1 (the directory is created as needed). */
int bench_cache_put(const char *key, const double *v, size_t n);
/* Hits and misses of bench_cache_get since the start (tests check the reuse). */
void bench_cache_counts(long *hits, long *misses);

/* ---- result table ---- */
typedef struct {
    char section[8]; /* "wp", "rhs", "skip", "target" (whole runs: time and cpu in s, steps
                        in all, ratio the error of l alone) */
    char model[48];  /* e.g. "rig", "N=40 secant 10", "beam 5" */
    char method[32]; /* e.g. "events", "dense", "order4 g81", "observers" */
    double param;    /* wp: tolerance; rhs: N; skip: 0 */
    double err;      /* wp: error; skip: answer difference; rhs: NAN */
    double time;     /* wp: wall ms/period; rhs: us/call; skip: ms with the skip on */
    double cpu;      /* wp: CPU ms/period; skip: ms with the skip off; else NAN */
    double steps;    /* per period (wp) */
    double rhs;      /* right-hand sides per period (wp), incl. difference quotients */
    double events;   /* joint events per run (wp) */
    double ratio;    /* rhs: ns/link; skip: time off / time on; else NAN */
    char note[24];   /* e.g. "grid 81" (the beam's discretisation) */
    int ok;          /* 1: run succeeded */
} bench_row;

typedef struct {
    bench_row *rows;
    size_t n, cap;
} bench_table;

/* Append (copies); 0 or -1 (no memory). */
int bench_table_add(bench_table *t, const bench_row *r);
void bench_table_free(bench_table *t);
/* A row with every number NAN and ok = 1, section/model/method set. */
bench_row bench_row_make(const char *section, const char *model, const char *method, double param);
/* Print one row (aligned text, the section's columns) and the section's header. */
void bench_print_header(FILE *f, const char *section);
void bench_print_row(FILE *f, const bench_row *r);

/* The machine, as a JSON object text into buf: cpu, cores, loadavg (1, 5, 15 min), compiler,
 * build (optimisation, assertions, sanitizers), build_id, date (UTC). */
void bench_machine_json(char *buf, size_t len);
/* Hash of the running executable (16 hex digits) or "unknown". */
const char *bench_build_id(void);

/* Write DIR/bench.csv and DIR/bench.json ({"machine": {...}, "mode": ..., "rows": [...]}).
 * 0 or -1 with a message. DIR is created as needed. */
int bench_table_write(const bench_table *t, const char *dir, const char *mode, char *err,
                      size_t errlen);
/* DIR/wp_<model>.png per model of section "wp": error against wall ms per period, log-log,
 * one line per method. 0 or -1 with a message. */
int bench_plot_wp(const bench_table *t, const char *dir, char *err, size_t errlen);

/* mkdir -p. 0 or -1. */
int bench_mkdirs(const char *dir);

#endif
