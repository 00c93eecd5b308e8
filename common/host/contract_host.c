/* contract_host.c: the host programs' contract_failed (see common/contract.h): the place and
 * the broken condition on stderr, then abort() (a core dump, or the sanitizers' report). */
#include "contract.h"

#include <stdio.h>
#include <stdlib.h>

void contract_failed(const char *file, int line, const char *cond)
{
    fprintf(stderr, "cilium: contract broken at %s:%d: %s\n", file, line, cond);
    fflush(stderr);
    abort();
}
