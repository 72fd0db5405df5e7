/* rspd's child executables (rspd_child.h). */
#include "rspd_child.h"

#include <stdio.h>
#include <string.h>
#include <unistd.h>

int rspd_child_path(const char *name, char *buf, size_t n)
{
    char exe[4096];
    const ssize_t k = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (k <= 0)
        return -1;
    exe[k] = 0;
    char *slash = strrchr(exe, '/');
    if (!slash)
        return -1;
    *slash = 0;
    const int w = snprintf(buf, n, "%s/%s", exe, name);
    return w >= 0 && (size_t)w < n ? 0 : -1;
}
