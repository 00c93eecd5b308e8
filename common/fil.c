/* fil.c: the N-link filament model (see fil.h).
 *
 * The recursion. A sub-filament S^k (links k..N-1) moved by the twist q = (v_x, v_y, omega)
 * of its first link at x_k (the velocity of x_k and the angular rate of link k) feels the drag
 * wrench W = (F_x, F_y, T about x_k) = -Z^k q + w^k once the joint rates inside it are
 * eliminated with their balances: Z^k is 3x3 symmetric (drag resistance), w^k carries the
 * joint moments. Tip to base: S^{N-1} is the last link alone; S^k = link k + S^{k+1}, where
 * S^{k+1}, moved by q^ + e3 dalpha_k (q^ the twist of link k carried to x_{k+1}), either has
 * dalpha_k eliminated by the balance of joint k, e3.W = m_k (free joint), or is rigidly
 * attached (locked joint), then is carried to x_k by q^ = X q, W_k = X^T W (X the rigid-body
 * transfer by d = h_k t_k). Base to tip: the prescribed twist of link 0 gives every dalpha_k in
 * turn, the constraint moment of locked joints, and the reactions from W of S^0. */
#include "fil.h"

#include "contract.h"

#include <math.h>

/* Symmetric 3x3 resistance and its affine wrench: Z = [[a11 a12 b1] [a12 a22 b2] [b1 b2 c]]. */
typedef struct {
    double a11, a12, a22, b1, b2, c;
    double w1, w2, w3;
} fil_wrench;

/* Workspace layout (doubles): cos, sin of each link [2N]; fil_wrench of each S^k [9N];
 * the joint moment used in the balance of each joint [N]. */
#define FIL_WRENCH_DOUBLES 9

size_t fil_work_size(size_t n_links)
{
    return n_links * (2 + FIL_WRENCH_DOUBLES + 1);
}

void fil_model_prepare(fil_model *m)
{
    m->linear = fil_law_is_linear(&m->law, &m->E_lin);
}

double fil_joint_length(const fil_model *m, size_t i)
{
    CONTRACT(i + 1 < m->n_links);
    return 0.5 * (m->h[i] + m->h[i + 1]);
}

/* Elastic moment at alpha for joint i; uniform stiffness skips the tanh path. */
static double elastic_moment(const fil_model *m, size_t i, double alpha)
{
    double kappa = alpha / fil_joint_length(m, i);
    if (m->linear)
        return m->E_lin * kappa;
    return fil_law_moment(&m->law, kappa);
}

double fil_joint_moment(const fil_model *m, size_t i, double alpha)
{
    double mom = elastic_moment(m, i, alpha);
    if (m->limits == FIL_LIMITS_PENALTY) {
        if (alpha > m->alpha_max)
            mom += m->k_pen * (alpha - m->alpha_max);
        else if (alpha < m->alpha_min)
            mom += m->k_pen * (alpha - m->alpha_min);
    }
    return mom;
}

/* Resistance of link k alone about its start, from the exact RFT integrals of
 * docs/model.md section 1.2: F = -h K v - c_n h^2/2 omega n, T = -c_n h^2/2 n.v - c_n h^3/3
 * omega. */
static void link_resistance(const fil_model *m, size_t k, double c, double s, fil_wrench *z)
{
    double h = m->h[k], cn = m->c_n[k], ct = m->c_t[k];
    /* t = (c, s), n = (-s, c); h K = h (ct t t^T + cn n n^T) */
    z->a11 = h * (ct * c * c + cn * s * s);
    z->a12 = h * (ct - cn) * c * s;
    z->a22 = h * (ct * s * s + cn * c * c);
    z->b1 = -0.5 * cn * h * h * s;
    z->b2 = 0.5 * cn * h * h * c;
    z->c = cn * h * h * h / 3.0;
    z->w1 = z->w2 = z->w3 = 0.0;
}

/* The workspace holds each S^k's fil_wrench as FIL_WRENCH_DOUBLES doubles, copied field by
 * field (keeps the caller's double buffer free of type punning; memcpy is no builtin under
 * -ffreestanding). */
