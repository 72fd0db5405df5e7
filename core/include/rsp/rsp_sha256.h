/* SHA-256 (FIPS 180-4), used for the model hash and table checksums. */
#ifndef RSP_SHA256_H
#define RSP_SHA256_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct rsp_sha256 {
    uint32_t h[8];
    uint64_t length; /* bytes hashed so far */
    uint8_t block[64];
    size_t used;     /* bytes pending in block */
} rsp_sha256_t;

void rsp_sha256_init(rsp_sha256_t *ctx);
void rsp_sha256_update(rsp_sha256_t *ctx, const void *data, size_t len);
void rsp_sha256_final(rsp_sha256_t *ctx, uint8_t digest[32]);
/* One-shot digest of a buffer. */
void rsp_sha256(const void *data, size_t len, uint8_t digest[32]);
/* Lower-case hex of n bytes into out (2n+1 bytes, NUL-terminated). */
void rsp_hex(const uint8_t *bytes, size_t n, char *out);

#ifdef __cplusplus
}
#endif
#endif
