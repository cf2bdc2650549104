/*
 * The state-space model of eq. (5), A and B for a period dt, as the gain design uses it (in its
 * own module: the tracker never calls it, so an estimator image does not carry it).
 *
 * Layer: CAST (uses core).
 */
#include "arrest/lqg.h"

#include <string.h>

arrest_err_t arrest_lqg_model(arrest_real_t dt, arrest_real_t A[3][3], arrest_real_t B[3][3])
{
    if (A == NULL || B == NULL) {
        return ARREST_ERR_NULL;
    }
    memset(A, 0, 9 * sizeof(A[0][0]));
    memset(B, 0, 9 * sizeof(B[0][0]));
    A[0][0] = ARREST_R(1.0);
    A[0][1] = -dt;
    A[1][1] = ARREST_R(1.0);
    A[2][2] = ARREST_R(1.0);
    B[0][1] = -dt;
    B[1][1] = ARREST_R(1.0);
    B[2][2] = ARREST_R(-1.0);
    return ARREST_OK;
}
