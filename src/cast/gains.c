/*
 * Layer: CAST (uses core). The compiled-in gain tables: src/cast/gains_<design>.h, written by
 * arrest-gains (`make gains-tables`) and checked by `make check-gains-tables` to be exactly what
 * the tool writes; no number here is typed by hand and no firmware build runs the solver.
 * ARREST_GAINS_PROTOTYPE selects the prototype design (dt = 4 s), else the emulation design.
 */
#include "arrest/gains.h"

#include <string.h>

#if defined(ARREST_GAINS_PROTOTYPE)
#include "gains_prototype.h"
#else
#include "gains_emulation.h"
#endif

static const arrest_real_t k_opt[3][3] = ARREST_GAINS_OPTIMISTIC_K;
static const arrest_real_t l_opt[3][3] = ARREST_GAINS_OPTIMISTIC_L;
static const arrest_real_t k_prag[3][3] = ARREST_GAINS_PRAGMATIC_K;
static const arrest_real_t l_prag[3][3] = ARREST_GAINS_PRAGMATIC_L;

arrest_err_t arrest_gains_builtin(arrest_strategy_t strategy, arrest_gains_t *g)
{
    if (g == NULL) {
        return ARREST_ERR_NULL;
    }
    memset(g, 0, sizeof(*g));
    if (strategy == ARREST_STRATEGY_OPTIMISTIC) {
        memcpy(g->K, k_opt, sizeof(g->K));
        memcpy(g->L, l_opt, sizeof(g->L));
    } else if (strategy == ARREST_STRATEGY_PRAGMATIC) {
        memcpy(g->K, k_prag, sizeof(g->K));
        memcpy(g->L, l_prag, sizeof(g->L));
    } else {
        return ARREST_ERR_PARAM;
    }
    g->dt_s = ARREST_R(ARREST_GAINS_DT_S);
    g->v_l_max_mps = ARREST_R(ARREST_GAINS_VL_MAX_MPS);
    g->v_f_max_mps = ARREST_R(ARREST_GAINS_VF_MAX_MPS);
    g->strategy = strategy;
    return ARREST_OK;
}

const char *arrest_gains_builtin_design(void)
{
    return ARREST_GAINS_DESIGN;
}