static void store(double *zw, size_t k, const fil_wrench *z)
{
    double *p = zw + FIL_WRENCH_DOUBLES * k;
    p[0] = z->a11;
    p[1] = z->a12;
    p[2] = z->a22;
    p[3] = z->b1;
    p[4] = z->b2;
    p[5] = z->c;
    p[6] = z->w1;
    p[7] = z->w2;
    p[8] = z->w3;
}

static void load(const double *zw, size_t k, fil_wrench *z)
{
    const double *p = zw + FIL_WRENCH_DOUBLES * k;
    z->a11 = p[0];
    z->a12 = p[1];
    z->a22 = p[2];
    z->b1 = p[3];
    z->b2 = p[4];
    z->c = p[5];
    z->w1 = p[6];
    z->w2 = p[7];
    z->w3 = p[8];
}

/* W = -Z q + w for twist q. */
static void wrench_apply(const fil_wrench *z, const double q[3], double W[3])
{
    W[0] = z->w1 - (z->a11 * q[0] + z->a12 * q[1] + z->b1 * q[2]);
    W[1] = z->w2 - (z->a12 * q[0] + z->a22 * q[1] + z->b2 * q[2]);
    W[2] = z->w3 - (z->b1 * q[0] + z->b2 * q[1] + z->c * q[2]);
}

void fil_solve(const fil_model *m, double theta0, double dtheta0, const double *alpha,
               const unsigned char *mode, double *work, fil_out *out)
{
    size_t N = m->n_links;
    CONTRACT(N >= 1 && work != NULL && out != NULL && out->dalpha != NULL);
    double *cs = work;                                  /* [2N] */
    double *zw = work + 2 * N;                          /* [N] fil_wrench, stored flat */
    double *mj = work + 2 * N + FIL_WRENCH_DOUBLES * N; /* [N-1] */
    int events = m->limits == FIL_LIMITS_EVENTS && mode != NULL;

    /* Orientation of every link and the moment of every joint. */
    double th = theta0;
    for (size_t k = 0; k < N; k++) {
        cs[2 * k] = cos(th);
        cs[2 * k + 1] = sin(th);
        if (k + 1 < N) {
            mj[k] = fil_joint_moment(m, k, alpha[k]);
            th += alpha[k];
        }
    }

    /* Tip to base: resistance of S^k for k = N-1..0. */
    for (size_t kk = N; kk-- > 0;) {
        double c = cs[2 * kk], s = cs[2 * kk + 1];
        fil_wrench zk, e;
        fil_wrench *z = &zk;
        link_resistance(m, kk, c, s, z);
        if (kk + 1 == N) {
            store(zw, kk, z);
            continue;
        }
        load(zw, kk + 1, &e);
        if (!(events && mode[kk] != FIL_FREE)) {
            /* Free joint kk: eliminate its rate with e3.W = m_kk. Z <- Z - z z^T / Z33,
             * w <- w - z (w3 - m) / Z33, with z = Z e3 = (b1, b2, c). */
            double ic = 1.0 / e.c, r = (e.w3 - mj[kk]) * ic;
            e.a11 -= e.b1 * e.b1 * ic;
            e.a12 -= e.b1 * e.b2 * ic;
            e.a22 -= e.b2 * e.b2 * ic;
            e.w1 -= e.b1 * r;
            e.w2 -= e.b2 * r;
            e.w3 = mj[kk];
            e.b1 = e.b2 = e.c = 0.0;
        }
        /* Carry to x_kk: q^ = q + omega (0, 0 .. r), r = h n; Z' = X^T Z X, w' = X^T w. */
        double h = m->h[kk], r1 = -h * s, r2 = h * c;
        double Ar1 = e.a11 * r1 + e.a12 * r2, Ar2 = e.a12 * r1 + e.a22 * r2;
        z->a11 += e.a11;
        z->a12 += e.a12;
        z->a22 += e.a22;
        z->b1 += Ar1 + e.b1;
        z->b2 += Ar2 + e.b2;
        z->c += r1 * Ar1 + r2 * Ar2 + 2.0 * (e.b1 * r1 + e.b2 * r2) + e.c;
        z->w1 += e.w1;
        z->w2 += e.w2;
        z->w3 += e.w3 + r1 * e.w1 + r2 * e.w2;
        store(zw, kk, z);
    }

    /* Base to tip: twist of link 0, reactions, then each joint rate. */
    double q[3] = { 0.0, 0.0, dtheta0 }, W[3];
    fil_wrench z0, ek;
    load(zw, 0, &z0);
    wrench_apply(&z0, q, W);
    out->F_pin[0] = -W[0];
    out->F_pin[1] = -W[1];
    out->M_act = -W[2];
    double D = 0.0, P = 0.0;
    int power = out->power;
    for (size_t k = 0; k < N; k++) {
        double c = cs[2 * k], s = cs[2 * k + 1];
        if (power) {
            /* dissipation q^T Z_link q of link k (only when asked: the rhs does not need it) */
            fil_wrench zl;
            link_resistance(m, k, c, s, &zl);
            double Wl[3];
            wrench_apply(&zl, q, Wl);
            D -= Wl[0] * q[0] + Wl[1] * q[1] + Wl[2] * q[2];
        }
        if (k + 1 == N)
            break;
        /* Twist carried to x_{k+1} with link k's rate. */
        double h = m->h[k];
        q[0] -= h * s * q[2];
        q[1] += h * c * q[2];
        load(zw, k + 1, &ek);
        const fil_wrench *e = &ek;
        double sres = e->w3 - (e->b1 * q[0] + e->b2 * q[1] + e->c * q[2]);
        double da = 0.0, lam = 0.0, mom;
        if (events && mode[k] != FIL_FREE) {
            lam = sres - mj[k];
            mom = sres;
        } else {
            da = (sres - mj[k]) / e->c;
            mom = mj[k];
        }
        out->dalpha[k] = da;
        if (out->moment)
            out->moment[k] = mom;
        if (out->lambda)
            out->lambda[k] = lam;
        P += mom * da;
        q[2] += da;
    }
    out->D = power ? D : 0.0;
    out->P_el = P;
}

