/* The branch kernel's two instances for one vector width and target,
 * included by ik_branch_eval.c with VD, VDA, VW, KERNEL_ATTR and any_lane
 * set: BRANCH_POINTS (no edge lanes) and BRANCH_EDGES (honours out->edge),
 * the function names. */
#define KERNEL BRANCH_POINTS
#define KERNEL_EDGES 0
#include "ik_branch_kernel.inc"
#undef KERNEL
#undef KERNEL_EDGES
#define KERNEL BRANCH_EDGES
#define KERNEL_EDGES 1
#include "ik_branch_kernel.inc"
#undef KERNEL
#undef KERNEL_EDGES
#undef BRANCH_POINTS
#undef BRANCH_EDGES
