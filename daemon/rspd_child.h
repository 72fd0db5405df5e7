/* rspd's child processes (rspd-plan, rspd-render): each is installed next
 * to rspd, and found there in the build tree and after install alike. */
#ifndef RSPD_CHILD_H
#define RSPD_CHILD_H

#include <stddef.h>

/* The path of executable name in the directory of this process's own
 * executable into buf (n bytes). 0, or -1 when it cannot be told or does
 * not fit. */
int rspd_child_path(const char *name, char *buf, size_t n);

#endif
