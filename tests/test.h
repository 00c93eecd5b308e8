/* test.h: the tests' harness. CHECK macros that count and report where they failed, and
 * test_summary(), which prints the closing line "N passed, N failed" and gives the exit
 * status; test_read_file, the tests' one file reader. Header-only; include it in exactly one
 * translation unit per test executable. */
#ifndef CILIUM_TEST_H
#define CILIUM_TEST_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

static int test_passed_count;
static int test_failed_count;

/* Record one check; print the failing expression with its place. */
static inline int test_record(int ok, const char *file, int line, const char *what)
{
    if (ok) {
        test_passed_count++;
    } else {
        test_failed_count++;
        fprintf(stderr, "%s:%d: FAILED: %s\n", file, line, what);
    }
    return ok;
}

#define CHECK(cond) test_record((cond) ? 1 : 0, __FILE__, __LINE__, #cond)

/* |a - b| <= tol, printing both values on failure. */
#define CHECK_NEAR(a, b, tol)                                                                      \
    do {                                                                                           \
        double check_a_ = (double)(a), check_b_ = (double)(b), check_t_ = (double)(tol);           \
        if (!test_record(fabs(check_a_ - check_b_) <= check_t_, __FILE__, __LINE__,                \
                         #a " ~ " #b " within " #tol))                                             \
            fprintf(stderr, "    %.17g vs %.17g (diff %.3g)\n", check_a_, check_b_,                \
                    fabs(check_a_ - check_b_));                                                    \
    } while (0)

/* Integer equality, printing both values on failure. */
#define CHECK_EQ(a, b)                                                                             \
    do {                                                                                           \
        long long check_a_ = (long long)(a), check_b_ = (long long)(b);                            \
        if (!test_record(check_a_ == check_b_, __FILE__, __LINE__, #a " == " #b))                  \
            fprintf(stderr, "    %lld vs %lld\n", check_a_, check_b_);                             \
    } while (0)

/* The whole of a file, NUL-terminated, malloc'd (free it); NULL when it cannot be read.
 * *len (may be NULL) gets its length. The one file reader of the tests. */
static inline char *test_read_file(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    size_t cap = 4096, n = 0;
    char *b = malloc(cap);
    while (b) {
        n += fread(b + n, 1, cap - n - 1, f);
        if (n + 1 < cap || ferror(f))
            break;
        char *nb = realloc(b, cap *= 2);
        if (!nb)
            free(b);
        b = nb;
    }
    int bad = ferror(f);
    fclose(f);
    if (!b || bad) {
        free(b);
        return NULL;
    }
    b[n] = 0;
    if (len)
        *len = n;
    return b;
}

/* Print the closing line and return the process exit status. */
static inline int test_summary(void)
{
    printf("%d passed, %d failed\n", test_passed_count, test_failed_count);
    return test_failed_count == 0 && test_passed_count > 0 ? 0 : 1;
}

#endif
