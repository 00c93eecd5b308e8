/* scene_schema.h: the one table of scene keys. Every key a scene file (or `--set`, or a sweep's
 * `--grid`) may name has one row here: its path, type, units, default per model, valid range,
 * the models, units, laws, limit methods and drag kinds it applies to, and a one-line
 * description. The scene loader (scene.c) takes its defaults, its validation, the typing of
 * `--set` values and the list of keys it knows from this table; `cilium sim --keys` prints it;
 * docs/scenes.md's key table is that print (a test compares them).
 *
 * Applicability: a scene has one "context": its model, units, stiffness law, limit method
 * (none, events, penalty), drag kind (slender-body or a ratio), linear solver, drive profile and
 * fluid model. A row applies when, in every category its mask names, the scene's value is one of
 * those named (a category the mask leaves empty accepts anything). A key the file sets that does
 * not apply is an error naming what makes it irrelevant; a default is filled only where its key
 * applies, so the effective scene (summary.json's echo) holds exactly the keys the run uses.
 *
 * Contract: plain constant data and pure functions; no allocation, no I/O but
 * scene_schema_print (a caller's FILE). Numbers in SI for "si" scenes, in the paper's units
 * (length L, time 1/omega, drag C_N) for "dimensionless" ones. */
#ifndef CILIUM_SCENE_SCHEMA_H
#define CILIUM_SCENE_SCHEMA_H

#include <stdio.h>

/* The context bits, one category after another. */
enum {
    SCENE_C_LINKS = 1u << 0, /* model */
    SCENE_C_BEAM = 1u << 1,
    SCENE_C_SI = 1u << 2, /* units */
    SCENE_C_DIM = 1u << 3,
    SCENE_C_UNIFORM = 1u << 4, /* filament.stiffness.law */
    SCENE_C_SECANT = 1u << 5,
    SCENE_C_TANGENT = 1u << 6,
    SCENE_C_HINGE = 1u << 7,
    SCENE_C_NOLIMITS = 1u << 8, /* filament.limits absent, or its method */
    SCENE_C_EVENTS = 1u << 9,
    SCENE_C_PENALTY = 1u << 10,
    SCENE_C_SLENDER = 1u << 11, /* drag: slender-body coefficients (SI) or a ratio */
    SCENE_C_RATIO = 1u << 12,
    SCENE_C_LIN_AUTO = 1u << 13, /* solver.linear */
    SCENE_C_LIN_DENSE = 1u << 14,
    SCENE_C_LIN_BAND = 1u << 15,
    SCENE_C_LIN_ELASTIC = 1u << 16,
    SCENE_C_SINE = 1u << 17, /* actuation.profile */
    SCENE_C_SWEEP = 1u << 18,
    SCENE_C_SAMPLED = 1u << 19,
    SCENE_C_RFT = 1u << 20, /* fluid.model */
    SCENE_C_STOKESLETS = 1u << 21,
};
#define SCENE_C_MODEL  (SCENE_C_LINKS | SCENE_C_BEAM)
#define SCENE_C_UNITS  (SCENE_C_SI | SCENE_C_DIM)
#define SCENE_C_LAW    (SCENE_C_UNIFORM | SCENE_C_SECANT | SCENE_C_TANGENT | SCENE_C_HINGE)
#define SCENE_C_LIMITS (SCENE_C_NOLIMITS | SCENE_C_EVENTS | SCENE_C_PENALTY)
#define SCENE_C_DRAG   (SCENE_C_SLENDER | SCENE_C_RATIO)
#define SCENE_C_LINEAR                                                                             \
    (SCENE_C_LIN_AUTO | SCENE_C_LIN_DENSE | SCENE_C_LIN_BAND | SCENE_C_LIN_ELASTIC)
#define SCENE_C_FLUID   (SCENE_C_RFT | SCENE_C_STOKESLETS)
#define SCENE_C_PROFILE (SCENE_C_SINE | SCENE_C_SWEEP | SCENE_C_SAMPLED)
#define SCENE_C_TANH    (SCENE_C_SECANT | SCENE_C_TANGENT)
#define SCENE_C_STOPS   (SCENE_C_EVENTS | SCENE_C_PENALTY)

typedef enum {
    SCENE_T_OBJECT = 0, /* a group of keys */
    SCENE_T_NUMBER,     /* a finite number */
    SCENE_T_INTEGER,    /* a whole number */
    SCENE_T_BOOL,       /* true or false */
    SCENE_T_STRING,     /* free text, or one of choices */
    SCENE_T_NUMBERS,    /* a non-empty array of numbers, each in the range */
    SCENE_T_NAMES,      /* an array of distinct names, each one of choices */
} scene_type;

/* Range flags: which of lo, hi bound the value, and whether the bound is excluded. */
enum {
    SCENE_R_LO = 1u << 0,
    SCENE_R_HI = 1u << 1,
    SCENE_R_LO_OPEN = 1u << 2, /* value > lo (else >= lo) */
    SCENE_R_HI_OPEN = 1u << 3, /* value < hi (else <= hi) */
};

/* A default: none, a number, a string (a choice, or a JSON text for arrays of names). */
typedef struct {
    int has;          /* 0: no default (required where it applies, or optional: see row) */
    double number;    /* SCENE_T_NUMBER, _INTEGER; _BOOL: 0 or 1 */
    const char *text; /* SCENE_T_STRING: the value; SCENE_T_NAMES: the JSON array */
} scene_default;

typedef struct {
    const char *path;            /* dotted key path */
    scene_type type;             /* its type */
    const char *unit_si;         /* unit in an "si" scene ("" for none) */
    const char *unit_dim;        /* unit in a "dimensionless" scene */
    unsigned when;               /* context mask (see above) in which the key applies */
    scene_default dflt_links;    /* default of a "links" scene (where it applies) */
    scene_default dflt_beam;     /* default of a "beam" scene */
    unsigned range;              /* SCENE_R_* */
    double lo, hi;               /* bounds (numbers; integers; each element of NUMBERS) */
    const char *const *choices;  /* STRING or NAMES: the values allowed (NULL-terminated) */
    const char *const *choices2; /* NAMES: the beam model's names when they differ */
    const char *desc;            /* one line: what it is */
} scene_key;

/* The table (scene_schema_count rows, parents before their children). */
extern const scene_key scene_schema[];
extern const unsigned scene_schema_count;

/* The row of a dotted path, or NULL when no key has it. */
const scene_key *scene_schema_find(const char *path);

/* Whether a row applies in context ctx (one bit of each category set). */
int scene_schema_applies(const scene_key *k, unsigned ctx);

/* Whether k is ruled out in ctx: 1, with the first category that rules it out written into
 * buf as the phrase of what it needs ("law uniform or law hinge", "\"si\" scenes", ...) for
 * messages such as "E_L: not used by this scene: only for law tanh-secant or law
 * tanh-tangent"; 0 when it applies (buf untouched). buf may be NULL. */
int scene_schema_needs(const scene_key *k, unsigned ctx, char *buf, size_t len);

/* The numeric default of a key for the links (beam = 0) or beam (1) model; NAN when it has
 * none. sim_model_init and beam_params_default take their defaults from here. */
double scene_schema_default(const char *path, int beam);

/* Print the table as the Markdown table of docs/scenes.md (header and one row per key). */
void scene_schema_print(FILE *f);

#endif
