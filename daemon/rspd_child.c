/* rspd's child processes (rspd_child.h). */
#include "rspd_child.h"

#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

extern char **environ;

int rspd_child_path(const char *name, char *buf, size_t n)
{
    char exe[4096];
    const ssize_t k = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (k <= 0)
        return -1;
    exe[k] = 0;
    char *slash = strrchr(exe, '/');
    if (!slash)
        return -1;
    *slash = 0;
    const int w = snprintf(buf, n, "%s/%s", exe, name);
    return w >= 0 && (size_t)w < n ? 0 : -1;
}

int rspd_child_spawn(const rspd_child_spec_t *spec, pid_t *pid_out, int *fd_out, char *why, size_t n)
{
    int sv[2];
    if (socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0, sv)) {
        snprintf(why, n, "no socket pair: %s", strerror(errno));
        return -1;
    }
    posix_spawn_file_actions_t fa;
    posix_spawnattr_t at;
    sigset_t none, dfl;
    sigemptyset(&none);
    sigemptyset(&dfl);
    for (int i = 0; i < spec->n_default_signals; i++)
        sigaddset(&dfl, spec->default_signals[i]);
    pid_t pid = 0;
    int rc = posix_spawn_file_actions_init(&fa);
    if (!rc) {
        rc = posix_spawnattr_init(&at);
        if (!rc) {
            /* dup2 onto a fixed fd clears its close-on-exec */
            rc = posix_spawn_file_actions_adddup2(&fa, sv[1], spec->sock_to);
            if (!rc && spec->extra_fd >= 0)
                rc = posix_spawn_file_actions_adddup2(&fa, spec->extra_fd, spec->extra_to);
            if (!rc)
                rc = posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
            if (!rc)
                rc = posix_spawnattr_setflags(&at, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
            if (!rc)
                rc = posix_spawnattr_setsigmask(&at, &none);
            if (!rc)
                rc = posix_spawnattr_setsigdefault(&at, &dfl);
            if (!rc)
                rc = posix_spawn(&pid, spec->exe, &fa, &at, spec->argv, environ);
            posix_spawnattr_destroy(&at);
        }
        posix_spawn_file_actions_destroy(&fa);
    }
    close(sv[1]);
    if (rc) {
        close(sv[0]);
        snprintf(why, n, "posix_spawn %s: %s", spec->exe, strerror(rc));
        return -1;
    }
    const int fl = fcntl(sv[0], F_GETFL);
    if (fl < 0 || fcntl(sv[0], F_SETFL, fl | O_NONBLOCK)) {
        close(sv[0]);
        (void)rspd_child_kill(pid);
        snprintf(why, n, "cannot make the socket non-blocking");
        return -1;
    }
    *pid_out = pid;
    *fd_out = sv[0];
    return 0;
}

int rspd_child_kill(pid_t pid)
{
    int status = 0;
    (void)kill(pid, SIGKILL); /* fails only if it is gone already: reaped below either way */
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    return status;
}

int rspd_child_reap_within(pid_t pid, int ms)
{
    int status = 0;
    for (int i = 0; i < ms / 20; i++) {
        if (waitpid(pid, &status, WNOHANG) == pid)
            return status;
        struct timespec ts = {0, 20 * 1000000L};
        nanosleep(&ts, NULL);
    }
    return rspd_child_kill(pid);
}

int rspd_child_backoff_exit(rspd_child_backoff_t *b, int64_t now_us)
{
    if (now_us - b->started_us >= (int64_t)RSPD_CHILD_STABLE_S * 1000000)
        b->exits_in_row = 0;
    b->exits_in_row++;
    if (b->exits_in_row > RSPD_CHILD_MAX_RESTARTS)
        return 1;
    b->next_spawn_us = now_us + ((int64_t)RSPD_CHILD_BACKOFF_MS * 1000 << (b->exits_in_row - 1));
    return 0;
}

void rspd_child_status_fields(int status, char *buf, size_t n)
{
    if (WIFSIGNALED(status))
        snprintf(buf, n, "\"signal\": %d", WTERMSIG(status));
    else
        snprintf(buf, n, "\"exit_code\": %d", WIFEXITED(status) ? WEXITSTATUS(status) : -1);
}
