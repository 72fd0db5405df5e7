/* VI table file names (vi_paths.h). */
#include "vi_paths.h"

#include <math.h>
#include <stdio.h>

int cli_vi_prefix(char *out, size_t n, const char *dir, int family, double H)
{
    const double mm = H * 1000.0;
    if (!(fabs(mm - round(mm)) < 1e-6) || !(mm >= 1.0 && mm <= 999.0))
        return -1;
    const int k = snprintf(out, n, "%s/vi_family%d_h%03d", dir, family, (int)round(mm));
    return (k < 0 || (size_t)k >= n) ? -1 : 0;
}
