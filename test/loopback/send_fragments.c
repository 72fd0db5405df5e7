/* Test helper for the loopback tests: crafts LCM fragments (the udpm
 * provider's "LC03" long-message header: magic, sequence number, message
 * size, fragment offset, fragment number, fragment count; all big-endian)
 * claiming one huge message on a channel, and sends them as raw UDP to the
 * LCM multicast group, paced, without ever completing the message: the
 * receiver's reassembly buffer is allocated at the claimed size and filled
 * with what arrives.
 *   rsp_test_send_fragments [--group ADDR] [--port N] [--channel NAME]
 *                           [--claim BYTES] [--fragments N] [--bytes N] [--gap-us US]
 * Defaults: 239.255.76.67:7667, RSP_GAIT_REQUEST, 200 MB claimed, 2000
 * fragments of 60,000 bytes, 500 us apart. It refuses to run in a network
 * namespace with any interface besides lo (the loopback tests' private
 * namespace), so crafted traffic never reaches a real network. */
#include <arpa/inet.h>
#include <net/if.h>
#include <netinet/in.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#define LC03_MAGIC 0x4c433033u
#define HEADER_BYTES 20
#define MAX_DATAGRAM 65507

/* The interfaces of this process's network namespace (not sysfs's). */
static int only_loopback(void)
{
    struct if_nameindex *ifs = if_nameindex();
    if (!ifs)
        return 0;
    int ok = 1;
    for (struct if_nameindex *i = ifs; i->if_index; i++)
        if (strcmp(i->if_name, "lo"))
            ok = 0;
    if_freenameindex(ifs);
    return ok;
}

static void put32(unsigned char *p, uint32_t v)
{
    v = htonl(v);
    memcpy(p, &v, 4);
}

static void put16(unsigned char *p, uint16_t v)
{
    v = htons(v);
    memcpy(p, &v, 2);
}

int main(int argc, char **argv)
{
    const char *group = "239.255.76.67", *channel = "RSP_GAIT_REQUEST";
    long port = 7667, fragments = 2000, bytes = 60000, gap_us = 500;
    double claim = 200e6;
    for (int i = 1; i + 1 < argc; i += 2) {
        const char *k = argv[i], *v = argv[i + 1];
        if (!strcmp(k, "--group"))
            group = v;
        else if (!strcmp(k, "--port"))
            port = strtol(v, NULL, 10);
        else if (!strcmp(k, "--channel"))
            channel = v;
        else if (!strcmp(k, "--claim"))
            claim = strtod(v, NULL);
        else if (!strcmp(k, "--fragments"))
            fragments = strtol(v, NULL, 10);
        else if (!strcmp(k, "--bytes"))
            bytes = strtol(v, NULL, 10);
        else if (!strcmp(k, "--gap-us"))
            gap_us = strtol(v, NULL, 10);
        else {
            fprintf(stderr, "send_fragments: unknown option %s\n", k);
            return 2;
        }
    }
    if (argc % 2 == 0 || port < 1 || port > 65535 || fragments < 2 || fragments > 65535 || bytes < 64 ||
        bytes > MAX_DATAGRAM - HEADER_BYTES - 64 || !(claim >= (double)fragments * bytes) || claim > 4e9 ||
        strlen(channel) > 63 || gap_us < 0) {
        fprintf(stderr, "send_fragments: bad arguments (see the source's header)\n");
        return 2;
    }
    if (!only_loopback()) {
        fprintf(stderr, "send_fragments: refusing: this network namespace has interfaces besides lo\n");
        return 1;
    }
    const int fd = socket(AF_INET, SOCK_DGRAM, 0);
    unsigned char ttl = 0, loop = 1;
    if (fd < 0 || setsockopt(fd, IPPROTO_IP, IP_MULTICAST_TTL, &ttl, sizeof ttl) ||
        setsockopt(fd, IPPROTO_IP, IP_MULTICAST_LOOP, &loop, sizeof loop)) {
        perror("send_fragments: socket");
        return 1;
    }
    struct sockaddr_in to;
    memset(&to, 0, sizeof to);
    to.sin_family = AF_INET;
    to.sin_port = htons((uint16_t)port);
    if (inet_pton(AF_INET, group, &to.sin_addr) != 1) {
        fprintf(stderr, "send_fragments: bad group %s\n", group);
        return 2;
    }
    static unsigned char pkt[MAX_DATAGRAM];
    const uint32_t seqno = (uint32_t)getpid();
    long sent = 0;
    for (long f = 0; f < fragments; f++) {
        put32(pkt, LC03_MAGIC);
        put32(pkt + 4, seqno);
        put32(pkt + 8, (uint32_t)claim);
        put32(pkt + 12, (uint32_t)(f * bytes));
        put16(pkt + 16, (uint16_t)f);
        put16(pkt + 18, (uint16_t)fragments);
        size_t n = HEADER_BYTES;
        if (f == 0) { /* the first fragment names the channel */
            memcpy(pkt + n, channel, strlen(channel) + 1);
            n += strlen(channel) + 1;
        }
        memset(pkt + n, (int)(f & 0xff) | 1, (size_t)bytes);
        n += (size_t)bytes;
        if (sendto(fd, pkt, n, 0, (struct sockaddr *)&to, sizeof to) == (ssize_t)n)
            sent++;
        if (gap_us) {
            struct timespec ts = {gap_us / 1000000, (gap_us % 1000000) * 1000};
            nanosleep(&ts, NULL);
        }
    }
    close(fd);
    printf("sent %ld of %ld fragments (%ld bytes each) claiming %.0f bytes on %s\n", sent, fragments, bytes, claim,
           channel);
    return sent == fragments ? 0 : 1;
}
