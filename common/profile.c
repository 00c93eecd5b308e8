/* profile.c: basal angle profiles theta0(t) and their rates (see profile.h). */
#include "profile.h"

#include "contract.h"

#include <math.h>

#define PROFILE_PI 3.14159265358979323846

static int finite(double x)
{
    return x == x && x - x == 0.0; /* false for NaN and +-inf, without isfinite's macro casts */
}

static int bad(double x)
{
    return !finite(x);
}

profile_error profile_check(const profile_params *p, size_t *bad_index)
{
    if (bad_index)
        *bad_index = 0;
    if (!(p->min_angle <= p->max_angle)) /* also catches NaN */
        return PROFILE_BAD_LIMITS;
    switch (p->kind) {
    case PROFILE_SINE: {
        const profile_sine *s = &p->sine;
        if (bad(s->amplitude) || s->amplitude < 0)
            return PROFILE_BAD_AMPLITUDE;
        if (bad(s->period) || s->period <= 0)
            return PROFILE_BAD_PERIOD;
        if (bad(s->phase))
            return PROFILE_BAD_PHASE;
        if (bad(s->centre))
            return PROFILE_BAD_CENTRE;
        if (bad(s->ramp_periods) || s->ramp_periods < 0)
            return PROFILE_BAD_RAMP;
        return PROFILE_OK;
    }
    case PROFILE_SWEEP: {
        const profile_sweep *s = &p->sweep;
        if (bad(s->from) || bad(s->to) || s->from == s->to)
            return PROFILE_BAD_SWEEP_ANGLES;
        if (bad(s->speed) || s->speed <= 0)
            return PROFILE_BAD_SPEED;
        if (bad(s->blend) || s->blend < 0 || s->blend > 2.0 * fabs(s->to - s->from) / s->speed)
            return PROFILE_BAD_BLEND;
        return PROFILE_OK;
    }
    case PROFILE_SAMPLED: {
        const profile_sampled *s = &p->sampled;
        if (!s->t || !s->angle || s->n < 2)
            return PROFILE_BAD_SAMPLES;
        for (size_t i = 0; i < s->n; i++) {
            if (bad(s->t[i]) || (i > 0 && !(s->t[i] > s->t[i - 1]))) {
                if (bad_index)
                    *bad_index = i;
                return PROFILE_BAD_SAMPLE_TIMES;
            }
            if (bad(s->angle[i]) || (s->rate && bad(s->rate[i]))) {
                if (bad_index)
                    *bad_index = i;
                return PROFILE_BAD_SAMPLE_VALUES;
            }
        }
        return PROFILE_OK;
    }
    }
    return PROFILE_BAD_KIND;
}

const char *profile_error_str(profile_error e)
{
    switch (e) {
    case PROFILE_OK:
        return "ok";
    case PROFILE_BAD_KIND:
        return "profile kind is not sine, sweep or sampled";
    case PROFILE_BAD_LIMITS:
        return "min_angle must be <= max_angle";
    case PROFILE_BAD_AMPLITUDE:
        return "sine.amplitude must be finite and >= 0";
    case PROFILE_BAD_PERIOD:
        return "sine.period must be finite and > 0";
    case PROFILE_BAD_PHASE:
        return "sine.phase must be finite";
    case PROFILE_BAD_CENTRE:
        return "sine.centre must be finite";
    case PROFILE_BAD_RAMP:
        return "sine.ramp_periods must be finite and >= 0";
    case PROFILE_BAD_SWEEP_ANGLES:
        return "sweep.from and sweep.to must be finite and differ";
    case PROFILE_BAD_SPEED:
        return "sweep.speed must be finite and > 0";
    case PROFILE_BAD_BLEND:
        return "sweep.blend must be finite, >= 0 and <= 2 |to - from| / speed";
    case PROFILE_BAD_SAMPLES:
        return "sampled: t and angle arrays needed, n >= 2";
    case PROFILE_BAD_SAMPLE_TIMES:
        return "sampled.t must be finite and strictly increasing";
    case PROFILE_BAD_SAMPLE_VALUES:
        return "sampled.angle and sampled.rate must be finite";
    }
    return "unknown profile error";
}

/* Sine with smootherstep ramp-in envelope. */
static void eval_sine(const profile_sine *s, double t, double *y, double *dy)
{
    double w = 1.0, dw = 0.0;
    if (s->ramp_periods > 0) {
        double tr = s->ramp_periods * s->period;
        double u = t / tr;
        if (u <= 0) {
            w = 0.0;
        } else if (u < 1) {
            w = u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
            dw = 30.0 * u * u * (1.0 - u) * (1.0 - u) / tr;
        }
    }
    double om = 2.0 * PROFILE_PI / s->period;
    double sn = sin(om * t + s->phase), cs = cos(om * t + s->phase);
    *y = s->centre + s->amplitude * w * sn;
    *dy = s->amplitude * (dw * sn + w * om * cs);
}

double profile_sweep_half_period(const profile_sweep *s)
{
    return fabs(s->to - s->from) / s->speed + 0.5 * s->blend;
}

