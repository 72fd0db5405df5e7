/* Crawl trajectory export for rsp-crawl (trajectory_csv.c): the shared
 * writer of ../trajectory_csv.h over `cycles` crawl cycles. */
#ifndef RSP_CRAWL_TRAJECTORY_CSV_H
#define RSP_CRAWL_TRAJECTORY_CSV_H

#include "rsp/rsp_crawl.h"

/* Write `cycles` cycles of the plan sampled every dt (and exactly at the
 * end, t = cycles x cycle time) to path. 0 or -1. */
int crawl_write_csv(const rsp_crawl_plan_t *plan, const char *path, double dt, int cycles);

#endif
