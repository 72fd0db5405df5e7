/* rspd's record writer: the JSON-lines file <log-dir>/requests.jsonl, whole
 * lines or nothing. Each record is formatted completely into a bounded
 * buffer and written with one write(2) on an O_APPEND descriptor (no stdio
 * buffer spans records), so a reader never sees half a record followed by
 * another. Follows the JSON Lines convention (jsonlines.org: one UTF-8 JSON
 * value per line) and write(2)'s O_APPEND atomicity for a single writer.
 *
 * Faults, and the rule for each:
 *  - a failed write (ENOSPC, EIO, ...) is counted in write_errors and the
 *    record in dropped; the next record that can be written is preceded by
 *    {"event": "log_resumed", "dropped": N, ...}, so a full disk leaves a
 *    gap that says how large it is once space returns;
 *  - a short write (the disk filled up mid-record) is a write error too; the
 *    partial record is cut off again with ftruncate(2), so the file stays
 *    whole lines; if even that fails, the next record starts with "\n" so
 *    the fragment is a line of its own and every other line still parses;
 *  - a record longer than RSPD_LOG_RECORD_MAX is cut at its last top-level
 *    field that fits and marked "truncated": true (counted in truncated).
 * Not thread-safe: the caller serialises (rspd_status.c holds its mutex). */
#ifndef RSPD_LOG_H
#define RSPD_LOG_H

#include <stddef.h>
#include <stdint.h>
#include <sys/types.h>

/* Bytes of one record, newline included: the start record (LCM URL, table
 * directory and RSPD_MAX_TABLE_FILES names with hashes, escaped) fits. */
#define RSPD_LOG_RECORD_MAX 32768
/* write(2) calls retried when a signal interrupts them before any byte. */
#define RSPD_LOG_EINTR_RETRIES 3

typedef ssize_t (*rspd_log_write_fn)(int fd, const void *buf, size_t n);

typedef struct rspd_log {
    int fd;                     /* -1: closed; records are then dropped silently */
    rspd_log_write_fn write_fn; /* write(2); a unit test substitutes faults */
    int broken_line;            /* a partial record stayed in the file: next record starts with "\n" */
    int last_errno;             /* of the last failed write */
    long long records;          /* records written (log_resumed ones included) */
    long long write_errors;     /* write(2) calls that failed or wrote short */
    long long short_writes;     /* of them, those that wrote part of a record */
    long long dropped;          /* records that are not in the file, since open */
    long long dropped_pending;  /* of them since the last record written */
    long long truncated;        /* records cut to fit RSPD_LOG_RECORD_MAX */
    int64_t dropped_since_us;   /* wall clock of the first of dropped_pending */
    char buf[RSPD_LOG_RECORD_MAX];
} rspd_log_t;

/* Opens path for appending (created 0644). 0, or RSP_EIO with why. */
int rspd_log_open(rspd_log_t *l, const char *path, char *why, int n);
void rspd_log_close(rspd_log_t *l);
/* Writes {"wall_us": wall_us, <fields>} and a newline; fields is the body of
 * a JSON object ("\"a\": 1, \"b\": [2]"), may be NULL or "". 0 if written,
 * RSP_EIO if dropped (counted). */
int rspd_log_record(rspd_log_t *l, int64_t wall_us, const char *fields);
/* s as a JSON string with its quotes into buf (n bytes, NUL-terminated),
 * escaped so the line is valid JSON and valid UTF-8 whatever s holds:
 * control characters, quotes and backslashes escaped, a byte that is not
 * part of a well-formed UTF-8 sequence written as \ufffd. A string that does
 * not fit is cut at a character boundary (never inside an escape) and the
 * return is 1; 0 when whole; -1 if n < 3. */
int rspd_log_quote(const char *s, char *buf, size_t n);

#endif
