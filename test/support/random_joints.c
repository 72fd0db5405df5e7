/* Reproducible pseudo-random numbers for the tests (random_joints.h). */
#include "support/random_joints.h"

#include <math.h>

double test_urand(unsigned long long *s)
{
    *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(*s >> 11) / 9007199254740992.0;
}

void test_random_joints(unsigned long long *s, double q[7])
{
    for (int j = 0; j < 7; j++)
        q[j] = (2.0 * test_urand(s) - 1.0) * M_PI;
}
