/* A kernel filter on rspd's LCM receive socket that bounds what liblcm's
 * udpm fragment reassembly can cost. liblcm (1.3/1.4, lcm_udpm.c) allocates
 * a reassembly buffer of the size a message's first fragment claims (up to
 * LCM_MAX_MESSAGE_SIZE, 256 MB) on any subscribed channel, fills it with the
 * fragments that arrive and keeps it until the message completes or another
 * fragmented message evicts it (its store evicts only above 16 MB in total,
 * and only when a new buffer is added). rspd cannot change that from its
 * handlers (they see complete messages only), so it attaches a classic BPF
 * socket filter (SO_ATTACH_FILTER) to the udpm socket bound to the URL's
 * port: any fragment ("LC03" header) of a message claiming more than
 * RSPD_LCM_MAX_MESSAGE bytes is dropped by the kernel before liblcm reads
 * it; short messages ("LC02") and other traffic pass untouched. */
#ifndef RSPD_LCM_FILTER_H
#define RSPD_LCM_FILTER_H

#include <stddef.h>

/* The largest message rspd accepts on any channel it subscribes to, bytes:
 * gait_request_t and robot_state_t encode to under 400 bytes; 16 KB leaves
 * room for those types to grow without letting a claimed size cost more. */
#define RSPD_LCM_MAX_MESSAGE 16384

/* Filter every udpm receive socket of this process bound to the port of
 * lcm_url (call after subscribing: liblcm opens the socket then). Returns
 * the number of sockets filtered (0 for a provider other than udpm), or -1
 * with why when a socket could not be filtered. */
int rspd_lcm_filter_fragments(const char *lcm_url, char *why, size_t n);

#endif