void fil_positions(const fil_model *m, double theta0, const double *alpha, double *x, double *y)
{
    double th = theta0;
    x[0] = 0.0;
    y[0] = 0.0;
    for (size_t k = 0; k < m->n_links; k++) {
        x[k + 1] = x[k] + m->h[k] * cos(th);
        y[k + 1] = y[k] + m->h[k] * sin(th);
        if (k + 1 < m->n_links)
            th += alpha[k];
    }
}

size_t fil_newton_work_size(size_t n_links)
{
    return n_links * (2 + FIL_WRENCH_DOUBLES + 3 + 2 + 6);
}

/* Incremental stiffness dm/dalpha of joint i (elastic law, plus the penalty beyond a stop),
 * clamped at 0: the Newton matrix stays symmetric positive definite. */
static double joint_stiffness(const fil_model *m, size_t i, double alpha)
{
    double l = fil_joint_length(m, i), d;
    d = (m->linear ? m->E_lin : fil_law_stiffness(&m->law, alpha / l)) / l;
    if (m->limits == FIL_LIMITS_PENALTY && (alpha > m->alpha_max || alpha < m->alpha_min))
        d += m->k_pen;
    return d > 0.0 ? d : 0.0;
}

/* Newton workspace layout (doubles): cos, sin [2N]; fil_wrench of each S^k [9N]; link twists
 * [3N]; M b [N]; joint stiffness [N]; link resistances [6N]. */
void fil_newton_setup(const fil_model *m, double theta0, const double *alpha, double *work)
{
    size_t N = m->n_links;
    double *cs = work, *dk = work + (2 + FIL_WRENCH_DOUBLES + 3 + 1) * N, *lr = dk + N;
    double th = theta0;
    for (size_t k = 0; k < N; k++) {
        double c = cos(th), s = sin(th);
        cs[2 * k] = c;
        cs[2 * k + 1] = s;
        fil_wrench z;
        link_resistance(m, k, c, s, &z);
        double *p = lr + 6 * k;
        p[0] = z.a11;
        p[1] = z.a12;
        p[2] = z.a22;
        p[3] = z.b1;
        p[4] = z.b2;
        p[5] = z.c;
        if (k + 1 < N) {
            dk[k] = joint_stiffness(m, k, alpha[k]);
            th += alpha[k];
        }
    }
}

