/* rspd's options: flags, and an optional config file of `key = value` lines
 * (the flags' names without "--"; '#' starts a comment). Flags given on the
 * command line win over the file. Everything is validated; a bad value is
 * named and start-up refused (exit 2). */
#ifndef RSPD_CONFIG_H
#define RSPD_CONFIG_H

typedef struct rspd_config {
    char lcm_url[512];     /* "" = LCM_DEFAULT_URL if set, else LCM's default */
    char tables[4096];     /* table directory (default: cli_tables_dir) */
    char log_dir[4096];    /* JSON-lines log and snapshots (default "rspd-log") */
    double rate;           /* setpoint rate, Hz (default 500; 10..2000) */
    int watchdog_ms;       /* robot_state_t timeout (default 500; 20..60000) */
    double polish_budget;  /* Ipopt CPU budget for the crawl polish, s (default 2; 0.05..60) */
    int snapshot_width, snapshot_height; /* default 640 x 480 */
    double status_hz;      /* executing status rate (default 2) */
    double amax;           /* the robot's joint-acceleration limit, rad/s^2 (--max-joint-accel, or
                              --amax): the default and the bound of every request (default
                              RSPD_AMAX_DEFAULT; RSPD_AMAX_MIN..MAX) */
    double vmax;           /* the robot's joint-speed limit, rad/s (--max-joint-speed): the bound of
                              every request (default: the model's v_max; RSPD_VMAX_MIN..MAX) */
    int rt_cpu;            /* the setpoint thread's CPU (--rt-cpu): RSPD_RT_CPU_AUTO (default: the
                              last CPU rspd may use, when it may use two or more), RSPD_RT_CPU_NONE,
                              or a CPU number 0..1023 */
} rspd_config_t;

#define RSPD_RT_CPU_AUTO (-2)
#define RSPD_RT_CPU_NONE (-1)

/* Defaults, then the config file (if --config FILE), then the flags.
 * Returns 0; 1 when --help was printed; -1 after printing the error. */
int rspd_config_parse(rspd_config_t *c, int argc, char **argv);

#endif
