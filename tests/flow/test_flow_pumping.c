/* test_flow_pumping: the flux a cilium pumps above a wall, two ways. At every sample of the
 * rig's period (beating above a wall 2 mm below its base), the flux through a half-plane normal
 * to the wall, integrated numerically from the flow, equals Blake's (1 / (pi mu)) sum F_x h of
 * the forces (an exact identity of the image system); the same through half-planes on both
 * sides of the filament; the period averages agree; a coarser quadrature differs more (the
 * integration is resolved, not tuned). */
#include "flowtest.h"
#include "test.h"

#include <string.h>

int main(void)
{
    const char *ow[] = { "fluid.model=stokeslets",
                         "fluid.coefficients=null",
                         "fluid.wall={\"point\":[0,-0.002],\"normal\":[0,1]}",
                         "actuation.centre=1.5707963267948966",
                         "actuation.amplitude=1.2",
                         "run.samples_per_period=10" };
    sim_model m;
    if (!CHECK(ft_model(&m, ow, 6) == 0))
        return test_summary();
    flow_table tb;
    if (!CHECK(ft_record(&m, m.hydro.eps, 1, &tb) == 0)) {
        sim_model_free(&m);
        return test_summary();
    }
    flow_fluid fl = ft_wall_fluid(&m);
    double e[3] = { 1, 0, 0 }, c1[3] = { 0.18, 0.0, 0.0 }, c2[3] = { -0.12, 0.03, 0.01 };
    double qb = 0, qi = 0, qi2 = 0, worst = 0, worst2 = 0, worst_coarse = 0, scale = 0;
    size_t n3 = 3 * tb.M;
    for (size_t j = 0; j < tb.ns; j++) {
        const double *y = tb.y + j * n3, *f = tb.f + j * n3;
        double b = flow_flux_blake(&fl, tb.M, y, f, e);
        double i1 = flow_flux_integrated(&fl, tb.M, y, f, e, c1, 6);
        double i2 = flow_flux_integrated(&fl, tb.M, y, f, e, c2, 6);
        double ic = flow_flux_integrated(&fl, tb.M, y, f, e, c1, 2);
        scale = fmax(scale, fabs(b));
        worst = fmax(worst, fabs(i1 - b));
        worst2 = fmax(worst2, fabs(i2 - b));
        worst_coarse = fmax(worst_coarse, fabs(ic - b));
        qb += b / (double)tb.ns;
        qi += i1 / (double)tb.ns;
        qi2 += i2 / (double)tb.ns;
    }
    printf("flux: Blake vs integrated, worst over %zu samples %.2g (x = 3 L), %.2g (x = -2 L) of "
           "max %.3g m^3/s; 2-point rule %.2g\n",
           tb.ns, worst, worst2, scale, worst_coarse);
    printf("mean flux: Blake %.6g, integrated %.6g, %.6g m^3/s\n", qb, qi, qi2);
    CHECK(scale > 0);
    CHECK(worst < 1e-8 * scale && worst2 < 1e-8 * scale);
    CHECK(worst_coarse > worst);
    CHECK(fabs(qb) > 1e-3 * scale);
    CHECK_NEAR(qi, qb, 1e-8 * scale);
    CHECK_NEAR(qi2, qb, 1e-8 * scale);
    flow_table_free(&tb);
    sim_model_free(&m);
    return test_summary();
}
