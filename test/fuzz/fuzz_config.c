/* libFuzzer target for rspd's options (rspd_config_parse): each input is
 * tried twice, as the contents of a config file (rspd --config FILE, the
 * file an in-memory memfd reached through /proc/self/fd) and as the
 * command line (the input split at NUL bytes into arguments).
 *
 * Invariants: the parser returns 0, 1 (--help) or -1; whenever it returns
 * 0, every option is within its documented range (rspd_config.h, rspd
 * --help) and every string is non-empty and NUL-terminated within its
 * field. A command line naming --config is skipped: it would make the
 * parser read whatever file the fuzzer names (/dev/stdin blocks).
 * The parser's messages go to /dev/null while it runs. */
#define _GNU_SOURCE
#include "fuzz_util.h"
#include "rspd_config.h"
#include "rspd_request.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#define MAX_ARGS 64

int LLVMFuzzerInitialize(int *argc, char ***argv);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static int g_memfd = -1, g_null = -1, g_err = -1, g_out = -1;
static char g_path[64];

static void write_seeds(const char *dir)
{
    /* with their sizes: the command lines hold NUL bytes */
#define SEED(text) {text, sizeof text - 1}
    static const struct {
        const char *text;
        size_t n;
    } seeds[] = {
        SEED("# rspd.conf: every option once\n"
             "lcm-url = memq://\ntables = /usr/share/rsp/tables\nlog-dir = /var/log/rspd\nrate = 500\n"
             "watchdog-ms = 500\npolish-budget = 2\nsnapshot-size = 640x480\nstatus-hz = 2\n"
             "max-joint-speed = 1\nmax-joint-accel = 10\n"),
        SEED("  rate=2000   # the upper bound\n\twatchdog-ms\t=\t20\r\nsnapshot-size = 4096x64\namax = 0.5\n"),
        SEED("rate = 9.99\n"),
        SEED("snapshot-size = 63x480\n"),
        SEED("watchdog-ms = 1e3\n"),
        SEED("config = other.conf\n"),
        SEED("no equals sign\n"),
        SEED("max-joint-speed = nan\n"),
        SEED("status-hz = 0x10\n"),
        SEED("lcm-url =\n"),
        /* command lines: arguments separated by NUL */
        SEED("--rate\0" "1000\0" "--max-joint-speed\0" "0.05\0" "--snapshot-size\0" "64x4096"),
        SEED("--help"),
        SEED("--amax\0" "inf"),
    };
#undef SEED
    char name[64];
    for (size_t i = 0; i < sizeof seeds / sizeof seeds[0]; i++) {
        snprintf(name, sizeof name, "seed-%02zu", i);
        fuzz_write_seed(dir, name, seeds[i].text, seeds[i].n);
    }
}

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    const char *dir = fuzz_seed_dir();
    if (dir) {
        write_seeds(dir);
        exit(0);
    }
    g_memfd = memfd_create("rspd.conf", MFD_CLOEXEC);
    g_null = open("/dev/null", O_WRONLY | O_CLOEXEC);
    g_err = dup(2);
    g_out = dup(1);
    if (g_memfd < 0 || g_null < 0 || g_err < 0 || g_out < 0) {
        perror("fuzz_config: setup");
        exit(1);
    }
    snprintf(g_path, sizeof g_path, "/proc/self/fd/%d", g_memfd);
    return 0;
}

static int nul_terminated(const char *s, size_t cap) { return memchr(s, 0, cap) != NULL; }

static int parse_quietly(rspd_config_t *c, int argc, char **argv)
{
    fflush(stdout);
    fflush(stderr);
    dup2(g_null, 1);
    dup2(g_null, 2);
    const int rc = rspd_config_parse(c, argc, argv);
    fflush(stdout);
    fflush(stderr);
    dup2(g_out, 1);
    dup2(g_err, 2);
    return rc;
}

static void check(int rc, const rspd_config_t *c)
{
    FUZZ_ASSERT(rc == 0 || rc == 1 || rc == -1);
    if (rc != 0)
        return;
    FUZZ_ASSERT(nul_terminated(c->lcm_url, sizeof c->lcm_url));
    FUZZ_ASSERT(nul_terminated(c->tables, sizeof c->tables) && c->tables[0]);
    FUZZ_ASSERT(nul_terminated(c->log_dir, sizeof c->log_dir) && c->log_dir[0]);
    FUZZ_ASSERT(c->rate >= 10.0 && c->rate <= 2000.0);
    FUZZ_ASSERT(c->watchdog_ms >= 20 && c->watchdog_ms <= 60000);
    FUZZ_ASSERT(c->polish_budget >= 0.05 && c->polish_budget <= 60.0);
    FUZZ_ASSERT(c->snapshot_width >= 64 && c->snapshot_width <= 4096);
    FUZZ_ASSERT(c->snapshot_height >= 64 && c->snapshot_height <= 4096);
    FUZZ_ASSERT(c->status_hz >= 0.1 && c->status_hz <= 50.0);
    FUZZ_ASSERT(c->amax >= RSPD_AMAX_MIN && c->amax <= RSPD_AMAX_MAX);
    FUZZ_ASSERT(c->vmax >= RSPD_VMAX_MIN && c->vmax <= RSPD_VMAX_MAX);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static rspd_config_t c;
    /* as a config file */
    if (ftruncate(g_memfd, 0) != 0 || pwrite(g_memfd, data, size, 0) != (ssize_t)size)
        abort();
    char *fargv[] = {"rspd", "--config", g_path, NULL};
    check(parse_quietly(&c, 3, fargv), &c);
    /* as a command line */
    char *copy = malloc(size + 1);
    if (!copy)
        return 0;
    memcpy(copy, data, size);
    copy[size] = 0;
    char *argv[MAX_ARGS + 2] = {"rspd"};
    int argc = 1;
    for (size_t i = 0; i <= size && argc <= MAX_ARGS;) {
        argv[argc++] = copy + i;
        i += strlen(copy + i) + 1;
    }
    argv[argc] = NULL;
    int has_config = 0;
    for (int i = 1; i < argc; i++)
        has_config |= !strncmp(argv[i], "--config", 8) || !strncmp(argv[i], "-config", 7);
    if (!has_config)
        check(parse_quietly(&c, argc, argv), &c);
    free(copy);
    return 0;
}