/* Back-and-forth sweep with parabolic blends centred on the turns (see profile.h). */
static void eval_sweep(const profile_sweep *s, double t, double *y, double *dy)
{
    double L = fabs(s->to - s->from), v = s->speed, h = 0.5 * s->blend;
    double H = profile_sweep_half_period(s);
    if (t <= 0) {
        *y = s->from;
        *dy = 0;
        return;
    }
    double nf = floor(t / H);
    if (s->half_sweeps > 0 && nf >= (double)s->half_sweeps) {
        *y = (s->half_sweeps % 2u) ? s->to : s->from;
        *dy = 0;
        return;
    }
    double tau = t - nf * H;
    int odd = fmod(nf, 2.0) != 0.0;
    double s0 = odd ? s->to : s->from, s1 = odd ? s->from : s->to;
    double d = s1 > s0 ? 1.0 : -1.0;
    double x, dx;
    if (h > 0 && tau < h) { /* leaving a turn: constant acceleration v/h from rest */
        x = 0.5 * v * tau * tau / h;
        dx = v * tau / h;
    } else if (h > 0 && tau > H - h) { /* entering the next turn */
        double r = H - tau;
        x = L - 0.5 * v * r * r / h;
        dx = v * r / h;
    } else { /* cruise */
        x = 0.5 * v * h + v * (tau - h);
        dx = v;
    }
    *y = s0 + d * x;
    *dy = d * dx;
}

/* Slope at sample i from neighbouring samples (exact for quadratics). */
static double fd_slope(const profile_sampled *s, size_t i)
{
    const double *t = s->t, *y = s->angle;
    size_t n = s->n;
    if (n == 2)
        return (y[1] - y[0]) / (t[1] - t[0]);
    if (i == 0) {
        double h0 = t[1] - t[0], h1 = t[2] - t[1];
        double d0 = (y[1] - y[0]) / h0, d1 = (y[2] - y[1]) / h1;
        return ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
    }
    if (i == n - 1) {
        double h0 = t[n - 2] - t[n - 3], h1 = t[n - 1] - t[n - 2];
        double d0 = (y[n - 2] - y[n - 3]) / h0, d1 = (y[n - 1] - y[n - 2]) / h1;
        return ((2.0 * h1 + h0) * d1 - h1 * d0) / (h0 + h1);
    }
    double h0 = t[i] - t[i - 1], h1 = t[i + 1] - t[i];
    double d0 = (y[i] - y[i - 1]) / h0, d1 = (y[i + 1] - y[i]) / h1;
    return (h1 * d0 + h0 * d1) / (h0 + h1);
}

/* Cubic Hermite through the samples; end values held outside. */
static void eval_sampled(const profile_sampled *s, double t, double *y, double *dy)
{
    size_t n = s->n;
    if (t < s->t[0]) {
        *y = s->angle[0];
        *dy = 0;
        return;
    }
    if (t > s->t[n - 1]) {
        *y = s->angle[n - 1];
        *dy = 0;
        return;
    }
    size_t lo = 0, hi = n - 1; /* t[lo] <= t <= t[hi] */
    while (hi - lo > 1) {
        size_t mid = lo + (hi - lo) / 2;
        if (s->t[mid] <= t)
            lo = mid;
        else
            hi = mid;
    }
    double h = s->t[hi] - s->t[lo], u = (t - s->t[lo]) / h;
    double y0 = s->angle[lo], y1 = s->angle[hi];
    double m0 = s->rate ? s->rate[lo] : fd_slope(s, lo);
    double m1 = s->rate ? s->rate[hi] : fd_slope(s, hi);
    double u2 = u * u, u3 = u2 * u;
    *y = (2 * u3 - 3 * u2 + 1) * y0 + (u3 - 2 * u2 + u) * h * m0 + (-2 * u3 + 3 * u2) * y1 +
         (u3 - u2) * h * m1;
    *dy = ((6 * u2 - 6 * u) * (y0 - y1)) / h + (3 * u2 - 4 * u + 1) * m0 + (3 * u2 - 2 * u) * m1;
}

void profile_eval(const profile_params *p, double t, double *angle, double *rate)
{
    double y = 0, dy = 0;
    CONTRACT(p->kind == PROFILE_SINE || p->kind == PROFILE_SWEEP || p->kind == PROFILE_SAMPLED);
    switch (p->kind) {
    case PROFILE_SINE:
        eval_sine(&p->sine, t, &y, &dy);
        break;
    case PROFILE_SWEEP:
        eval_sweep(&p->sweep, t, &y, &dy);
        break;
    case PROFILE_SAMPLED:
        eval_sampled(&p->sampled, t, &y, &dy);
        break;
    }
    /* Clamp: strictly outside the limits the angle is the limit and the rate 0. */
    if (y > p->max_angle) {
        y = p->max_angle;
        dy = 0;
    } else if (y < p->min_angle) {
        y = p->min_angle;
        dy = 0;
    }
    if (angle)
        *angle = y;
    if (rate)
        *rate = dy;
}

double profile_angle(const profile_params *p, double t)
{
    double y;
    profile_eval(p, t, &y, NULL);
    return y;
}

profile_params profile_sine_default(double amplitude, double period)
{
    profile_params p = { 0 };
    p.kind = PROFILE_SINE;
    p.min_angle = -INFINITY;
    p.max_angle = INFINITY;
    p.sine.amplitude = amplitude;
    p.sine.period = period;
    return p;
}
