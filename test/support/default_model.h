/* Test helper: the default RoboSimian model, or NULL with the reason printed. */
#ifndef RSP_TEST_DEFAULT_MODEL_H
#define RSP_TEST_DEFAULT_MODEL_H

#include "rsp/rsp_model.h"

rsp_model_t *test_default_model(void);

#endif
