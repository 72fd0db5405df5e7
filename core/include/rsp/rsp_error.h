/* Error reporting shared by every rsp API.
 *
 * Functions return 0 on success or one of the negative codes below. Where a
 * function takes an `rsp_err_t *err`, it also writes a sentence the caller can
 * show a person (which file, which field, which bound). `err` may be NULL. */
#ifndef RSP_ERROR_H
#define RSP_ERROR_H

#ifdef __cplusplus
extern "C" {
#endif

enum {
    RSP_OK = 0,
    RSP_EINVAL = -1,       /* an argument is out of range or malformed */
    RSP_ENOMEM = -2,       /* allocation failed */
    RSP_EIO = -3,          /* a file could not be read or written */
    RSP_EFORMAT = -4,      /* a file is not what it claims (magic, size, layout) */
    RSP_EVERSION = -5,     /* unsupported format version */
    RSP_EMODEL = -6,       /* file was built for another robot model (hash) */
    RSP_ECHECKSUM = -7,    /* payload checksum mismatch */
    RSP_EUNREACHABLE = -8, /* pose outside the limb's workspace / no solution */
    RSP_ENOCONVERGE = -9,  /* iterative method did not converge */
    RSP_ERANGE = -10       /* query outside a table's grid */
};

#define RSP_ERR_MSG_LEN 256

typedef struct rsp_err {
    int code;
    char message[RSP_ERR_MSG_LEN];
} rsp_err_t;

/* Short fixed name of a code, e.g. "checksum mismatch". Never NULL. */
const char *rsp_strerror(int code);

/* Fill err (if not NULL) with code and a printf-style message; returns code. */
int rsp_err_set(rsp_err_t *err, int code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* Reset err to success (if not NULL). */
void rsp_err_clear(rsp_err_t *err);

#ifdef __cplusplus
}
#endif
#endif
