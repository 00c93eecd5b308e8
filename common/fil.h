/* fil.h: the N-link filament model (docs/model.md section 1): a planar chain of rigid links pinned
 * at the base, whose base angle and rate are prescribed, in resistive-force-theory drag, with a
 * moment law per joint (fil_law) and optional unilateral joint limits (the rig's locking
 * hinges). fil_solve() gives the joint rates from the balances of the sub-filaments in O(N)
 * by a tip-to-base recursion (articulated-body style, no inertia), plus the pinning force,
 * the actuator torque and the drag dissipation.
 *
 * Conventions: links k = 0..N-1 (link 0 is the basal link, angle theta0), joints i = 0..N-2
 * (joint i joins links i and i+1 at x_{i+1}; alpha_i = theta_{i+1} - theta_i, curvature
 * kappa_i = alpha_i / l_i, l_i = (h_i + h_{i+1})/2). Angles counter-clockwise, 2-D cross
 * product a x b = a_x b_y - a_y b_x. The balance of joint i: the drag torque about x_{i+1} on
 * links i+1..N-1 equals the joint's moment m_i (elastic m(kappa_i), plus the penalty or the
 * constraint moment at a stop).
 *
 * Joint modes: FIL_FREE (rate unknown), FIL_LOCK_MIN / FIL_LOCK_MAX (locked at a stop: rate 0,
 * the joint is a rigid connection in the recursion; its constraint moment lambda_i = total
 * moment - elastic moment comes out: lambda <= 0 pushes off the min stop, >= 0 off the max).
 *
 * Contract: the model is caller-owned and immutable during a solve; arrays are caller-owned,
 * shapes given per field; work is a caller buffer of fil_work_size(N) doubles. No allocation,
 * no I/O, no globals; reentrant. Units are the caller's (dimensionless or SI, consistently:
 * c_n, c_t force per length per speed, h length, moments force x length). */
#ifndef CILIUM_FIL_H
#define CILIUM_FIL_H

#include "fil_law.h"

#include <stddef.h>

typedef enum {
    FIL_FREE = 0,
    FIL_LOCK_MIN = 1,
    FIL_LOCK_MAX = 2,
} fil_mode;

typedef enum {
    FIL_LIMITS_NONE = 0,    /* joints unlimited */
    FIL_LIMITS_EVENTS = 1,  /* exact: modes given by the caller (events, mode switches) */
    FIL_LIMITS_PENALTY = 2, /* smooth: one-sided moment k_pen * penetration beyond a stop */
} fil_limits;

typedef struct {
    size_t n_links;    /* N >= 1 */
    const double *h;   /* [N] link lengths (> 0) */
    const double *c_n; /* [N] normal drag coefficient of each link (> 0) */
    const double *c_t; /* [N] tangential drag coefficient of each link (> 0) */
    fil_law law;       /* moment law of every joint (fil_law_check() == FIL_LAW_OK) */
    fil_limits limits; /* how joint stops are handled */
    double alpha_min;  /* stops (rad), alpha_min < alpha_max; used unless FIL_LIMITS_NONE */
    double alpha_max;
    double k_pen; /* penalty stiffness, moment per rad beyond a stop (FIL_LIMITS_PENALTY) */
    int linear;   /* set by fil_model_prepare: the law is m = E_lin kappa (no tanh) */
    double E_lin;
} fil_model;

/* Outputs of one solve. dalpha is required; the other arrays may be NULL. */
typedef struct {
    double *dalpha;  /* [N-1] joint rates (0 for locked joints) */
    double *moment;  /* [N-1] total joint moment (elastic + penalty or constraint) or NULL */
    double *lambda;  /* [N-1] constraint moment (0 for free joints) or NULL */
    double F_pin[2]; /* force of the pin on the filament, -sum F_k */
    double M_act;    /* actuator torque on the basal link about x_0, -sum tau_k(x_0) */
    double D;        /* drag dissipation, -sum integral f.u >= 0 (computed if power, else 0) */
    double P_el;     /* sum_i m_i dalpha_i: rate of change of the stored energy */
    int power;       /* in: compute D (the rhs does not need it) */
} fil_out;

