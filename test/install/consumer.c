/* Uses the installed rsp: the default model, its hash and mass, a forward
 * kinematics, and an LCM message encoded and decoded. Prints one line. */
#include <rsp/rsp_kinematics.h>
#include <rsp/rsp_model.h>
#include <rsp_gait_request_t.h>

#include <stdio.h>
#include <string.h>

int main(void)
{
    rsp_model_params_t p;
    rsp_model_params_default(&p);
    rsp_model_t *m = NULL;
    rsp_err_t err;
    if (rsp_model_create(&p, &m, &err)) {
        fprintf(stderr, "consumer: %s\n", err.message);
        return 1;
    }
    uint8_t h[32];
    rsp_model_hash(m, h);
    rsp_config_t c;
    rsp_model_nominal_config(m, &c);
    rsp_limb_frames_t f;
    rsp_limb_fk(m, RSP_LIMB_FR, c.q, &f);
    rsp_gait_request_t r, back;
    memset(&r, 0, sizeof r);
    r.request_id = 42;
    r.vmax = 1.5;
    char sender[] = "consumer";
    r.sender = sender;
    uint8_t buf[256];
    const int n = rsp_gait_request_t_encode(buf, 0, sizeof buf, &r);
    const int ok = n > 0 && rsp_gait_request_t_decode(buf, 0, n, &back) == n && back.request_id == 42;
    printf("model %02x%02x%02x%02x mass %.2f kg, FR J7 %.3f %.3f %.3f, lcm %s\n", h[0], h[1], h[2], h[3],
           rsp_model_total_mass(m), f.j7[0], f.j7[1], f.j7[2], ok ? "ok" : "FAILED");
    if (ok)
        rsp_gait_request_t_decode_cleanup(&back);
    rsp_model_destroy(m);
    return ok ? 0 : 1;
}
