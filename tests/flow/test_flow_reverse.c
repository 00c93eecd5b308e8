/* test_flow_reverse: time reversal of a real drive. The filament is run forward from straight
 * for a beat and a fraction with tracers, then driven from its exact final state by the
 * time-reversed base angle theta0(T_end - t) (for a sine without ramp that is again a sine: the
 * phase pi - phase - 2 pi T_end / T, so a scene says it with actuation.phase alone), with the
 * tracers starting where the forward ride left them.
 *
 * - A filament whose joint rates are odd in the drive rate (free hinges, E = 0, no stops: the
 *   quasi-static state obeys dalpha/dt = A(alpha, theta0) dtheta0/dt) retraces its state path
 *   backwards, the forces on the fluid change sign at every mirrored instant (Stokes flow is
 *   linear in the velocities), and the tracers come back to their seeds: the gap converges to 0
 *   as the filament's and the tracers' tolerances tighten together, while the forward ride
 *   takes them millimetres out. The table's time interpolation cancels exactly (the reversed
 *   run's samples are the forward ones' mirror images), so only the tolerances are left.
 * - The rig's locking hinges are a ratchet: a locked hinge pressed on its stop by the drag is
 *   lifted off it by the reversed drag (the constraint moment is odd in the rate too), so the
 *   reversed run does not retrace the forward one: the joint path differs by radians and the
 *   tracers are not returned, while the forces at any one state are still exactly opposite
 *   under the opposite rate. The flow's reversal holds; the filament's is broken by the stops. */
#include "flowtest.h"
#include "test.h"

#include <string.h>

/* A run of m from alpha0 at t = 0 to T_run = ns dt: the forces at the ns + 1 times k dt into tb
 * (allocated: ns + 1 samples of period (ns + 1) dt, so that [0, T_run] never uses the table's
 * periodic wrap), the joint angles at the samples into alphas [ns + 1][N-1], the modes at the
 * start into modes0 [N-1], and *antisym: the largest |f(-dtheta0) + f(dtheta0)| at the samples'
 * states, relative to the largest |f| (the forces' linearity in the rates). 0 or -1. */
static int run_record(const sim_model *m, const double *alpha0, double T_run, size_t ns,
                      flow_table *tb, double *alphas, unsigned char *modes0, double *antisym)
{
    size_t N = m->fil.n_links, M = flow_fil_points(m, m->hydro.eps, 1);
    double dt = T_run / (double)ns;
    if (flow_table_alloc(tb, M, ns + 1, 0.0, (double)(ns + 1) * dt))
        return -1;
    sim_data *d = sim_data_new(m);
    double *yr = malloc(6 * M * sizeof(double)), *fr = yr ? yr + 3 * M : NULL, fm = 0.0, fa = 0.0;
    int rc = d && yr && sim_reset(d, 0.0, alpha0) == SIM_OK ? 0 : -1;
    if (!rc && modes0)
        memcpy(modes0, sim_modes(d), N - 1);
    char err[200];
    for (size_t k = 0; !rc && k <= ns; k++) {
        if (k > 0) {
            sim_step1(d, (double)k * dt, NULL);
            if (sim_step2(d, (double)k * dt) != SIM_OK) {
                fprintf(stderr, "run_record: %s\n", sim_data_error(d));
                rc = -1;
                break;
            }
        }
        double th, dth;
        sim_base(d, &th, &dth);
        memcpy(alphas + k * (N - 1), sim_alpha(d), (N - 1) * sizeof(double));
        double *fk = tb->f + 3 * M * k;
        rc = flow_fil_forces(m, m->hydro.eps, 1, th, dth, sim_alpha(d), sim_modes(d),
                             tb->y + 3 * M * k, fk, err, sizeof err) ||
             flow_fil_forces(m, m->hydro.eps, 1, th, -dth, sim_alpha(d), sim_modes(d), yr, fr, err,
                             sizeof err);
        for (size_t i = 0; !rc && i < 3 * M; i++) {
            fm = fmax(fm, fabs(fk[i]));
            fa = fmax(fa, fabs(fk[i] + fr[i]));
        }
    }
    *antisym = fa / fm;
    sim_data_free(d);
    free(yr);
    if (rc)
        flow_table_free(tb);
    return rc;
}

enum { NP = 3, NJ = 3 };
static const double seeds[3 * NP] = { 0.03, 0.05, 0.0, 0.08, -0.02, 0.005, 0.02, 0.1, -0.01 };

