/* Layout of the opaque model/data handles, shared by the core sources. */
#ifndef RSP_MODEL_INTERNAL_H
#define RSP_MODEL_INTERNAL_H

#include "rsp/rsp_model.h"

/* Bump whenever model.c changes how bodies or point masses are derived from
 * the parameters; it enters the model hash. */
#define RSP_MODEL_DERIVATION_VERSION 1

struct rsp_model {
    rsp_model_params_t p;
    double base_origin[RSP_NUM_LIMBS][3];
    double base_R[RSP_NUM_LIMBS][9];
    rsp_body_inertia_t body[RSP_NUM_BODIES];
    double pm_mass[RSP_NUM_BODIES][RSP_BODY_POINT_MASSES];
    double pm_pos[RSP_NUM_BODIES][RSP_BODY_POINT_MASSES][3];
    double total_mass;
    uint8_t hash[32];
    char body_name[RSP_NUM_BODIES][24];
};

struct rsp_data {
    double body_p[RSP_NUM_BODIES][3];
    double body_R[RSP_NUM_BODIES][9];
};

#ifdef __cplusplus
extern "C" {
#endif
/* Six point masses reproducing mass, COM and inertia (point_masses.cpp). */
int rsp_point_masses_from_inertia(const rsp_body_inertia_t *b, double mass[6], double pos[6][3]);
/* Smallest eigenvalue and triangle-inequality slack of a symmetric inertia. */
int rsp_inertia_check(const double I[9], double *min_eig, double *min_slack);
void rsp_model_compute_hash(const rsp_model_params_t *p, uint8_t hash[32]);
#ifdef __cplusplus
}
#endif

#endif
