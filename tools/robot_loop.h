/* The stand-in robots' fixed-rate loop on LCM (rsp-fake-robot,
 * rsp-sim-robot): handle what arrives until an absolute deadline on the
 * monotonic clock, without ever blocking past it. */
#ifndef RSP_TOOLS_ROBOT_LOOP_H
#define RSP_TOOLS_ROBOT_LOOP_H

#include <signal.h>
#include <stdint.h>

#include <lcm/lcm.h>

/* The channels a robot speaks on (README, "The daemon"). */
#define CH_SETPOINT "RSP_JOINT_SETPOINT"
#define CH_STATE "RSP_ROBOT_STATE"
#define CH_HEARTBEAT "RSP_HEARTBEAT"
#define CH_STATUS "RSP_PLAN_STATUS"

/* Set by SIGINT/SIGTERM once robot_loop_on_stop_signals succeeded. */
extern volatile sig_atomic_t robot_loop_stop;
int robot_loop_on_stop_signals(void);

/* This run's robot identity for robot_state_t.robot_id: nonzero, different
 * for every start (rspd follows one identity until an operator resets it). */
int64_t robot_loop_identity(void);

/* Handles the messages that arrive until deadline (ns, rsp_clock_ns), then
 * sleeps the sub-millisecond rest with clock_nanosleep TIMER_ABSTIME; returns
 * early once *stop is set. -1 if LCM failed. */
int robot_loop_wait_until(lcm_t *lcm, int fd, int64_t deadline, volatile sig_atomic_t *stop);
/* Handles every message already waiting, without blocking. -1 if LCM failed. */
int robot_loop_drain(lcm_t *lcm, int fd);
/* After SIGTERM: handles what is still arriving until 50 ms pass quietly (at
 * most 0.5 s), so setpoints already sent count too. */
void robot_loop_flush(lcm_t *lcm, int fd);

#endif
