/* Locking, prefaulting and thread stacks (rspd_memory.h). */
#include "rspd_memory.h"

#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

#ifndef MCL_ONFAULT
#define MCL_ONFAULT 4 /* Linux >= 4.4 */
#endif

int rspd_thread_create(pthread_t *th, size_t stack_bytes, void *(*fn)(void *), void *arg)
{
    pthread_attr_t at;
    int rc = pthread_attr_init(&at);
    if (rc)
        return rc;
    rc = pthread_attr_setstacksize(&at, stack_bytes);
    if (!rc)
        rc = pthread_create(th, &at, fn, arg);
    pthread_attr_destroy(&at);
    return rc;
}

void rspd_prefault(void *p, size_t n)
{
    volatile unsigned char *c = p;
    const size_t page = (size_t)sysconf(_SC_PAGESIZE);
    for (size_t i = 0; i < n; i += page)
        c[i] = c[i];
    if (n)
        c[n - 1] = c[n - 1];
}

__attribute__((noinline)) void rspd_prefault_stack(size_t bytes)
{
    /* a VLA below this frame, written page by page */
    unsigned char buf[bytes];
    volatile unsigned char *v = buf;
    const size_t page = (size_t)sysconf(_SC_PAGESIZE);
    for (size_t i = 0; i < bytes; i += page)
        v[i] = 0;
    v[bytes - 1] = 0;
}

int rspd_lock_memory(void)
{
    if (mlockall(MCL_CURRENT))
        return -1;
    return mlockall(MCL_FUTURE | MCL_ONFAULT);
}