/* Fill the skip-by-value flags (linear, E_lin) from the law. Call once after setting law. */
void fil_model_prepare(fil_model *m);

/* Doubles of workspace fil_solve needs for n_links links. */
size_t fil_work_size(size_t n_links);

/* Elastic moment of joint i at angle alpha (law on kappa = alpha / l_i), plus the penalty
 * moment when limits are FIL_LIMITS_PENALTY. */
double fil_joint_moment(const fil_model *m, size_t i, double alpha);

/* Length l_i = (h_i + h_{i+1})/2 associated with joint i (kappa_i = alpha_i / l_i). */
double fil_joint_length(const fil_model *m, size_t i);

/* Solve the balances: theta0, dtheta0 the base angle and rate; alpha [N-1] the joint angles;
 * mode [N-1] joint modes (NULL: all free; ignored unless limits are FIL_LIMITS_EVENTS). */
void fil_solve(const fil_model *m, double theta0, double dtheta0, const double *alpha,
               const unsigned char *mode, double *work, fil_out *out);

/* Doubles of workspace fil_newton_solve needs (more than fil_work_size). */
size_t fil_newton_work_size(size_t n_links);

/* The Newton matrix of an implicit step, approximated by its elastic part and solved in O(N)
 * by the same recursion: the rates obey alphadot = M^{-1} (r - m(alpha)) (M the drag
 * resistance of the joints, symmetric positive definite), so J ~ -M^{-1} D with D =
 * diag(dm_i/dalpha_i) (negative stiffness clamped to 0, the penalty included), and
 * (I - gamma J) x = b becomes (M + gamma D) x = M b: x [N-1] from b [N-1] at the geometry
 * (theta0, alpha, mode). Locked joints (events) take x = 0. The geometric terms of J are left
 * out: an approximate Newton matrix, which the integrator's Newton iteration tolerates. */
void fil_newton_solve(const fil_model *m, double theta0, const double *alpha,
                      const unsigned char *mode, double gamma, const double *b, double *x,
                      double *work);

/* The same in two parts: the geometry and joint stiffnesses at (theta0, alpha) into work, then
 * solves for any gamma and b with that geometry (the integrator's setup/solve split). */
void fil_newton_setup(const fil_model *m, double theta0, const double *alpha, double *work);
void fil_newton_apply(const fil_model *m, const unsigned char *mode, double gamma, const double *b,
                      double *x, double *work);

/* Doubles of workspace fil_jacobian needs (more than fil_work_size). */
size_t fil_jacobian_work_size(size_t n_links);

/* The exact Jacobian of the joint rates: jac[i + ld p] = d dalpha_i / d alpha_p for the joint
 * angles alpha [N-1] at fixed (theta0, dtheta0) and modes, ld >= N-1, column-major. It is the
 * recursion of fil_solve differentiated (forward mode, one column per free joint p): turning
 * joint p rotates S^{p+1} rigidly (dZ = [Omega, Z], closed form) and changes m_p by its slope
 * dm/dalpha (the law's incremental stiffness, negative values kept, plus the penalty beyond a
 * stop); the change is carried tip to base over S^p..S^0 and base to tip into every rate,
 * O(N) per column, O(N^2) in all. Rows and columns of locked joints (events) are 0. Also fills
 * out as fil_solve does (out->dalpha required). work: fil_jacobian_work_size(N) doubles. */
void fil_jacobian(const fil_model *m, double theta0, double dtheta0, const double *alpha,
                  const unsigned char *mode, double *work, fil_out *out, double *jac, size_t ld);

/* Joint positions x_0..x_N (x[k], y[k], shape [N+1]) with x_0 = origin (0, 0). */
void fil_positions(const fil_model *m, double theta0, const double *alpha, double *x, double *y);

#endif
