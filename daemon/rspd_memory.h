/* rspd's memory rule (docs/daemon.md "Memory"): at start-up everything
 * mapped then (code, static data, the model) is locked and faulted in
 * (mlockall MCL_CURRENT); from then on memory is locked as it is touched
 * (MCL_FUTURE | MCL_ONFAULT), so a buffer allocated but never used (a plan
 * slot's spare capacity, a reassembly buffer liblcm allocates for a claimed
 * message size) costs no memory, and whatever the setpoint thread touches
 * is touched before its loop runs (rspd_prefault): its stack, its own
 * buffers; plan samples are written by the planner before the loop reads
 * them. Threads get explicit stack sizes: measured high-water marks with a
 * margin of at least 4x (setpoint loop: within its 256 KB prefault;
 * snapshots: 16 KB). */
#ifndef RSPD_MEMORY_H
#define RSPD_MEMORY_H

#include <pthread.h>
#include <stddef.h>

/* Under a sanitizer its runtime takes part of every thread's stack (TSan's
 * static TLS sits at the stack's top, ASan adds redzones), so the stacks
 * grow by this much there. */
#if defined(__SANITIZE_THREAD__) || defined(__SANITIZE_ADDRESS__)
#define RSPD_STACK_SANITIZER (8u * 1024u * 1024u)
#else
#define RSPD_STACK_SANITIZER 0u
#endif
/* The setpoint loop: sampling, FK and the LCM encode; prefaulted whole at
 * its start (RSPD_STACK_RT_PREFAULT) so the loop never faults on it. */
#define RSPD_STACK_RT (512u * 1024u + RSPD_STACK_SANITIZER)
#define RSPD_STACK_RT_PREFAULT (256u * 1024u)
/* The planner: Ipopt with MUMPS (the crawl polish) and the ZMP search,
 * measured at 136 KB; kept at the usual 8 MB (in rspd-plan, which it would
 * end: rspd restarts it, but the request is lost), and untouched stack costs
 * nothing. */
#define RSPD_STACK_PLANNER (8u * 1024u * 1024u + RSPD_STACK_SANITIZER)
/* The snapshot thread: scene making (the job record lives in the heap). */
#define RSPD_STACK_SNAPSHOTS (512u * 1024u + RSPD_STACK_SANITIZER)

/* pthread_create with that stack size; 0 or an errno value. */
int rspd_thread_create(pthread_t *th, size_t stack_bytes, void *(*fn)(void *), void *arg);
/* Write-touch every page of [p, p + n) (contents kept), so each is faulted
 * in and, under the lock rule, locked. */
void rspd_prefault(void *p, size_t n);
/* Touch `bytes` of the calling thread's stack below the caller's frame. */
void rspd_prefault_stack(size_t bytes);
/* The rule above: 0 when the memory is locked, -1 (errno set) when the
 * system refuses (no CAP_IPC_LOCK and too low a memlock limit). */
int rspd_lock_memory(void);

#endif