/* Link k's resistance from the setup. */
static void link_stored(const double *lr, size_t k, fil_wrench *z)
{
    const double *p = lr + 6 * k;
    z->a11 = p[0];
    z->a12 = p[1];
    z->a22 = p[2];
    z->b1 = p[3];
    z->b2 = p[4];
    z->c = p[5];
    z->w1 = z->w2 = z->w3 = 0.0;
}

void fil_newton_apply(const fil_model *m, const unsigned char *mode, double gamma, const double *b,
                      double *x, double *work)
{
    size_t N = m->n_links;
    double *cs = work;                                   /* [2N] */
    double *zw = work + 2 * N;                           /* [N] fil_wrench */
    double *q = work + (2 + FIL_WRENCH_DOUBLES) * N;     /* [3N] link twists */
    double *y = work + (2 + FIL_WRENCH_DOUBLES + 3) * N; /* [N-1] M b */
    double *dk = y + N, *lr = dk + N;
    int events = m->limits == FIL_LIMITS_EVENTS && mode != NULL;
    /* y = M b: the joint torques -T of the drag produced by the rates b, base at rest.
     * Twists base to tip, then the wrench of each S^k tip to base. */
    double qq[3] = { 0.0, 0.0, 0.0 };
    for (size_t k = 0; k < N; k++) {
        q[3 * k] = qq[0];
        q[3 * k + 1] = qq[1];
        q[3 * k + 2] = qq[2];
        if (k + 1 == N)
            break;
        double h = m->h[k];
        qq[0] -= h * cs[2 * k + 1] * qq[2];
        qq[1] += h * cs[2 * k] * qq[2];
        qq[2] += events && mode[k] != FIL_FREE ? 0.0 : b[k];
    }
    double W[3] = { 0.0, 0.0, 0.0 };
    for (size_t kk = N; kk-- > 0;) {
        double cc = cs[2 * kk], ss = cs[2 * kk + 1], h = m->h[kk];
        /* carry the distal wrench from x_{kk+1} to x_kk, add link kk's own */
        W[2] += -h * ss * W[0] + h * cc * W[1];
        fil_wrench zl;
        link_stored(lr, kk, &zl);
        double Wl[3];
        wrench_apply(&zl, q + 3 * kk, Wl);
        W[0] += Wl[0];
        W[1] += Wl[1];
        W[2] += Wl[2];
        if (kk > 0)
            y[kk - 1] = -W[2]; /* torque of S^kk about joint kk-1 */
    }
    /* (M + gamma D) x = y: the balances T_i = m0_i + c_i x_i with m0 = -y, by the
     * elimination of fil_solve with Z33 + c_i in place of Z33. */
    for (size_t kk = N; kk-- > 0;) {
        double cc = cs[2 * kk], ss = cs[2 * kk + 1];
        fil_wrench zk, e;
        link_stored(lr, kk, &zk);
        if (kk + 1 < N) {
            load(zw, kk + 1, &e);
            if (!(events && mode[kk] != FIL_FREE)) {
                double ck = gamma * dk[kk], ic = 1.0 / (e.c + ck), r = (e.w3 + y[kk]) * ic;
                e.a11 -= e.b1 * e.b1 * ic;
                e.a12 -= e.b1 * e.b2 * ic;
                e.a22 -= e.b2 * e.b2 * ic;
                e.w1 -= e.b1 * r;
                e.w2 -= e.b2 * r;
                e.w3 -= e.c * r;
                double kb = ck * ic; /* what stays of Z e3 once the joint is eliminated */
                e.b1 *= kb;
                e.b2 *= kb;
                e.c *= kb;
            }
            double h = m->h[kk], r1 = -h * ss, r2 = h * cc;
            double Ar1 = e.a11 * r1 + e.a12 * r2, Ar2 = e.a12 * r1 + e.a22 * r2;
            zk.a11 += e.a11;
            zk.a12 += e.a12;
            zk.a22 += e.a22;
            zk.b1 += Ar1 + e.b1;
            zk.b2 += Ar2 + e.b2;
            zk.c += r1 * Ar1 + r2 * Ar2 + 2.0 * (e.b1 * r1 + e.b2 * r2) + e.c;
            zk.w1 += e.w1;
            zk.w2 += e.w2;
            zk.w3 += e.w3 + r1 * e.w1 + r2 * e.w2;
        }
        store(zw, kk, &zk);
    }
    qq[0] = qq[1] = qq[2] = 0.0;
    for (size_t k = 0; k + 1 < N; k++) {
        double h = m->h[k];
        qq[0] -= h * cs[2 * k + 1] * qq[2];
        qq[1] += h * cs[2 * k] * qq[2];
        fil_wrench e;
        load(zw, k + 1, &e);
        double sres = e.w3 - (e.b1 * qq[0] + e.b2 * qq[1] + e.c * qq[2]);
        double xk = 0.0;
        if (!(events && mode[k] != FIL_FREE))
            xk = (sres + y[k]) / (e.c + gamma * dk[k]);
        x[k] = xk;
        qq[2] += xk;
    }
}

