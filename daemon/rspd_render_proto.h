/* The records between rspd's snapshot thread and its renderer process
 * (rspd-render, rspd_render_main.c), over an AF_UNIX SOCK_SEQPACKET pair:
 * one record per message, fixed size, so a message is whole or absent and a
 * reader never parses a length it was sent. rspd computes the whole scene
 * (configuration, COM, ZMP, foot path) from the plan slot and sends it; the
 * renderer only draws and writes the PNG, and answers each job with its seq
 * and an error code (0 written). Its first record, seq 0, says whether its
 * OSMesa context could be made. Both sides check every field of what they
 * receive (magic, counts, terminated strings, a plain file name). */
#ifndef RSPD_RENDER_PROTO_H
#define RSPD_RENDER_PROTO_H

#include "rsp/rsp_model.h"

#include <stdint.h>

#define RSPD_RENDER_MAGIC 0x52535052u     /* "RSPR" */
#define RSPD_RENDER_PATH_POINTS 800       /* foot-path points per picture */
#define RSPD_RENDER_NAME_LEN 128          /* PNG file name in the log dir, no '/' */
#define RSPD_RENDER_CAPTION_LEN 160
#define RSPD_RENDER_MESSAGE_LEN 240
/* The renderer's end of the pair in its process. */
#define RSPD_RENDER_FD 3

typedef struct rspd_render_job {
    uint32_t magic;
    int32_t n_path;                     /* 0..RSPD_RENDER_PATH_POINTS */
    int64_t seq;                        /* > 0, rspd's count */
    rsp_config_t config;
    uint32_t stance_mask;
    int32_t has_com, has_zmp;
    double com[3], zmp[2];
    double path[RSPD_RENDER_PATH_POINTS][3];
    char caption[RSPD_RENDER_CAPTION_LEN];
    char name[RSPD_RENDER_NAME_LEN];
} rspd_render_job_t;

typedef struct rspd_render_reply {
    uint32_t magic;
    int32_t rc;                         /* 0 written, else an rsp_err_t code */
    int64_t seq;                        /* the job's; 0: the start-up record */
    char message[RSPD_RENDER_MESSAGE_LEN];
} rspd_render_reply_t;

#endif
