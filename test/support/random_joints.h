/* Reproducible pseudo-random numbers for the tests: the 64-bit linear
 * congruential generator the tests seed by hand (same sequence for the
 * same seed), and random joint vectors drawn from it. */
#ifndef RSP_TEST_RANDOM_JOINTS_H
#define RSP_TEST_RANDOM_JOINTS_H

/* Uniform in [0, 1), advancing *s. */
double test_urand(unsigned long long *s);

/* Joints 1..7 each uniform in [-pi, pi): FK of these gives every kind of
 * reachable pose. */
void test_random_joints(unsigned long long *s, double q[7]);

#endif