/* The sine's phase that reads the drive backwards from T_end: theta0(T_end - t). */
static double reversed_phase(double phase, double T_end, double T)
{
    double p = FT_PI - phase - 2.0 * FT_PI * T_end / T;
    return p - 2.0 * FT_PI * floor(p / (2.0 * FT_PI));
}

typedef struct {
    double out;     /* max distance of a tracer from its seed at T_end */
    double back;    /* max distance from its seed after the reversed ride */
    double align;   /* the reversed ride's mean displacement along the forward one's, relative */
    double path;    /* max_k |alpha_rev(k dt) - alpha(T_end - k dt)| (rad): the state retraced */
    double forces;  /* max |f_rev(t) + f(T_end - t)| over the samples, relative to max |f| */
    double antisym; /* f(-dtheta0) + f(dtheta0) at the same states, relative */
    int locked_end; /* joints at a stop at the end of the forward run */
    int locked_rev; /* joints locked when the reversed run starts */
} rev_result;

static double dist3(const double *a, const double *b)
{
    return sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                (a[2] - b[2]) * (a[2] - b[2]));
}

enum { NS_MAX = 400 };

/* Forward for `beats` beats from straight, then reversed from the final state, with the
 * filament's and the tracers' rtol tol. 0 or -1. */
static int forward_back(const char *const *ov, size_t nov, double beats, double tol,
                        rev_result *res)
{
    char o_tol[2][64], o_phase[64];
    snprintf(o_tol[0], sizeof o_tol[0], "solver.rtol=%g", tol);
    snprintf(o_tol[1], sizeof o_tol[1], "solver.atol=%g", tol * 1e-2);
    const char *all[16];
    size_t n = 0;
    for (size_t i = 0; i < nov && n < 12; i++)
        all[n++] = ov[i];
    all[n++] = o_tol[0];
    all[n++] = o_tol[1];
    sim_model m;
    if (ft_model(&m, all, n))
        return -1;
    double T = m.drive.period, T_end = beats * T, as[2];
    size_t ns = (size_t)llround(40.0 * beats);
    if (ns >= NS_MAX || m.fil.n_links != NJ + 1) {
        sim_model_free(&m);
        return -1;
    }
    static double afw[NS_MAX * NJ], abw[NS_MAX * NJ];
    unsigned char modes_rev[NJ];
    flow_table fw, bw;
    if (run_record(&m, NULL, T_end, ns, &fw, afw, NULL, &as[0])) {
        sim_model_free(&m);
        return -1;
    }
    const double *a_end = afw + ns * NJ;
    res->locked_end = 0;
    for (int j = 0; j < NJ; j++)
        res->locked_end += m.fil.limits == FIL_LIMITS_EVENTS &&
                           (a_end[j] <= m.fil.alpha_min || a_end[j] >= m.fil.alpha_max);
    /* the reversed drive: the same scene with the sine's phase read backwards from T_end */
    snprintf(o_phase, sizeof o_phase, "actuation.phase=%.17g",
             reversed_phase(m.drive.phase, T_end, T));
    sim_model_free(&m);
    all[n++] = o_phase;
    if (ft_model(&m, all, n)) {
        flow_table_free(&fw);
        return -1;
    }
    int rc = run_record(&m, a_end, T_end, ns, &bw, abw, modes_rev, &as[1]);
    res->locked_rev = 0;
    res->path = 0.0;
    double fm = 0.0, fd = 0.0;
    size_t n3 = 3 * fw.M;
    for (size_t k = 0; !rc && k <= ns; k++) {
        res->path = fmax(res->path, ft_maxdiff(abw + k * NJ, afw + (ns - k) * NJ, NJ));
        for (size_t i = 0; i < n3; i++) {
            fm = fmax(fm, fabs(fw.f[k * n3 + i]));
            fd = fmax(fd, fabs(bw.f[k * n3 + i] + fw.f[(ns - k) * n3 + i]));
        }
    }
    for (int j = 0; !rc && j < NJ; j++)
        res->locked_rev += modes_rev[j] != FIL_FREE;
    res->forces = fd / fm;
    res->antisym = fmax(as[0], as[1]);
    flow_fluid fl = ft_model_fluid(&m);
    /* the tracers: forward from the seeds, then on the reversed run from where they got to */
    double ts[2] = { 0.0, T_end }, xf[2 * 3 * NP], xb[2 * 3 * NP];
    flow_tracer_opts o = { tol, tol * 1e-3, 0, 0, FLOW_TRACER_ADAMS };
    char err[200];
    if (!rc)
        rc = flow_tracers(&fl, &fw, NP, seeds, 2, ts, xf, &o, err, sizeof err);
    if (!rc)
        rc = flow_tracers(&fl, &bw, NP, xf + 3 * NP, 2, ts, xb, &o, err, sizeof err);
    if (!rc) {
        res->out = res->back = 0.0;
        double dot = 0.0, nf = 0.0;
        for (int p = 0; p < NP; p++) {
            const double *s = seeds + 3 * p, *a = xf + 3 * NP + 3 * p, *b = xb + 3 * NP + 3 * p;
            res->out = fmax(res->out, dist3(a, s));
            res->back = fmax(res->back, dist3(b, s));
            for (int i = 0; i < 3; i++) {
                dot += (b[i] - a[i]) * (a[i] - s[i]);
                nf += (a[i] - s[i]) * (a[i] - s[i]);
            }
        }
        res->align = dot / nf;
    } else
        fprintf(stderr, "forward_back: %s\n", err);
    flow_table_free(&fw);
    flow_table_free(&bw); /* y is NULL if run_record failed */
    sim_model_free(&m);
    return rc;
}

