/* rspd's child processes (rspd-plan, rspd-render): each is installed next
 * to rspd, talks to it over one SOCK_SEQPACKET pair, and is restarted with
 * backoff when it dies, until it dies too often. One module so that both
 * children follow the same rules. */
#ifndef RSPD_CHILD_H
#define RSPD_CHILD_H

#include <stddef.h>
#include <stdint.h>
#include <sys/types.h>

/* Restart policy of every child: the first restart after
 * RSPD_CHILD_BACKOFF_MS, doubling with each exit in a row; a child that
 * ran RSPD_CHILD_STABLE_S resets the count; after RSPD_CHILD_MAX_RESTARTS
 * exits in a row the child is given up. */
#define RSPD_CHILD_MAX_RESTARTS 5
#define RSPD_CHILD_BACKOFF_MS 250
#define RSPD_CHILD_STABLE_S 30

/* The path of executable name in the directory of this process's own
 * executable into buf (n bytes). 0, or -1 when it cannot be told or does
 * not fit. */
int rspd_child_path(const char *name, char *buf, size_t n);

/* What a child is started with. */
typedef struct {
    const char *exe;          /* path of the executable */
    char *const *argv;        /* NULL-terminated */
    int sock_to;              /* fd number of its end of the pair in the child */
    int extra_fd, extra_to;   /* one more of rspd's fds passed on as extra_to; -1: none */
    const int *default_signals; /* signals set to their default action in the child */
    int n_default_signals;
} rspd_child_spec_t;

/* Starts a child with its end of a new socket pair, stdin on /dev/null and
 * no signal blocked; every other fd of rspd's is close-on-exec. 0 with the
 * child's pid and rspd's (non-blocking, close-on-exec) end in *fd, or -1
 * with the reason in why (n bytes); a half-started child is killed and
 * reaped. */
int rspd_child_spawn(const rspd_child_spec_t *spec, pid_t *pid, int *fd, char *why, size_t n);

/* Kills child pid (rspd's own, not yet reaped) and reaps it: its wait
 * status. */
int rspd_child_kill(pid_t pid);

/* Reaps child pid if it exits within ms (polled every 20 ms), else kills
 * and reaps it: its wait status. */
int rspd_child_reap_within(pid_t pid, int ms);

/* The exits of one child in a row, for its restarts. */
typedef struct {
    int64_t started_us;    /* when the running child was started */
    int64_t next_spawn_us; /* when the next may start */
    int exits_in_row;
} rspd_child_backoff_t;

/* Counts an exit at now_us: 1 when the child has exited more than
 * RSPD_CHILD_MAX_RESTARTS times in a row, each within RSPD_CHILD_STABLE_S of
 * its start (give it up), else 0 with the next start set. */
int rspd_child_backoff_exit(rspd_child_backoff_t *b, int64_t now_us);

/* A wait status as log fields: "\"signal\": N" or "\"exit_code\": N". */
void rspd_child_status_fields(int status, char *buf, size_t n);

#endif
