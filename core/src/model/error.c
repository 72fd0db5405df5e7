/* Error codes and caller-visible messages (see rsp_error.h). */
#include "rsp/rsp_error.h"

#include <stdarg.h>
#include <stdio.h>

const char *rsp_strerror(int code)
{
    switch (code) {
    case RSP_OK: return "success";
    case RSP_EINVAL: return "invalid argument";
    case RSP_ENOMEM: return "out of memory";
    case RSP_EIO: return "i/o error";
    case RSP_EFORMAT: return "bad file format";
    case RSP_EVERSION: return "unsupported format version";
    case RSP_EMODEL: return "robot model mismatch";
    case RSP_ECHECKSUM: return "checksum mismatch";
    case RSP_EUNREACHABLE: return "unreachable";
    case RSP_ENOCONVERGE: return "did not converge";
    case RSP_ERANGE: return "outside table range";
    default: return "unknown error";
    }
}

int rsp_err_set(rsp_err_t *err, int code, const char *fmt, ...)
{
    if (err) {
        va_list ap;
        va_start(ap, fmt);
        err->code = code;
        if (vsnprintf(err->message, sizeof err->message, fmt, ap) < 0)
            err->message[0] = '\0';
        va_end(ap);
    }
    return code;
}

void rsp_err_clear(rsp_err_t *err)
{
    if (err) {
        err->code = RSP_OK;
        err->message[0] = '\0';
    }
}
