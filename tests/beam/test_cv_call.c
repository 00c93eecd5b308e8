/* test_cv_call.c: CV_CALL names the CVODE call that failed and its flag (a real failure:
 * negative tolerances on a live solver), and passes a successful call through. */
#include "cv_call.h"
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
    return test_summary();
}
