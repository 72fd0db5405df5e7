/* The daemon's tables (rspd): every IK table ik_family{1..8}.rspt and every
 * crawl VI pair vi_family{F}_h{mm}.{value,policy}.rspt found in the table
 * directory, each fully validated (container checksums, the model hash,
 * layout, VI policy semantics; rsp_ik_table_open, rsp_vi_table_open). The
 * two-at-a-time gait needs the IK table of its family (6), the crawl a VI
 * pair of its family and step height, so start-up refuses a directory
 * without ik_family6.rspt or without any VI pair, and any file that fails
 * its checks, naming the file and the reason: nothing is half-loaded. The
 * two-at-a-time shape tables zmp_shapes_family{F}_h{mm}.rspt are optional
 * (without one, requests search their shape) and checked against the IK
 * table of their family (rsp_zmp_shape_table_open).
 *
 * Kept in memory (private copies, rsp_table_file.h): what the planners
 * read, i.e. the family-6 IK table, every VI pair and the family-6 shape
 * tables. The other IK tables (no gait of rspd uses them) and the shape
 * tables of other families are validated and hashed one at a time and
 * freed at once, so they cost start-up time but no memory. */
#ifndef RSPD_TABLES_H
#define RSPD_TABLES_H

#include "rsp/rsp_ik_table.h"
#include "rsp/rsp_vi_table.h"
#include "rsp/rsp_zmp_shape_table.h"

#define RSPD_MAX_VI 16
#define RSPD_MAX_SHAPES 8
#define RSPD_MAX_TABLE_FILES (8 + 2 * RSPD_MAX_VI + RSPD_MAX_SHAPES)

typedef struct rspd_tables {
    rsp_ik_table_t *ik[9];            /* ik[RSPD_TWO_AT_A_TIME_FAMILY] only (the one used); others NULL */
    int n_vi;
    rsp_vi_table_t *vi[RSPD_MAX_VI];
    int vi_family[RSPD_MAX_VI];
    double vi_step_height[RSPD_MAX_VI];
    int n_shapes;
    rsp_zmp_shape_table_t *shapes[RSPD_MAX_SHAPES];
    int shapes_family[RSPD_MAX_SHAPES];
    int has_ik[9];                    /* an IK table of the family was validated (kept or not) */
    int n_files;                      /* for the heartbeat */
    char names[RSPD_MAX_TABLE_FILES][64];
    char hashes[RSPD_MAX_TABLE_FILES][65]; /* payload SHA-256 of the copy validated, hex */
} rspd_tables_t;

/* Load dir; on failure everything loaded is closed and err names the file. */
int rspd_tables_load(const rsp_model_t *model, const char *dir, rspd_tables_t *t, rsp_err_t *err);
void rspd_tables_close(rspd_tables_t *t);
/* Free what the planners read, keeping what was validated (names, hashes,
 * families and step heights): rspd itself plans nothing (its planner is a
 * process of its own that loads its own copy, rspd_planproc.h) and
 * validates requests with rspd_tables_has_vi and has_ik only. */
void rspd_tables_drop_data(rspd_tables_t *t);
/* 1 if a VI pair for family and step height (within 0.5 mm) was loaded. */
int rspd_tables_has_vi(const rspd_tables_t *t, int family, double step_height);
/* The VI pair for family and step height (within 0.5 mm), or NULL. */
const rsp_vi_table_t *rspd_tables_vi(const rspd_tables_t *t, int family, double step_height);
/* The shape table for family and step height (within 0.5 mm), or NULL. */
const rsp_zmp_shape_table_t *rspd_tables_shapes(const rspd_tables_t *t, int family, double step_height);

#endif
