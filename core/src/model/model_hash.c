/* Model hash: SHA-256 over a canonical serialisation of every parameter
 * (a tag, the derivation version, then each double as IEEE-754
 * little-endian, each int as 4 LE bytes, in a fixed field order). Independent of struct padding and of the
 * host, so the hash recorded in a table file identifies the model exactly. */
#include "model_internal.h"
#include "rsp/rsp_sha256.h"

#include <string.h>

static void put_f64(rsp_sha256_t *h, double v)
{
    uint64_t u;
    memcpy(&u, &v, sizeof u);
    uint8_t b[8];
    for (int i = 0; i < 8; i++)
        b[i] = (uint8_t)(u >> (8 * i));
    rsp_sha256_update(h, b, 8);
}

static void put_f64s(rsp_sha256_t *h, const double *v, int n)
{
    for (int i = 0; i < n; i++)
        put_f64(h, v[i]);
}

static void put_i32(rsp_sha256_t *h, int32_t v)
{
    uint32_t u = (uint32_t)v;
    uint8_t b[4] = {(uint8_t)u, (uint8_t)(u >> 8), (uint8_t)(u >> 16), (uint8_t)(u >> 24)};
    rsp_sha256_update(h, b, 4);
}

static void put_spec(rsp_sha256_t *h, const rsp_mass_spec_t *s)
{
    put_f64(h, s->mass);
    put_f64s(h, s->com, 3);
    put_f64s(h, s->moments, 3);
    put_f64s(h, s->products, 3);
}

void rsp_model_compute_hash(const rsp_model_params_t *p, uint8_t hash[32])
{
    rsp_sha256_t h;
    rsp_sha256_init(&h);
    static const char tag[] = "rsp-model-v1";
    rsp_sha256_update(&h, tag, sizeof tag - 1);
    /* How bodies are derived from the parameters (link-6 merge, wheel axes,
     * products sign rule) is part of the model too: tables built by an
     * older derivation must be refused even when every number is equal. */
    put_i32(&h, RSP_MODEL_DERIVATION_VERSION);
    put_f64s(&h, p->link_a, 3);
    put_f64s(&h, p->link_b, 3);
    put_f64(&h, p->foot_length);
    put_f64(&h, p->foot_radius);
    put_f64(&h, p->tube_radius);
    for (int l = 0; l < RSP_NUM_LIMBS; l++)
        put_f64s(&h, p->shoulder[l], 3);
    put_f64s(&h, p->mount_yaw, RSP_NUM_LIMBS);
    put_f64s(&h, p->q_min, RSP_LIMB_JOINTS);
    put_f64s(&h, p->q_max, RSP_LIMB_JOINTS);
    put_f64(&h, p->v_max);
    put_f64s(&h, p->box_main, 3);
    put_f64s(&h, p->box_cross, 3);
    put_spec(&h, &p->chassis);
    put_spec(&h, &p->pitch_link);
    put_spec(&h, &p->roll_link);
    put_spec(&h, &p->ft_adapter);
    put_spec(&h, &p->ft_sensor);
    put_spec(&h, &p->link7);
    put_spec(&h, &p->wheel);
    put_i32(&h, p->products_are_integrals);
    put_f64(&h, p->gravity);
    rsp_sha256_final(&h, hash);
}

void rsp_model_hash_hex(const rsp_model_t *model, char hex[65]) { rsp_hex(model->hash, 32, hex); }
