/* hydrotest.h: helpers of tests/hydro (header-only, static): surface discretisations of a
 * sphere and a prolate spheroid, rigid-body resistance by regularised Stokeslets, Gauss-Legendre
 * nodes for the flux integrals, a model's Stokeslet fluid switched on, a scene refused with a
 * message naming a key path. */
#ifndef CILIUM_HYDROTEST_H
#define CILIUM_HYDROTEST_H

#include "hydro.h"
#include "scene.h"
#include "sim.h"
#include "test.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define HT_PI 3.14159265358979323846

/* Points on the prolate spheroid x^2/a^2 + (y^2 + z^2)/b^2 = 1 (a >= b; a = b: a sphere), about
 * ds apart: rings along the meridian at equal arc length, each ring with round(2 pi rho / ds)
 * points (at least 1 at the poles), alternate rings turned by half a step. Returns the count;
 * x [3 cap] (NULL: count only). */
static inline size_t ht_spheroid(double a, double b, double ds, double *x, size_t cap)
{
    /* meridian arc length by the midpoint rule on the parameter u in [0, pi] */
    enum { NQ = 4000 };
    double len = 0.0;
    for (int q = 0; q < NQ; q++) {
        double u = (q + 0.5) * HT_PI / NQ;
        len += hypot(a * sin(u), b * cos(u)) * HT_PI / NQ;
    }
    int nr = (int)ceil(len / ds);
    if (nr < 2)
        nr = 2;
    size_t n = 0;
    double acc = 0.0, u = 0.0, du = HT_PI / NQ;
    for (int r = 0; r <= nr; r++) {
        double target = len * r / nr;
        while (acc < target && u < HT_PI) {
            acc += hypot(a * sin(u + 0.5 * du), b * cos(u + 0.5 * du)) * du;
            u += du;
        }
        double uu = r == nr ? HT_PI : u;
        double xc = a * cos(uu), rho = b * sin(uu);
        int nv = (int)lround(2.0 * HT_PI * rho / (len / nr));
        if (nv < 1 || r == 0 || r == nr)
            nv = 1;
        for (int v = 0; v < nv; v++) {
            double ph = 2.0 * HT_PI * (v + 0.5 * (r % 2)) / nv;
            if (x && n < cap) {
                x[3 * n] = xc;
                x[3 * n + 1] = nv == 1 ? 0.0 : rho * cos(ph);
                x[3 * n + 2] = nv == 1 ? 0.0 : rho * sin(ph);
            }
            n++;
        }
    }
    return n;
}

/* Resistances of a rigid body x^2/a^2 + (y^2+z^2)/b^2 <= 1 discretised by its M surface points:
 * one factorisation, three motions (translation along x, along y, rotation about z). Returns
 * the status; out[0] = F_x / U, out[1] = F_y / U, out[2] = T_z / Omega. */
static inline int ht_body(size_t M, const double *x, double eps, double mu, double out[3])
{
    size_t n = 3 * M;
    double *G = malloc(n * n * sizeof(double)), *u = calloc(3 * n, sizeof(double));
    if (!G || !u) {
        free(G);
        free(u);
        return HYDRO_ERR_NOMEM;
    }
    hydro_mobility(NULL, M, x, eps, mu, G);
    for (size_t p = 0; p < M; p++) {
        u[3 * p] = 1.0;                   /* U e_x */
        u[n + 3 * p + 1] = 1.0;           /* U e_y */
        u[2 * n + 3 * p] = -x[3 * p + 1]; /* e_z x r */
        u[2 * n + 3 * p + 1] = x[3 * p];
    }
    int st = hydro_solve_forces(n, G, 3, u);
    out[0] = out[1] = out[2] = 0.0;
    for (size_t p = 0; p < M; p++) {
        out[0] += u[3 * p];
        out[1] += u[n + 3 * p + 1];
        out[2] += x[3 * p] * u[2 * n + 3 * p + 1] - x[3 * p + 1] * u[2 * n + 3 * p];
    }
    free(G);
    free(u);
    return st;
}

/* Gauss-Legendre nodes and weights on [-1, 1] (Newton on P_n). */
static inline void ht_gauss(int n, double *t, double *w)
{
    for (int i = 0; i < n; i++) {
        double z = cos(HT_PI * (i + 0.75) / (n + 0.5)), dp = 1.0;
        for (int it = 0; it < 100; it++) {
            double p0 = 1.0, p1 = z;
            for (int k = 2; k <= n; k++) {
                double p2 = ((2.0 * k - 1.0) * z * p1 - (k - 1.0) * p0) / k;
                p0 = p1;
                p1 = p2;
            }
            if (n == 1)
                p1 = z, p0 = 1.0;
            dp = n * (z * p1 - p0) / (z * z - 1.0);
            double dz = p1 / dp;
            z -= dz;
            if (fabs(dz) < 1e-16)
                break;
        }
        t[i] = z;
        w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
    }
}

/* Regularised Stokeslets of size (and contact distance) a in viscosity mu; the discretisation
 * and the rest of m->hydro are left as they are. */
static inline void ht_stokes(sim_model *m, double a, double mu)
{
    m->hydro.on = 1;
    m->hydro.eps = a;
    m->hydro.mu = mu;
    m->hydro.contact = a;
}

/* The scene text (named name) with the overrides ov [n] is refused, the message naming path. */
static inline void ht_refused(const char *name, const char *text, const char *const *ov, size_t n,
                              const char *path)
{
    char err[600];
    cJSON *t = scene_parse(name, text, ov, n, err, sizeof err);
    int ok = t == NULL && strstr(err, path) != NULL;
    if (!ok)
        fprintf(stderr, "expected a refusal naming %s, got: %s\n", path, t ? "(accepted)" : err);
    CHECK(ok);
    cJSON_Delete(t);
}

#endif
