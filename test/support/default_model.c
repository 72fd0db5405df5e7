/* See default_model.h. */
#include "default_model.h"

#include <stdio.h>

rsp_model_t *test_default_model(void)
{
    rsp_model_params_t p;
    rsp_model_params_default(&p);
    rsp_model_t *m = NULL;
    rsp_err_t err;
    if (rsp_model_create(&p, &m, &err) != 0) {
        fprintf(stderr, "default model rejected: %s\n", err.message);
        return NULL;
    }
    return m;
}
