/* test_cv_call.c: CV_CALL names the CVODE call that failed and its flag (a real failure:
 * negative tolerances on a live solver), and passes a successful call through; the N-link
 * simulator's set-up names its failing call (a negative rtol, which only a model
 * built by hand can have: the scene schema refuses it). */
#include "cv_call.h"
#include "sim.h"
#include "test.h"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <string.h>

static int rhs(sunrealtype t, N_Vector y, N_Vector ydot, void *ud)
{
    (void)t;
    (void)ud;
    N_VScale(-1.0, y, ydot);
    return 0;
}

int main(void)
{
    SUNContext ctx;
    CHECK(SUNContext_Create(NULL, &ctx) == 0);
    N_Vector y = N_VNew_Serial(1, ctx);
    N_VConst(1.0, y);
    void *mem = CVodeCreate(CV_BDF, ctx);
    char err[256] = "";
    CHECK_EQ(CV_CALL(CVodeInit(mem, rhs, 0.0, y), err, sizeof err, "test"), 0);
    CHECK(err[0] == 0);
    CHECK_EQ(CV_CALL(CVodeSStolerances(mem, -1.0, 1e-10), err, sizeof err, "test"), -1);
    printf("  %s\n", err);
    CHECK(!strcmp(err, "test: CVodeSStolerances failed (CV_ILL_INPUT)"));
    CVodeFree(&mem);
    N_VDestroy(y);
    SUNContext_Free(&ctx);

    sim_model m;
    CHECK(sim_model_init(&m, 3) == 0);
    for (int k = 0; k < 3; k++) {
        m.h[k] = 1.0 / 3;
        m.c_n[k] = 1.0;
        m.c_t[k] = 0.5;
    }
    m.fil.law.kind = FIL_LAW_UNIFORM;
    m.fil.law.E = 1e-2;
    fil_model_prepare(&m.fil);
    m.rtol = -1.0;
    sim_data *d = sim_data_new(&m);
    CHECK(d && sim_reset(d, 0.0, NULL) == SIM_ERR_SOLVER);
    if (d) {
        printf("  %s\n", sim_data_error(d));
        CHECK(strstr(sim_data_error(d), "sim: CVodeSStolerances failed (CV_ILL_INPUT) at t = 0"));
    }
    sim_data_free(d);
    sim_model_free(&m);
    return test_summary();
}
