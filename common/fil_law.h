/* fil_law.h: the bending-moment laws of the filament, shared by the N-link model (fil_) and
 * the small-amplitude beam solver: the moment m(kappa) a joint or a beam section carries at
 * curvature kappa, and its incremental stiffness dm/dkappa.
 *
 * Laws (docs/model.md section 1.5):
 *   uniform       m = E kappa
 *   tanh-secant   m = E(kappa) kappa, E(kappa) = E_R + (E_L - E_R)(1 + tanh(kappa/eps))/2  (the
 * paper) tanh-tangent  dm/dkappa = E(kappa), m(0) = 0: always monotone (not in the paper) The
 * secant law's incremental stiffness E_R + (E_L - E_R) g(kappa/eps) is negative on a band of
 * negative curvature whenever E_L/E_R > FIL_LAW_SECANT_RATIO_LIMIT (11.016): the joint is then
 * bistable and the continuum problem ill-posed. fil_law_min_stiffness() and
 * fil_law_negative_band() detect it; callers must warn.
 *
 * Contract: pure functions of a caller-owned, immutable fil_law; no I/O, no allocation, no
 * globals; safe anywhere (also in an ISR). Units are the caller's: dimensionless scenes use
 * E in C_N omega L^4, SI scenes N m^2 with kappa in 1/m and m in N m. A law is valid when
 * fil_law_check() returns FIL_LAW_OK; other functions assume a valid law. */
#ifndef CILIUM_FIL_LAW_H
#define CILIUM_FIL_LAW_H

/* E_L/E_R above which the tanh-secant law has a negative incremental stiffness:
 * 1 + 1/|min g|, min g = g(u*) with u* tanh u* = 1. */
#define FIL_LAW_SECANT_RATIO_LIMIT 11.0160938466854
/* min over u of g(u) = (1 + tanh u)/2 + u sech^2(u)/2, and where it is attained. */
#define FIL_LAW_SECANT_G_MIN    (-0.0998393201288669)
#define FIL_LAW_SECANT_G_ARGMIN (-1.1996786402577337)

typedef enum {
    FIL_LAW_UNIFORM = 0,
    FIL_LAW_TANH_SECANT = 1,
    FIL_LAW_TANH_TANGENT = 2,
} fil_law_kind;

typedef struct {
    fil_law_kind kind;
    double E;   /* uniform: stiffness (>= 0; 0 is a free hinge) */
    double E_L; /* tanh laws: stiffness for kappa >> eps (> E_R) */
    double E_R; /* tanh laws: stiffness for kappa << -eps (> 0) */
    double eps; /* tanh laws: curvature width of the transition (> 0) */
} fil_law;

typedef enum {
    FIL_LAW_OK = 0,
    FIL_LAW_BAD_KIND, /* kind is not one of fil_law_kind */
    FIL_LAW_BAD_E,    /* uniform: E negative or not finite */
    FIL_LAW_BAD_E_R,  /* tanh: E_R not finite or <= 0 */
    FIL_LAW_BAD_E_L,  /* tanh: E_L not finite or < E_R */
    FIL_LAW_BAD_EPS,  /* tanh: eps not finite or <= 0 */
} fil_law_error;

/* Validate the parameters of a law; FIL_LAW_OK or the first offending parameter. */
fil_law_error fil_law_check(const fil_law *law);

/* Moment m(kappa). */
double fil_law_moment(const fil_law *law, double kappa);

/* Incremental stiffness dm/dkappa at kappa. */
double fil_law_stiffness(const fil_law *law, double kappa);

/* Both at once (one tanh): *m = m(kappa), *dm = dm/dkappa. */
void fil_law_eval(const fil_law *law, double kappa, double *m, double *dm);

/* True when the law reduces to m = E kappa (uniform, or a tanh law with E_L == E_R);
 * *E_out gets that E. Callers use it to take the path without tanh. */
int fil_law_is_linear(const fil_law *law, double *E_out);

/* The smallest incremental stiffness over all kappa (exact for the three laws). */
double fil_law_min_stiffness(const fil_law *law);

/* Where dm/dkappa < 0: returns 1 and the band [*kappa_lo, *kappa_hi] (both negative) when the
 * law is not monotone, 0 (band untouched) when it is. */
int fil_law_negative_band(const fil_law *law, double *kappa_lo, double *kappa_hi);

#endif
