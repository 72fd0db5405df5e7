/* The record writer (rspd_log.h). */
#include "rspd_log.h"

#include "rsp/rsp_error.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

/* What closes a cut record: the mark, the brace and the newline. */
static const char TRUNCATED_TAIL[] = ", \"truncated\": true}\n";

int rspd_log_open(rspd_log_t *l, const char *path, char *why, int n)
{
    memset(l, 0, sizeof *l);
    l->write_fn = write;
    l->fd = open(path, O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
    if (l->fd < 0) {
        snprintf(why, (size_t)n, "cannot open the request log %s for appending: %s", path, strerror(errno));
        return RSP_EIO;
    }
    return RSP_OK;
}

void rspd_log_close(rspd_log_t *l)
{
    if (l->fd >= 0)
        (void)close(l->fd);
    l->fd = -1;
}

/* One write(2) of p[0..n): 0 when all of it is in the file. A short write
 * is undone (the file is cut back to where it ended before), or, failing
 * that, the next record starts on a fresh line. */
static int put(rspd_log_t *l, const char *p, size_t n)
{
    ssize_t w = -1;
    errno = 0;
    for (int i = 0; i <= RSPD_LOG_EINTR_RETRIES; i++) {
        w = l->write_fn(l->fd, p, n);
        if (w >= 0 || errno != EINTR)
            break;
    }
    if (w == (ssize_t)n)
        return 0;
    l->write_errors++;
    /* a short write sets no errno: on a regular file it means no space */
    l->last_errno = w < 0 ? errno : ENOSPC;
    if (w > 0) {
        l->short_writes++;
        const off_t end = lseek(l->fd, 0, SEEK_CUR);
        if (end < (off_t)w || ftruncate(l->fd, end - (off_t)w) != 0)
            l->broken_line = 1;
    }
    return -1;
}

/* The index just past the last top-level field of fields[0..len) that ends
 * at or before max (0 if none): fields are separated by commas outside
 * strings, objects and arrays. */
static size_t field_cut(const char *fields, size_t len, size_t max)
{
    size_t cut = 0;
    int depth = 0, in_str = 0, esc = 0;
    for (size_t i = 0; i < len && i <= max; i++) {
        const char c = fields[i];
        if (in_str) {
            if (esc)
                esc = 0;
            else if (c == '\\')
                esc = 1;
            else if (c == '"')
                in_str = 0;
        } else if (c == '"') {
            in_str = 1;
        } else if (c == '{' || c == '[') {
            depth++;
        } else if (c == '}' || c == ']') {
            depth--;
        } else if (c == ',' && depth == 0) {
            cut = i;
        }
    }
    return cut;
}

/* Formats the record into l->buf (a leading "\n" after a fragment left in
 * the file); its length. */
static size_t format(rspd_log_t *l, int64_t wall_us, const char *fields)
{
    const size_t cap = sizeof l->buf;
    int head = snprintf(l->buf, cap, "%s{\"wall_us\": %lld", l->broken_line ? "\n" : "", (long long)wall_us);
    size_t off = (size_t)head;
    const size_t len = fields ? strlen(fields) : 0;
    if (len == 0) {
        memcpy(l->buf + off, "}\n", 3);
        return off + 2;
    }
    /* ", " + fields + "}\n" + NUL */
    if (off + 2 + len + 3 <= cap) {
        memcpy(l->buf + off, ", ", 2);
        memcpy(l->buf + off + 2, fields, len);
        memcpy(l->buf + off + 2 + len, "}\n", 3);
        return off + 2 + len + 2;
    }
    l->truncated++;
    const size_t room = cap - off - 2 - sizeof TRUNCATED_TAIL; /* fields bytes that may stay */
    const size_t cut = field_cut(fields, len, room);
    if (cut > 0) {
        memcpy(l->buf + off, ", ", 2);
        memcpy(l->buf + off + 2, fields, cut);
        off += 2 + cut;
    }
    memcpy(l->buf + off, TRUNCATED_TAIL, sizeof TRUNCATED_TAIL);
    return off + sizeof TRUNCATED_TAIL - 1;
}

static void drop(rspd_log_t *l, int64_t wall_us)
{
    if (l->dropped_pending == 0)
        l->dropped_since_us = wall_us;
    l->dropped++;
    l->dropped_pending++;
}

int rspd_log_record(rspd_log_t *l, int64_t wall_us, const char *fields)
{
    if (l->fd < 0) {
        drop(l, wall_us);
        return RSP_EIO;
    }
    if (l->dropped_pending > 0) {
        /* the gap first, so the file says how much is missing before what follows */
        char note[300];
        const int e = l->last_errno;
        snprintf(note, sizeof note,
                 "\"event\": \"log_resumed\", \"dropped\": %lld, \"dropped_since_wall_us\": %lld, \"errno\": %d, "
                 "\"error\": \"%s\", \"write_errors\": %lld",
                 l->dropped_pending, (long long)l->dropped_since_us, e,
                 e == ENOSPC ? "no space left on device" : e == EIO ? "I/O error" : "write failed",
                 l->write_errors);
        const size_t n = format(l, wall_us, note);
        if (put(l, l->buf, n)) {
            drop(l, wall_us);
            return RSP_EIO;
        }
        l->broken_line = 0;
        l->records++;
        l->dropped_pending = 0;
    }
    const size_t n = format(l, wall_us, fields);
    if (put(l, l->buf, n)) {
        drop(l, wall_us);
        return RSP_EIO;
    }
    l->broken_line = 0;
    l->records++;
    return RSP_OK;
}

/* Length of the well-formed UTF-8 sequence at s (RFC 3629: no overlongs,
 * no surrogates, at most U+10FFFF), 0 if there is none. */
static int utf8_len(const unsigned char *s)
{
    const unsigned c = s[0];
    int n;
    unsigned lo = 0x80, hi = 0xBF;
    if (c >= 0xC2 && c <= 0xDF)
        n = 2;
    else if (c >= 0xE0 && c <= 0xEF) {
        n = 3;
        if (c == 0xE0)
            lo = 0xA0;
        if (c == 0xED)
            hi = 0x9F;
    } else if (c >= 0xF0 && c <= 0xF4) {
        n = 4;
        if (c == 0xF0)
            lo = 0x90;
        if (c == 0xF4)
            hi = 0x8F;
    } else
        return 0;
    if (s[1] < lo || s[1] > hi)
        return 0;
    for (int i = 2; i < n; i++)
        if (s[i] < 0x80 || s[i] > 0xBF)
            return 0;
    return n;
}

int rspd_log_quote(const char *s, char *buf, size_t n)
{
    if (!buf || n < 3)
        return -1;
    const unsigned char *p = (const unsigned char *)(s ? s : "");
    size_t o = 0;
    buf[o++] = '"';
    int cut = 0;
    while (*p) {
        char tmp[8];
        size_t k;
        int adv = 1;
        const unsigned c = *p;
        if (c == '"' || c == '\\') {
            tmp[0] = '\\';
            tmp[1] = (char)c;
            k = 2;
        } else if (c == '\n' || c == '\t' || c == '\r') {
            tmp[0] = '\\';
            tmp[1] = c == '\n' ? 'n' : c == '\t' ? 't' : 'r';
            k = 2;
        } else if (c < 0x20 || c == 0x7F) {
            k = (size_t)snprintf(tmp, sizeof tmp, "\\u%04x", c);
        } else if (c < 0x80) {
            tmp[0] = (char)c;
            k = 1;
        } else if ((adv = utf8_len(p)) > 0) {
            memcpy(tmp, p, (size_t)adv);
            k = (size_t)adv;
        } else {
            adv = 1;
            memcpy(tmp, "\\ufffd", 6);
            k = 6;
        }
        if (o + k + 2 > n) { /* the closing quote and the NUL */
            cut = 1;
            break;
        }
        memcpy(buf + o, tmp, k);
        o += k;
        p += adv;
    }
    buf[o++] = '"';
    buf[o] = '\0';
    return cut;
}
