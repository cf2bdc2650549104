/* Gain-pattern files (traces/FORMAT.md): `angle_deg,gain_db`, any resolution, resampled onto the
 * sweep bins. */
#ifndef ARREST_CLI_PATTERNFILE_H
#define ARREST_CLI_PATTERNFILE_H

#include "arrest/pattern.h"

/* Load PATH into p. Returns 0, or -1 with a "FILE:LINE: message" in err. */
int patternfile_load(const char *path, arrest_pattern_t *p, char *err, size_t errsize);

#endif
