/* Minimal assertion helpers for rsp's C unit tests (one executable per file,
 * registered with ctest). A failed check prints file:line and the values, and
 * the test exits non-zero at the end; it never aborts mid-way so one run shows
 * every failure. */
#ifndef RSP_TEST_H
#define RSP_TEST_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

static int rsp_test_failures = 0;
static int rsp_test_checks = 0;

#define CHECK(cond)                                                            \
    do {                                                                       \
        rsp_test_checks++;                                                     \
        if (!(cond)) {                                                         \
            rsp_test_failures++;                                               \
            fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__,   \
                    #cond);                                                    \
        }                                                                      \
    } while (0)

#define CHECK_MSG(cond, ...)                                                   \
    do {                                                                       \
        rsp_test_checks++;                                                     \
        if (!(cond)) {                                                         \
            rsp_test_failures++;                                               \
            fprintf(stderr, "%s:%d: CHECK failed: %s: ", __FILE__, __LINE__,   \
                    #cond);                                                    \
            fprintf(stderr, __VA_ARGS__);                                      \
            fputc('\n', stderr);                                               \
        }                                                                      \
    } while (0)

#define CHECK_NEAR(a, b, tol)                                                  \
    do {                                                                       \
        double rsp_a_ = (a), rsp_b_ = (b);                                     \
        rsp_test_checks++;                                                     \
        if (!(fabs(rsp_a_ - rsp_b_) <= (tol))) {                               \
            rsp_test_failures++;                                               \
            fprintf(stderr, "%s:%d: CHECK_NEAR failed: %s = %.15g, %s = %.15g, " \
                    "|diff| = %.3g > %.3g\n", __FILE__, __LINE__, #a, rsp_a_,  \
                    #b, rsp_b_, fabs(rsp_a_ - rsp_b_), (double)(tol));         \
        }                                                                      \
    } while (0)

#define CHECK_EQ_INT(a, b)                                                     \
    do {                                                                       \
        long long rsp_a_ = (long long)(a), rsp_b_ = (long long)(b);            \
        rsp_test_checks++;                                                     \
        if (rsp_a_ != rsp_b_) {                                                \
            rsp_test_failures++;                                               \
            fprintf(stderr, "%s:%d: CHECK_EQ failed: %s = %lld, %s = %lld\n",  \
                    __FILE__, __LINE__, #a, rsp_a_, #b, rsp_b_);               \
        }                                                                      \
    } while (0)

/* Print the closing line ctest users read and return the exit status. */
static inline int rsp_test_finish(const char *name)
{
    printf("%s: %d checks, %d failed\n", name, rsp_test_checks,
           rsp_test_failures);
    return rsp_test_failures ? EXIT_FAILURE : EXIT_SUCCESS;
}

#endif