void fil_newton_solve(const fil_model *m, double theta0, const double *alpha,
                      const unsigned char *mode, double gamma, const double *b, double *x,
                      double *work)
{
    fil_newton_setup(m, theta0, alpha, work);
    fil_newton_apply(m, mode, gamma, b, x, work);
}

/* ---- the analytic Jacobian ---- */

size_t fil_jacobian_work_size(size_t n_links)
{
    return fil_work_size(n_links) + n_links * (FIL_WRENCH_DOUBLES + 1);
}

/* d fil_joint_moment / d alpha: the law's slope (unclamped) plus the penalty beyond a stop. */
static double moment_slope(const fil_model *m, size_t i, double alpha)
{
    double l = fil_joint_length(m, i);
    double d = (m->linear ? m->E_lin : fil_law_stiffness(&m->law, alpha / l)) / l;
    if (m->limits == FIL_LIMITS_PENALTY && (alpha > m->alpha_max || alpha < m->alpha_min))
        d += m->k_pen;
    return d;
}

/* Tangent of S^k turned rigidly about x_k (all its links by the same angle): dZ = Om Z - Z Om,
 * dw = Om w with Om the generator of rotations in the plane (moments about x_k unchanged). */
static void rotation_tangent(const fil_wrench *z, fil_wrench *dz)
{
    dz->a11 = -2.0 * z->a12;
    dz->a12 = z->a11 - z->a22;
    dz->a22 = 2.0 * z->a12;
    dz->b1 = -z->b2;
    dz->b2 = z->b1;
    dz->c = 0.0;
    dz->w1 = -z->w2;
    dz->w2 = z->w1;
    dz->w3 = 0.0;
}

/* Tangent of fil_solve's step from S^{kk+1} (e, its tangent de) to S^kk, for a link kk that does
 * not turn with the seed: the elimination of a free joint kk (its moment's tangent dmj), then
 * the carry to x_kk by r = h n_kk (link kk's own resistance is constant). */
static void step_tangent(const fil_model *m, size_t kk, double c, double s, const fil_wrench *e,
                         const fil_wrench *de, int free_joint, double mjk, double dmj,
                         fil_wrench *dz)
{
    fil_wrench d = *de;
    if (free_joint) {
        double ic = 1.0 / e->c, dic = -de->c * ic * ic;
        double r = (e->w3 - mjk) * ic, dr = (de->w3 - dmj) * ic + (e->w3 - mjk) * dic;
        d.a11 = de->a11 - 2.0 * e->b1 * de->b1 * ic - e->b1 * e->b1 * dic;
        d.a12 = de->a12 - (de->b1 * e->b2 + e->b1 * de->b2) * ic - e->b1 * e->b2 * dic;
        d.a22 = de->a22 - 2.0 * e->b2 * de->b2 * ic - e->b2 * e->b2 * dic;
        d.w1 = de->w1 - de->b1 * r - e->b1 * dr;
        d.w2 = de->w2 - de->b2 * r - e->b2 * dr;
        d.w3 = dmj;
        d.b1 = d.b2 = d.c = 0.0;
    }
    double h = m->h[kk], r1 = -h * s, r2 = h * c;
    double dAr1 = d.a11 * r1 + d.a12 * r2, dAr2 = d.a12 * r1 + d.a22 * r2;
    dz->a11 = d.a11;
    dz->a12 = d.a12;
    dz->a22 = d.a22;
    dz->b1 = dAr1 + d.b1;
    dz->b2 = dAr2 + d.b2;
    dz->c = r1 * dAr1 + r2 * dAr2 + 2.0 * (d.b1 * r1 + d.b2 * r2) + d.c;
    dz->w1 = d.w1;
    dz->w2 = d.w2;
    dz->w3 = d.w3 + r1 * d.w1 + r2 * d.w2;
}

