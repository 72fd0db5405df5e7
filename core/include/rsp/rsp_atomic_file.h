/* Writing a file so that a crash leaves either the old file or the whole new
 * one under its name, never a part: a temporary file beside it (mkstemp,
 * same filesystem, mode 0644), written, fsync'd, renamed over the target,
 * and the directory fsync'd so the rename itself survives. Used for every
 * table (rsp_table_write) and snapshot. */
#ifndef RSP_ATOMIC_FILE_H
#define RSP_ATOMIC_FILE_H

#include <stdio.h>

#include "rsp/rsp_error.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct rsp_atomic_file {
    int fd;          /* the temporary file, open for writing */
    char tmp[4200];  /* its name */
    char path[4096]; /* the target */
} rsp_atomic_file_t;

/* Create the temporary file for path. 0, RSP_EINVAL (path empty or too
 * long) or RSP_EIO, named in err. */
int rsp_atomic_open(rsp_atomic_file_t *f, const char *path, rsp_err_t *err);
/* Write n bytes to it (retrying short writes). 0 or RSP_EIO. */
int rsp_atomic_write(rsp_atomic_file_t *f, const void *data, size_t n, rsp_err_t *err);
/* Flush, sync, close (fp: a stdio stream made on f->fd, or NULL), rename over
 * the target and sync its directory; on any failure the temporary file is
 * removed and the target left as it was. 0 or RSP_EIO naming the step. */
int rsp_atomic_commit(rsp_atomic_file_t *f, FILE *fp, rsp_err_t *err);
/* Give up: close (fp or f->fd) and remove the temporary file. */
void rsp_atomic_abort(rsp_atomic_file_t *f, FILE *fp);

#ifdef __cplusplus
}
#endif
#endif
