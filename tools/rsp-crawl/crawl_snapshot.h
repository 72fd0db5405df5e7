/* rsp-crawl --snapshot (crawl_snapshot.c). */
#ifndef RSP_CRAWL_SNAPSHOT_H
#define RSP_CRAWL_SNAPSHOT_H

#include "rsp/rsp_crawl.h"

#include <stddef.h>

/* The plan's FR swing, at its sample nearest the first of P's boxes (mid-
 * swing without), drawn with the boxes into png. 0, or -1 with why. */
int crawl_snapshot(const rsp_model_t *m, const rsp_crawl_plan_t *plan, const rsp_crawl_params_t *P,
                   const char *png, const char *caption, char *why, size_t n);

#endif
