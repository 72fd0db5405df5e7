/* Streaming JSON writer (see json_out.h). */
#include "json_out.h"

#include <math.h>

void json_init(json_t *w, FILE *f)
{
    w->f = f;
    w->depth = 0;
    w->count[0] = 0;
    w->after_key = 0;
    w->nonfinite = 0;
    w->error = 0;
}

/* Separator before a value (or key) at the current level. */
static void before_value(json_t *w)
{
    if (w->after_key) {
        w->after_key = 0;
        return;
    }
    if (w->count[w->depth]++ > 0)
        fputs(", ", w->f);
}

static void begin(json_t *w, char c)
{
    before_value(w);
    fputc(c, w->f);
    if (w->depth + 1 >= JSON_MAX_DEPTH) {
        w->error = 1;
        return;
    }
    w->count[++w->depth] = 0;
}

static void end(json_t *w, char c)
{
    fputc(c, w->f);
    if (w->depth == 0 || w->after_key)
        w->error = 1;
    else
        w->depth--;
    w->after_key = 0;
}

void json_begin_object(json_t *w) { begin(w, '{'); }
void json_end_object(json_t *w) { end(w, '}'); }
void json_begin_array(json_t *w) { begin(w, '['); }
void json_end_array(json_t *w) { end(w, ']'); }

void json_write_string(FILE *f, const char *s)
{
    fputc('"', f);
    for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
        switch (*p) {
        case '"': fputs("\\\"", f); break;
        case '\\': fputs("\\\\", f); break;
        case '\n': fputs("\\n", f); break;
        case '\r': fputs("\\r", f); break;
        case '\t': fputs("\\t", f); break;
        case '\b': fputs("\\b", f); break;
        case '\f': fputs("\\f", f); break;
        default:
            if (*p < 0x20 || *p == 0x7f)
                fprintf(f, "\\u%04x", *p);
            else
                fputc(*p, f); /* UTF-8 bytes pass through */
        }
    }
    fputc('"', f);
}

void json_key(json_t *w, const char *key)
{
    before_value(w);
    json_write_string(w->f, key ? key : "");
    fputs(": ", w->f);
    w->after_key = 1;
}

void json_number(json_t *w, double v)
{
    before_value(w);
    if (!isfinite(v)) {
        w->nonfinite++;
        fputs("null", w->f);
        return;
    }
    fprintf(w->f, "%.17g", v);
}

void json_int(json_t *w, long long v)
{
    before_value(w);
    fprintf(w->f, "%lld", v);
}

void json_bool(json_t *w, int v)
{
    before_value(w);
    fputs(v ? "true" : "false", w->f);
}

void json_null(json_t *w)
{
    before_value(w);
    fputs("null", w->f);
}

void json_string(json_t *w, const char *s)
{
    before_value(w);
    if (!s)
        fputs("null", w->f);
    else
        json_write_string(w->f, s);
}

void json_number_array(json_t *w, const double *v, int n)
{
    json_begin_array(w);
    for (int i = 0; i < n; i++)
        json_number(w, v[i]);
    json_end_array(w);
}

void json_newline(json_t *w) { fputc('\n', w->f); }

int json_status(const json_t *w)
{
    return (w->error || w->nonfinite || w->depth != 0 || ferror(w->f)) ? -1 : 0;
}

void json_field_number(json_t *w, const char *key, double v)
{
    json_key(w, key);
    json_number(w, v);
}

void json_field_number_or_null(json_t *w, const char *key, int have, double v)
{
    json_key(w, key);
    if (have && isfinite(v))
        json_number(w, v);
    else
        json_null(w);
}

void json_field_int(json_t *w, const char *key, long long v)
{
    json_key(w, key);
    json_int(w, v);
}

void json_field_bool(json_t *w, const char *key, int v)
{
    json_key(w, key);
    json_bool(w, v);
}

void json_field_string(json_t *w, const char *key, const char *s)
{
    json_key(w, key);
    json_string(w, s);
}

void json_field_limit(json_t *w, const char *key, double v)
{
    if (isinf(v) && v > 0.0)
        json_field_string(w, key, "inf");
    else
        json_field_number(w, key, v);
}

int json_quote(const char *s, char *buf, size_t n)
{
    if (!buf || n < 3)
        return -1;
    FILE *f = fmemopen(buf, n, "w");
    if (!f) {
        snprintf(buf, n, "\"\"");
        return -1;
    }
    json_write_string(f, s ? s : "");
    const int bad = ferror(f) || ftell(f) >= (long)n;
    fclose(f);
    if (bad) {
        snprintf(buf, n, "\"\""); /* never a cut-off string */
        return -1;
    }
    return 0;
}
