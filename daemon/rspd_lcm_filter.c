/* The fragment filter on rspd's LCM socket (rspd_lcm_filter.h). Follows the
 * LCM UDP multicast wire format (lcm-proj, "UDP Multicast Protocol"):
 * big-endian "LC03" magic, sequence number, message size, fragment offset,
 * fragment number and count. */
#include "rspd_lcm_filter.h"

#include <arpa/inet.h>
#include <dirent.h>
#include <errno.h>
#include <linux/filter.h>
#include <netinet/in.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/stat.h>

#define LCM_DEFAULT_PORT 7667
#define LC03_MAGIC 0x4c433033u
/* A UDP socket's filter sees the datagram from its UDP header (8 bytes):
 * the LCM header follows it. */
#define UDP_HEADER 8

/* The udpm port of the URL, 0 for another provider. */
static int udpm_port(const char *url)
{
    if (!url || !url[0])
        return LCM_DEFAULT_PORT; /* liblcm's default URL is udpm */
    if (strncmp(url, "udpm://", 7))
        return 0;
    const char *host = url + 7, *q = strchr(host, '?');
    const char *colon = strchr(host, ':');
    if (!colon || (q && colon > q))
        return LCM_DEFAULT_PORT;
    char *end;
    const long p = strtol(colon + 1, &end, 10);
    return p > 0 && p < 65536 ? (int)p : LCM_DEFAULT_PORT;
}

int rspd_lcm_filter_fragments(const char *lcm_url, char *why, size_t n)
{
    const int port = udpm_port(lcm_url);
    if (!port)
        return 0;
    struct sock_filter code[] = {
        BPF_STMT(BPF_LD | BPF_W | BPF_ABS, UDP_HEADER),            /* magic */
        BPF_JUMP(BPF_JMP | BPF_JEQ | BPF_K, LC03_MAGIC, 0, 3),      /* not a fragment: pass */
        BPF_STMT(BPF_LD | BPF_W | BPF_ABS, UDP_HEADER + 8),        /* claimed message size */
        BPF_JUMP(BPF_JMP | BPF_JGT | BPF_K, RSPD_LCM_MAX_MESSAGE, 0, 1),
        BPF_STMT(BPF_RET | BPF_K, 0),                               /* drop */
        BPF_STMT(BPF_RET | BPF_K, 0xffffffffu),                     /* pass whole */
    };
    const struct sock_fprog prog = {.len = sizeof code / sizeof code[0], .filter = code};
    DIR *d = opendir("/proc/self/fd");
    if (!d) {
        snprintf(why, n, "cannot list /proc/self/fd: %s", strerror(errno));
        return -1;
    }
    int filtered = 0, rc = 0;
    for (struct dirent *e; (e = readdir(d));) {
        char *end;
        const long fd = strtol(e->d_name, &end, 10);
        if (*end || end == e->d_name || fd == dirfd(d))
            continue;
        struct stat st;
        int type = 0;
        socklen_t tl = sizeof type;
        struct sockaddr_in a;
        socklen_t al = sizeof a;
        if (fstat((int)fd, &st) || !S_ISSOCK(st.st_mode) ||
            getsockopt((int)fd, SOL_SOCKET, SO_TYPE, &type, &tl) || type != SOCK_DGRAM ||
            getsockname((int)fd, (struct sockaddr *)&a, &al) || a.sin_family != AF_INET ||
            ntohs(a.sin_port) != port)
            continue;
        if (setsockopt((int)fd, SOL_SOCKET, SO_ATTACH_FILTER, &prog, sizeof prog)) {
            snprintf(why, n, "cannot filter the LCM socket (fd %ld): %s", fd, strerror(errno));
            rc = -1;
            break;
        }
        filtered++;
    }
    closedir(d);
    return rc ? rc : filtered;
}
