/* SHA-256 against the FIPS 180-4 / NIST example vectors, plus incremental
 * hashing across every block-boundary split (the buffering logic is where
 * implementations usually go wrong). */
#include <stdint.h>
#include <string.h>

#include "rsp/rsp_sha256.h"
#include "rsp_test.h"

static int digest_is(const uint8_t d[32], const char *hex)
{
    char got[65];
    rsp_hex(d, 32, got);
    if (strcmp(got, hex) != 0) {
        fprintf(stderr, "  got      %s\n  expected %s\n", got, hex);
        return 0;
    }
    return 1;
}

int main(void)
{
    uint8_t d[32];

    rsp_sha256("", 0, d);
    CHECK(digest_is(d, "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855"));
    rsp_sha256(NULL, 0, d); /* empty input may be NULL */
    CHECK(digest_is(d, "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855"));

    rsp_sha256("abc", 3, d);
    CHECK(digest_is(d, "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"));

    const char *m448 = "abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq";
    rsp_sha256(m448, strlen(m448), d);
    CHECK(digest_is(d, "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1"));

    const char *m896 = "abcdefghbcdefghicdefghijdefghijkefghijklfghijklmghijklmnhijklmno"
                       "ijklmnopjklmnopqklmnopqrlmnopqrsmnopqrstnopqrstu";
    rsp_sha256(m896, strlen(m896), d);
    CHECK(digest_is(d, "cf5b16a778af8380036ce59e7b0492370b249b11e8f07a51afac45037afee9d1"));

    /* One million 'a': one-shot, and streamed in odd-sized pieces. */
    static char million[1000000];
    memset(million, 'a', sizeof million);
    rsp_sha256(million, sizeof million, d);
    CHECK(digest_is(d, "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0"));
    rsp_sha256_t ctx;
    rsp_sha256_init(&ctx);
    for (size_t off = 0, piece = 1; off < sizeof million; off += piece, piece = piece * 3 % 997 + 1) {
        size_t n = sizeof million - off < piece ? sizeof million - off : piece;
        rsp_sha256_update(&ctx, million + off, n);
    }
    rsp_sha256_final(&ctx, d);
    CHECK(digest_is(d, "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0"));

    /* Lengths around the 55/56/64-byte padding edges, split at every point,
     * must match the one-shot digest. */
    uint8_t buf[200];
    for (size_t i = 0; i < sizeof buf; i++)
        buf[i] = (uint8_t)(i * 37 + 11);
    int split_ok = 1;
    for (size_t len = 0; len <= 130; len++) {
        uint8_t ref[32];
        rsp_sha256(buf, len, ref);
        for (size_t cut = 0; cut <= len; cut++) {
            rsp_sha256_init(&ctx);
            rsp_sha256_update(&ctx, buf, cut);
            rsp_sha256_update(&ctx, buf + cut, len - cut);
            rsp_sha256_final(&ctx, d);
            if (memcmp(d, ref, 32) != 0)
                split_ok = 0;
        }
    }
    CHECK(split_ok);

    /* rsp_hex: lower case, NUL-terminated, n = 0 gives "". */
    const uint8_t bytes[] = {0x00, 0x0f, 0xa5, 0xff};
    char hex[9];
    memset(hex, 'X', sizeof hex);
    rsp_hex(bytes, 4, hex);
    CHECK(strcmp(hex, "000fa5ff") == 0);
    rsp_hex(bytes, 0, hex);
    CHECK(hex[0] == '\0');

    return rsp_test_finish("test_sha256");
}
