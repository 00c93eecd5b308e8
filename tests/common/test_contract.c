/* test_contract.c: a broken contract in common/ (a programmer error, common/contract.h) ends
 * the host program through the one hook: "cilium: contract broken at FILE:LINE: COND" on
 * stderr, then SIGABRT (the firmware's hook, a board fault exit, is in its board layer). Each case
 * runs in a child whose stderr is read back; a kept contract costs nothing and returns. */
#define _POSIX_C_SOURCE 200809L
#include "contract.h"
#include "fil.h"
#include "profile.h"
#include "test.h"

#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

static double h[3] = { 0.4, 0.3, 0.3 }, cn[3] = { 1, 1, 1 }, ct[3] = { 0.5, 0.5, 0.5 };

static fil_model model(void)
{
    fil_model m;
    memset(&m, 0, sizeof m);
    m.n_links = 3;
    m.h = h;
    m.c_n = cn;
    m.c_t = ct;
    m.law.kind = FIL_LAW_UNIFORM;
    m.law.E = 1e-2;
    fil_model_prepare(&m);
    return m;
}

static void joint_past_the_end(void)
{
    fil_model m = model();
    (void)fil_joint_length(&m, 2); /* joints are 0 and 1 */
}

static void solve_without_workspace(void)
{
    fil_model m = model();
    double alpha[2] = { 0, 0 }, da[2];
    fil_out out;
    memset(&out, 0, sizeof out);
    out.dalpha = da;
    fil_solve(&m, 0.0, 1.0, alpha, NULL, NULL, &out);
}

static void profile_of_no_kind(void)
{
    profile_params p = profile_sine_default(1.0, 1.0);
    p.kind = (profile_kind)7;
    (void)profile_angle(&p, 0.5);
}

/* Run f in a child; expect SIGABRT and the message naming cond. */
static void broken(const char *name, void (*f)(void), const char *file, const char *cond)
{
    int pfd[2];
    CHECK(pipe(pfd) == 0);
    fflush(NULL);
    pid_t pid = fork();
    if (pid == 0) {
        dup2(pfd[1], 2);
        close(pfd[0]);
        f();
        _exit(0); /* the contract held: no abort */
    }
    close(pfd[1]);
    char buf[512] = "";
    size_t n = 0;
    ssize_t r;
    while (n + 1 < sizeof buf && (r = read(pfd[0], buf + n, sizeof buf - 1 - n)) > 0)
        n += (size_t)r;
    buf[n] = 0;
    close(pfd[0]);
    int st = 0;
    waitpid(pid, &st, 0);
    printf("  %s: %s", name, buf[0] ? buf : "(nothing on stderr)\n");
    CHECK(WIFSIGNALED(st) && WTERMSIG(st) == SIGABRT);
    CHECK(strstr(buf, "cilium: contract broken at ") != NULL);
    CHECK(strstr(buf, file) != NULL);
    CHECK(strstr(buf, cond) != NULL);
}

int main(void)
{
    broken("fil_joint_length past the last joint", joint_past_the_end,
           "fil.c:", "i + 1 < m->n_links");
    broken("fil_solve without workspace", solve_without_workspace, "fil.c:", "work != NULL");
    broken("profile_eval of no kind", profile_of_no_kind, "profile.c:", "p->kind == PROFILE_SINE");
    /* kept contracts return normally */
    fil_model m = model();
    CHECK_NEAR(fil_joint_length(&m, 1), 0.3, 1e-15);
    return test_summary();
}
