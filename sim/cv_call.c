/* cv_call.c: see cv_call.h. */
#include "cv_call.h"

#include <cvode/cvode.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int cv_call_check(int flag, const char *call_text, const char *who, char *err, size_t errlen)
{
    if (flag >= 0)
        return 0;
    /* the function's name: the call's text up to its opening parenthesis */
    const char *paren = strchr(call_text, '(');
    int len = paren ? (int)(paren - call_text) : (int)strlen(call_text);
    char *name = CVodeGetReturnFlagName(flag); /* malloc'd by CVODE */
    if (err && errlen)
        snprintf(err, errlen, "%s: %.*s failed (%s)", who, len, call_text, name ? name : "?");
    free(name);
    return -1;
}