void fil_jacobian(const fil_model *m, double theta0, double dtheta0, const double *alpha,
                  const unsigned char *mode, double *work, fil_out *out, double *jac, size_t ld)
{
    size_t N = m->n_links, nj = N - 1;
    const double *cs = work;
    const double *zw = work + 2 * N;
    const double *mj = work + 2 * N + FIL_WRENCH_DOUBLES * N;
    double *dzw = work + fil_work_size(N); /* [N] tangents of S^k, k <= p */
    double *slope = dzw + FIL_WRENCH_DOUBLES * N;
    int events = m->limits == FIL_LIMITS_EVENTS && mode != NULL;
    fil_solve(m, theta0, dtheta0, alpha, mode, work, out);
    for (size_t k = 0; k < nj; k++)
        slope[k] = moment_slope(m, k, alpha[k]);
    for (size_t p = 0; p < nj; p++) {
        double *col = jac + ld * p;
        for (size_t i = 0; i < nj; i++)
            col[i] = 0.0;
        if (events && mode[p] != FIL_FREE)
            continue;
        /* Tip to base: S^{p+1} turns rigidly; from S^p down the links stay put. */
        fil_wrench e, de, dz;
        load(zw, p + 1, &e);
        rotation_tangent(&e, &de);
        for (size_t kk = p + 1; kk-- > 0;) {
            if (kk < p) {
                load(zw, kk + 1, &e);
                load(dzw, kk + 1, &de);
            }
            int fj = !(events && mode[kk] != FIL_FREE);
            step_tangent(m, kk, cs[2 * kk], cs[2 * kk + 1], &e, &de, fj, mj[kk],
                         kk == p ? slope[p] : 0.0, &dz);
            store(dzw, kk, &dz);
        }
        /* Base to tip: the twist and its tangent (links beyond p turn with the seed). */
        double q[3] = { 0.0, 0.0, dtheta0 }, dq[3] = { 0.0, 0.0, 0.0 };
        for (size_t k = 0; k < nj; k++) {
            double c = cs[2 * k], s = cs[2 * k + 1], h = m->h[k], turn = k > p ? 1.0 : 0.0;
            dq[0] -= h * (s * dq[2] + turn * c * q[2]);
            dq[1] += h * (c * dq[2] - turn * s * q[2]);
            q[0] -= h * s * q[2];
            q[1] += h * c * q[2];
            load(zw, k + 1, &e);
            if (k + 1 > p)
                rotation_tangent(&e, &de);
            else
                load(dzw, k + 1, &de);
            double da = 0.0, dda = 0.0;
            if (!(events && mode[k] != FIL_FREE)) {
                double sres = e.w3 - (e.b1 * q[0] + e.b2 * q[1] + e.c * q[2]);
                double dsres = de.w3 - (de.b1 * q[0] + e.b1 * dq[0] + de.b2 * q[1] + e.b2 * dq[1] +
                                        de.c * q[2] + e.c * dq[2]);
                da = (sres - mj[k]) / e.c;
                dda = (dsres - (k == p ? slope[p] : 0.0) - da * de.c) / e.c;
            }
            col[k] = dda;
            q[2] += da;
            dq[2] += dda;
        }
    }
}
