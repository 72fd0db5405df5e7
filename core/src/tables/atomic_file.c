/* Crash-safe file writes (rsp_atomic_file.h). */
#include "rsp/rsp_atomic_file.h"

#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

int rsp_atomic_open(rsp_atomic_file_t *f, const char *path, rsp_err_t *err)
{
    f->fd = -1;
    if (!path || !*path)
        return rsp_err_set(err, RSP_EINVAL, "file path is NULL or empty");
    const size_t n = strlen(path);
    if (n >= sizeof f->path)
        return rsp_err_set(err, RSP_EINVAL, "file path is too long (%zu bytes)", n);
    memcpy(f->path, path, n + 1);
    memcpy(f->tmp, path, n);
    memcpy(f->tmp + n, ".tmp.XXXXXX", sizeof ".tmp.XXXXXX");
    f->fd = mkstemp(f->tmp);
    if (f->fd < 0)
        return rsp_err_set(err, RSP_EIO, "%s: cannot create a temporary file: %s", path, strerror(errno));
    /* mkstemp creates 0600; tables and snapshots are shared read-only data */
    if (fchmod(f->fd, 0644) != 0) {
        const int saved = errno;
        rsp_atomic_abort(f, NULL);
        return rsp_err_set(err, RSP_EIO, "%s: chmod failed: %s", path, strerror(saved));
    }
    return RSP_OK;
}

int rsp_atomic_write(rsp_atomic_file_t *f, const void *data, size_t n, rsp_err_t *err)
{
    const unsigned char *p = data;
    while (n > 0) {
        const ssize_t k = write(f->fd, p, n);
        if (k < 0 && errno == EINTR)
            continue;
        if (k <= 0)
            return rsp_err_set(err, RSP_EIO, "%s: write failed: %s", f->path, k < 0 ? strerror(errno) : "no progress");
        p += k;
        n -= (size_t)k;
    }
    return RSP_OK;
}

/* fsync the directory holding path (some filesystems cannot: EINVAL is fine). */
static int sync_parent_dir(const char *path)
{
    char dir[4096];
    const char *slash = strrchr(path, '/');
    if (!slash) {
        dir[0] = '.';
        dir[1] = 0;
    } else {
        const size_t n = slash == path ? 1 : (size_t)(slash - path);
        memcpy(dir, path, n);
        dir[n] = 0;
    }
    const int fd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0)
        return -1;
    const int rc = fsync(fd), saved = errno;
    if (close(fd) != 0 && rc == 0)
        return -1;
    if (rc != 0 && saved != EINVAL) {
        errno = saved;
        return -1;
    }
    return 0;
}

int rsp_atomic_commit(rsp_atomic_file_t *f, FILE *fp, rsp_err_t *err)
{
    const char *step = NULL;
    int saved = 0;
    if (fp && fflush(fp) != 0)
        step = "write";
    else if (fsync(f->fd) != 0)
        step = "fsync";
    if (step)
        saved = errno;
    if ((fp ? fclose(fp) : close(f->fd)) != 0 && !step) {
        step = "close";
        saved = errno;
    }
    f->fd = -1;
    if (!step && rename(f->tmp, f->path) != 0) {
        step = "rename";
        saved = errno;
    }
    if (step) {
        unlink(f->tmp); /* best effort; the first error is what matters */
        return rsp_err_set(err, RSP_EIO, "%s: %s failed: %s", f->path, step, strerror(saved));
    }
    if (sync_parent_dir(f->path) != 0)
        return rsp_err_set(err, RSP_EIO, "%s: written, but syncing its directory failed: %s", f->path,
                           strerror(errno));
    return RSP_OK;
}

void rsp_atomic_abort(rsp_atomic_file_t *f, FILE *fp)
{
    if (fp)
        fclose(fp);
    else if (f->fd >= 0)
        close(f->fd);
    f->fd = -1;
    unlink(f->tmp);
}
