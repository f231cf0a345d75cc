/* fs_test.h - the few macros every test uses: failures print file:line and the values, the test
 * keeps going and main returns non-zero if anything failed. */
#ifndef FS_TEST_H
#define FS_TEST_H
#include <math.h>
#include <stdio.h>

static int fs_test_failures = 0;

#define CHECK(cond)                                                                  \
    do {                                                                             \
        if (!(cond)) {                                                               \
            fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond); \
            fs_test_failures++;                                                      \
        }                                                                            \
    } while (0)
#define CHECK_NEAR(a, b, tol)                                                                           \
    do {                                                                                                \
        double a_ = (a), b_ = (b);                                                                      \
        if (!(fabs(a_ - b_) <= (tol))) {                                                                \
            fprintf(stderr, "%s:%d: CHECK_NEAR failed: %s = %.12g, %s = %.12g, |diff| = %.3g > %.3g\n", \
                    __FILE__, __LINE__, #a, a_, #b, b_, fabs(a_ - b_), (double)(tol));                  \
            fs_test_failures++;                                                                         \
        }                                                                                               \
    } while (0)
#define CHECK_EQ_INT(a, b)                                                                                         \
    do {                                                                                                           \
        long long a_ = (a), b_ = (b);                                                                              \
        if (a_ != b_) {                                                                                            \
            fprintf(stderr, "%s:%d: CHECK_EQ failed: %s = %lld, %s = %lld\n", __FILE__, __LINE__, #a, a_, #b, b_); \
            fs_test_failures++;                                                                                    \
        }                                                                                                          \
    } while (0)
#define TEST_RESULT() (fs_test_failures ? (fprintf(stderr, "%d check(s) failed\n", fs_test_failures), 1) : 0)

/* Deterministic random numbers for tests (xorshift64*). */
static inline double fs_test_rand(unsigned long long *s)
{
    *s ^= *s >> 12;
    *s ^= *s << 25;
    *s ^= *s >> 27;
    return (double)((*s * 2685821657736338717ULL) >> 11) * (1.0 / 9007199254740992.0);
}
#endif