/* Free hinges without stops: reversible. The gap against the tolerances. */
static void test_reversible(void)
{
    const char *ov[] = { "fluid.model=stokeslets", "fluid.coefficients=null",
                         "filament.stiffness={\"law\":\"uniform\",\"E\":0}",
                         "filament.limits=null" };
    double tol[3] = { 1e-5, 1e-7, 1e-9 };
    rev_result r[3];
    for (int k = 0; k < 3; k++)
        if (!CHECK(forward_back(ov, 4, 1.3, tol[k], &r[k]) == 0))
            return;
    for (int k = 0; k < 3; k++)
        printf("reversible (free hinges, no stops), rtol %g: tracers %.3g m out after 1.3 beats, "
               "%.2g m from their seeds after the reversed drive; joint path retraced to %.2g "
               "rad; forces at mirrored times opposite to %.2g, at the same state to %.2g\n",
               tol[k], r[k].out, r[k].back, r[k].path, r[k].forces, r[k].antisym);
    printf("reversible: the gap falls %.3g and %.3g times per factor 100 of the tolerances\n",
           r[0].back / r[1].back, r[1].back / r[2].back);
    CHECK(r[2].out > 1e-3);                                /* the forward ride: millimetres */
    CHECK(r[1].back < r[0].back && r[2].back < r[1].back); /* converges with the tolerances */
    CHECK(r[2].back < 1e-5 * r[2].out);
    CHECK(r[1].path < r[0].path && r[2].path < r[1].path);
    CHECK(r[2].path < 1e-6);
    CHECK(r[2].antisym < 1e-12); /* Stokes: the forces are linear in the rates */
}

/* The rig's locking hinges: not reversible. Two whole beats each way (the reversed drive is then
 * the sine shifted by half a period). */
static void test_ratchet(void)
{
    const char *ov[] = { "fluid.model=stokeslets", "fluid.coefficients=null" };
    rev_result r;
    if (!CHECK(forward_back(ov, 2, 2.0, 1e-7, &r) == 0))
        return;
    printf("locking hinges (the rig), rtol 1e-7: tracers %.3g m out after 2 beats, %.3g m from "
           "their seeds after 2 reversed beats (the reversed ride along the forward one: %.2f of "
           "it); joint path off by up to %.3g rad; forces at mirrored times differ by %.2g of "
           "their largest, at the same state opposite to %.2g; %d joints at a stop at the end, "
           "%d locked when the reversed drive starts\n",
           r.out, r.back, r.align, r.path, r.forces, r.antisym, r.locked_end, r.locked_rev);
    CHECK(r.out > 1e-3);
    CHECK(r.back > 0.3 * r.out); /* not returned */
    CHECK(r.path > 0.1);
    CHECK(r.antisym < 1e-12); /* the flow is reversible; the filament is not */
    CHECK(r.locked_end >= 1 && r.locked_rev < r.locked_end);
}

int main(void)
{
    test_reversible();
    test_ratchet();
    return test_summary();
}
