/* cv_call.h: every CVODE set-up call checked, the failing one named. CV_CALL(call, err,
 * errlen, who) evaluates call (a CVODE function returning a flag); on a negative flag it writes
 * "WHO: FUNCTION failed (FLAG_NAME)" into err, e.g. "beam: CVodeSStolerances failed
 * (CV_ILL_INPUT)", and yields -1; else 0. So a chain of set-up calls stops at the first that
 * fails and says which, instead of an OR of flags and "set-up failed".
 * Host only (snprintf); err is the caller's buffer. */
#ifndef CILIUM_CV_CALL_H
#define CILIUM_CV_CALL_H

#include <stddef.h>

int cv_call_check(int flag, const char *call_text, const char *who, char *err, size_t errlen);

#define CV_CALL(call, err, errlen, who) cv_call_check((call), #call, (who), (err), (errlen))

#endif
