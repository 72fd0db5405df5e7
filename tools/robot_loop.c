/* The stand-in robots' fixed-rate LCM loop (robot_loop.h). */
#include "robot_loop.h"

#include <errno.h>
#include <poll.h>
#include <time.h>
#include <unistd.h>

#include "cli_args.h"
#include "rsp/rsp_clock.h"

volatile sig_atomic_t robot_loop_stop = 0;

static void on_stop_signal(int sig)
{
    (void)sig;
    robot_loop_stop = 1;
}

int robot_loop_on_stop_signals(void) { return cli_on_stop_signals(on_stop_signal); }

int64_t robot_loop_identity(void)
{
    static int64_t id; /* fixed at the first call */
    if (id)
        return id;
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    const uint64_t mix = ((uint64_t)getpid() << 40) ^ ((uint64_t)ts.tv_sec << 20) ^ (uint64_t)ts.tv_nsec;
    id = (int64_t)(mix & (uint64_t)INT64_MAX);
    if (!id)
        id = 1;
    return id;
}

int robot_loop_wait_until(lcm_t *lcm, int fd, int64_t deadline, volatile sig_atomic_t *stop)
{
    for (;;) {
        if (*stop)
            return 0;
        const int64_t left = deadline - rsp_clock_ns();
        if (left <= 1000000)
            break;
        struct pollfd pfd = {.fd = fd, .events = POLLIN};
        const int rc = poll(&pfd, 1, (int)((left - 1000000) / 1000000));
        if (rc < 0 && errno != EINTR)
            return -1;
        if (rc > 0 && lcm_handle(lcm) != 0)
            return -1;
    }
    const struct timespec t = {.tv_sec = (time_t)(deadline / 1000000000), .tv_nsec = (long)(deadline % 1000000000)};
    while (!*stop && clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &t, NULL) == EINTR) {
    }
    return 0;
}

int robot_loop_drain(lcm_t *lcm, int fd)
{
    for (int k = 0; k < 100000; k++) {
        struct pollfd pfd = {.fd = fd, .events = POLLIN};
        const int rc = poll(&pfd, 1, 0);
        if (rc < 0 && errno == EINTR)
            continue;
        if (rc < 0)
            return -1;
        if (rc == 0)
            return 0;
        if (lcm_handle(lcm) != 0)
            return -1;
    }
    return 0;
}

void robot_loop_flush(lcm_t *lcm, int fd)
{
    const int64_t t_end = rsp_clock_ns() + 500000000;
    int64_t quiet_until = rsp_clock_ns() + 50000000;
    while (rsp_clock_ns() < quiet_until && rsp_clock_ns() < t_end) {
        struct pollfd pfd = {.fd = fd, .events = POLLIN};
        const int rc = poll(&pfd, 1, 10);
        if (rc > 0) {
            if (lcm_handle(lcm) != 0)
                break;
            quiet_until = rsp_clock_ns() + 50000000;
        } else if (rc < 0 && errno != EINTR) {
            break;
        }
    }
}
