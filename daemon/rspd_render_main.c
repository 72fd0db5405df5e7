/* rspd-render: rspd's snapshot renderer, a process of its own so that
 * OSMesa/llvmpipe (and LLVM, ICU, Z3 under it) are never mapped into the
 * real-time daemon and a crash while drawing cannot end the setpoint stream.
 * rspd spawns it with its end of a SOCK_SEQPACKET pair on fd 3
 * (rspd_render_proto.h); it renders each job into the log dir (core/render/
 * snapshot.h) and answers it, and exits when rspd closes the pair. Not meant
 * to be run by hand. */
#include "rspd_render_proto.h"

#include "snapshot.h"

#include <errno.h>
#include <limits.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <unistd.h>

#define PROG "rspd-render"
/* Below the planner process, which shares the cores with it. */
#define RENDER_NICE 10

static int reply(int fd, int64_t seq, int rc, const char *message)
{
    rspd_render_reply_t r;
    memset(&r, 0, sizeof r);
    r.magic = RSPD_RENDER_MAGIC;
    r.seq = seq;
    r.rc = rc;
    snprintf(r.message, sizeof r.message, "%s", message ? message : "");
    for (;;) {
        const ssize_t k = send(fd, &r, sizeof r, MSG_NOSIGNAL);
        if (k == (ssize_t)sizeof r)
            return 0;
        if (k < 0 && errno == EINTR)
            continue;
        return -1;
    }
}

/* A job as received: every field checked before it is drawn. */
static const char *job_invalid(const rspd_render_job_t *j)
{
    if (j->magic != RSPD_RENDER_MAGIC)
        return "bad magic";
    if (j->seq <= 0)
        return "seq must be positive";
    if (j->n_path < 0 || j->n_path > RSPD_RENDER_PATH_POINTS)
        return "n_path out of range";
    if (!memchr(j->caption, 0, sizeof j->caption) || !memchr(j->name, 0, sizeof j->name))
        return "unterminated string";
    if (!j->name[0] || strchr(j->name, '/') || !strcmp(j->name, ".") || !strcmp(j->name, ".."))
        return "the file name must be a plain name in the log dir";
    return NULL;
}

static int parse_int(const char *s, int lo, int hi, int *out)
{
    char *end;
    errno = 0;
    const long v = strtol(s, &end, 10);
    if (errno || end == s || *end || v < lo || v > hi)
        return -1;
    *out = (int)v;
    return 0;
}

int main(int argc, char **argv)
{
    int width = 0, height = 0;
    if (argc != 5 || parse_int(argv[2], RSP_SNAPSHOT_MIN_SIZE, RSP_SNAPSHOT_MAX_SIZE, &width) ||
        parse_int(argv[3], RSP_SNAPSHOT_MIN_SIZE, RSP_SNAPSHOT_MAX_SIZE, &height)) {
        fprintf(stderr, "usage: " PROG " LOG_DIR WIDTH HEIGHT MODEL_HASH (spawned by rspd, fd 3 its socket)\n");
        return 2;
    }
    const char *dir = argv[1];
    const int fd = RSPD_RENDER_FD;
    int type = 0;
    socklen_t tl = sizeof type;
    if (getsockopt(fd, SOL_SOCKET, SO_TYPE, &type, &tl) || type != SOCK_SEQPACKET) {
        fprintf(stderr, PROG ": fd %d is not rspd's socket\n", fd);
        return 2;
    }
    /* rspd's other descriptors (its log, LCM's pipes) are not the
     * renderer's business */
    for (int k = RSPD_RENDER_FD + 1; k < 1024; k++)
        (void)close(k);
    /* rspd ends it by closing the pair: a stop signal to the process group
     * must not cut short the jobs already queued */
    signal(SIGINT, SIG_IGN);
    signal(SIGTERM, SIG_IGN);
    /* llvmpipe renders with one thread per core by default; one is enough
     * and leaves the other core to the setpoint loop */
    setenv("LP_NUM_THREADS", "1", 0);
    if (setpriority(PRIO_PROCESS, 0, RENDER_NICE))
        fprintf(stderr, PROG ": cannot lower its priority: %s\n", strerror(errno));

    rsp_model_params_t mp;
    rsp_model_params_default(&mp);
    rsp_model_t *model = NULL;
    rsp_err_t err;
    char hash[65], why[RSPD_RENDER_MESSAGE_LEN];
    rsp_snapshot_t *r = NULL;
    if (rsp_model_create(&mp, &model, &err)) {
        snprintf(why, sizeof why, "cannot build the robot model: %.180s", err.message);
        (void)reply(fd, 0, RSP_EINVAL, why);
        return 1;
    }
    rsp_model_hash_hex(model, hash);
    if (strcmp(hash, argv[4])) {
        snprintf(why, sizeof why, "its model (%.16s) is not rspd's (%.16s)", hash, argv[4]);
        (void)reply(fd, 0, RSP_EINVAL, why);
        rsp_model_destroy(model);
        return 1;
    }
    if (rsp_snapshot_create(model, width, height, &r, &err)) {
        snprintf(why, sizeof why, "no OSMesa renderer: %.200s", err.message);
        (void)reply(fd, 0, err.code ? err.code : RSP_EIO, why);
        rsp_model_destroy(model);
        return 1;
    }
    if (reply(fd, 0, 0, "ready")) {
        rsp_snapshot_destroy(r);
        rsp_model_destroy(model);
        return 1;
    }
    static rspd_render_job_t j; /* 20 KB: off the stack */
    char path[PATH_MAX + RSPD_RENDER_NAME_LEN];
    int status = 0;
    for (;;) {
        const ssize_t k = recv(fd, &j, sizeof j, 0);
        if (k == 0)
            break; /* rspd closed the pair */
        if (k < 0) {
            if (errno == EINTR)
                continue;
            status = errno == ECONNRESET ? 0 : 1;
            break;
        }
        if (k != (ssize_t)sizeof j) {
            snprintf(why, sizeof why, "a record of %zd bytes, not %zu", k, sizeof j);
            if (reply(fd, -1, RSP_EINVAL, why))
                break;
            continue;
        }
        const char *bad = job_invalid(&j);
        if (bad) {
            if (reply(fd, j.seq > 0 ? j.seq : -1, RSP_EINVAL, bad))
                break;
            continue;
        }
        rsp_snapshot_scene_t sc;
        memset(&sc, 0, sizeof sc);
        sc.config = j.config;
        sc.stance_mask = j.stance_mask;
        sc.has_com = j.has_com != 0;
        memcpy(sc.com, j.com, sizeof sc.com);
        sc.has_zmp = j.has_zmp != 0;
        memcpy(sc.zmp, j.zmp, sizeof sc.zmp);
        sc.n_path = j.n_path;
        sc.path = (const double(*)[3])j.path;
        sc.caption = j.caption;
        snprintf(path, sizeof path, "%s/%s", dir, j.name);
        const int rc = rsp_snapshot_render(r, &sc, path, &err);
        if (reply(fd, j.seq, rc, rc ? err.message : path))
            break;
    }
    rsp_snapshot_destroy(r);
    rsp_model_destroy(model);
    return status;
}
