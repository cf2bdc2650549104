/* The software-in-the-loop fault tests (docs/firmware.md, "Software in the loop"). */
#ifndef ARREST_SIL_FAULTS_H
#define ARREST_SIL_FAULTS_H

#include <stdint.h>

#include "sil_rig.h"

/**
 * @brief Run the fault test `name` ("link-cut", "hang", "radio-reset", "late-stepper",
 *        "config-corrupt", "config-link",
 *        "step-loss", "all") on seed `seed`; prints its figures.
 * @return 0 passed, 1 failed, 2 unknown name
 */
int sil_fault_run(const char *name, const sil_params_t *p, uint64_t seed, int log);

#endif /* ARREST_SIL_FAULTS_H */
