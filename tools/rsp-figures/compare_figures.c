#include "commands.h"
int figures_compare(int argc, char **argv) { (void)argc; (void)argv; return 1; }
