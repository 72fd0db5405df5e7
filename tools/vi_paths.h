/* Where the VI tables of a family and step height live: the naming rule of
 * `make tables` (tables/default/vi_family3_h060.value.rspt, H in mm). */
#ifndef RSP_VI_PATHS_H
#define RSP_VI_PATHS_H

#include <stddef.h>

/* PREFIX = DIR/vi_familyF_hHHH (HHH = step height in mm, 3 digits).
 * Returns 0, or -1 if it does not fit or H is not a whole number of mm. */
int cli_vi_prefix(char *out, size_t n, const char *dir, int family, double step_height);

#endif
