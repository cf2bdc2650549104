/*
 * arrest_aoa_estimate: the fast estimate with its workspace on the caller's stack (about 1.6 KB),
 * for hosts and one-off calls. The tracker owns its workspace and calls arrest_aoa_estimate_ws();
 * in a module of its own, a firmware image does not carry this one.
 */
#include "arrest/aoa.h"

arrest_err_t arrest_aoa_estimate(const arrest_sweep_t *sweep, const arrest_pattern_t *pattern,
                                 const arrest_aoa_config_t *cfg, arrest_aoa_result_t *res)
{
    arrest_aoa_work_t work;
    return arrest_aoa_estimate_ws(sweep, pattern, cfg, &work, res);
}
