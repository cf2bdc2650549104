/* arrest-sizes: print the size of every caller-owned state struct of this build (docs/model.md). */
#include <stdio.h>

#include "arrest/arrest.h"

int main(void)
{
    printf("libarrest %s, arrest_real_t = %s, %d bins\n", ARREST_VERSION,
           ARREST_REAL_IS_DOUBLE ? "double" : "float", ARREST_SWEEP_BINS);
    printf("%-26s %6zu bytes\n", "arrest_sweep_t", sizeof(arrest_sweep_t));
    printf("%-26s %6zu bytes\n", "arrest_pattern_t", sizeof(arrest_pattern_t));
    printf("%-26s %6zu bytes\n", "arrest_clusters_t", sizeof(arrest_clusters_t));
    printf("%-26s %6zu bytes\n", "arrest_aoa_result_t", sizeof(arrest_aoa_result_t));
    printf("%-26s %6zu bytes\n", "arrest_gains_t", sizeof(arrest_gains_t));
    printf("%-26s %6zu bytes\n", "arrest_lqg_t", sizeof(arrest_lqg_t));
    printf("%-26s %6zu bytes\n", "arrest_tracker_config_t", sizeof(arrest_tracker_config_t));
    printf("%-26s %6zu bytes\n", "arrest_tracker_t", sizeof(arrest_tracker_t));
    printf("%-26s %6zu bytes\n", "arrest_tracker_result_t", sizeof(arrest_tracker_result_t));
    return 0;
}
