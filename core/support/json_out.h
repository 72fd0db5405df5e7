/* Tiny streaming JSON writer for the rsp tools' machine-readable output.
 * Commas and ": " are inserted automatically; numbers use %.17g so a double
 * reads back bit-identically. JSON has no NaN or infinity: such a number is
 * written as null and counted in w->nonfinite, so a tool can fail rather than
 * emit a silently wrong value.
 *
 *   json_t w; json_init(&w, stdout);
 *   json_begin_object(&w); json_key(&w, "x"); json_number(&w, 1.5);
 *   json_end_object(&w); json_newline(&w);          -> {"x": 1.5}
 */
#ifndef RSP_JSON_OUT_H
#define RSP_JSON_OUT_H

#include <stdio.h>

#define JSON_MAX_DEPTH 32

typedef struct json {
    FILE *f;
    int depth;
    int count[JSON_MAX_DEPTH]; /* values written so far at each level */
    int after_key;             /* a key was written; its value comes next */
    int nonfinite;             /* numbers written as null because NaN/inf */
    int error;                 /* misuse (depth overflow, unbalanced end) */
} json_t;

void json_init(json_t *w, FILE *f);
/* s as a JSON string, quoted and escaped (control characters, quotes,
 * backslashes), to f; or into buf (n bytes, NUL-terminated): 0, or -1 and
 * "" when it does not fit. For JSON built outside a json_t. */
void json_write_string(FILE *f, const char *s);
int json_quote(const char *s, char *buf, size_t n);
void json_begin_object(json_t *w);
void json_end_object(json_t *w);
void json_begin_array(json_t *w);
void json_end_array(json_t *w);
void json_key(json_t *w, const char *key); /* inside an object, before its value */
void json_number(json_t *w, double v);
void json_int(json_t *w, long long v);
void json_bool(json_t *w, int v);
void json_null(json_t *w);
void json_string(json_t *w, const char *s); /* escaped; NULL writes null */
void json_number_array(json_t *w, const double *v, int n);
/* key + value in one call (inside an object) */
void json_field_number(json_t *w, const char *key, double v);
void json_field_int(json_t *w, const char *key, long long v);
void json_field_bool(json_t *w, const char *key, int v);
void json_field_string(json_t *w, const char *key, const char *s);
/* The number when have is set and it is finite, else null: a quantity that
 * was never measured (JSON has no NaN). */
void json_field_number_or_null(json_t *w, const char *key, int have, double v);
/* A limit: the number, or the string "inf" for an absent limit (JSON has no
 * infinity). */
void json_field_limit(json_t *w, const char *key, double v);
void json_newline(json_t *w);
/* 0 if everything was written well-formed, finite and without I/O error
 * (checks ferror; does not close). */
int json_status(const json_t *w);

#endif
