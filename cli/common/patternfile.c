/*
 * Gain-pattern file reader.
 */
#include "patternfile.h"

#include <stdio.h>
#include <string.h>

#include "csv.h"

#define PATTERN_MAX_POINTS 3601

int patternfile_load(const char *path, arrest_pattern_t *p, char *err, size_t errsize)
{
    static csv_reader_t r;
    static arrest_real_t ang[PATTERN_MAX_POINTS];
    static arrest_real_t gain[PATTERN_MAX_POINTS];
    uint32_t n = 0;
    int ia;
    int ig;
    int rc;
    arrest_err_t e;
    if (csv_open(&r, path) != 0) {
        snprintf(err, errsize, "%s", r.err);
        return -1;
    }
    r.strict_eol = 0;
    rc = csv_next(&r);
    if (rc <= 0) {
        if (rc == 0) {
            csv_fail(&r, "empty pattern file (expected header angle_deg,gain_db)");
        }
        goto fail;
    }
    ia = csv_column(&r, "angle_deg");
    ig = csv_column(&r, "gain_db");
    if (ia < 0 || ig < 0) {
        csv_fail(&r, "pattern header must name columns angle_deg and gain_db");
        goto fail;
    }
    while ((rc = csv_next(&r)) == 1) {
        double a;
        double g;
        if (r.nfield <= (ia > ig ? ia : ig)) {
            csv_fail(&r, "expected at least %d fields, found %d", (ia > ig ? ia : ig) + 1, r.nfield);
            goto fail;
        }
        if (csv_field_double(&r, ia, "angle_deg", &a) != 0 || csv_field_double(&r, ig, "gain_db", &g) != 0) {
            goto fail;
        }
        if (a < -180.0 || a > 180.0) {
            csv_fail(&r, "angle_deg %g outside [-180, 180]", a);
            goto fail;
        }
        if (n > 0 && !(a > (double)ang[n - 1])) {
            csv_fail(&r, "angle_deg %g does not increase (previous %g)", a, (double)ang[n - 1]);
            goto fail;
        }
        if (n == PATTERN_MAX_POINTS) {
            csv_fail(&r, "more than %d pattern points", PATTERN_MAX_POINTS);
            goto fail;
        }
        ang[n] = (arrest_real_t)a;
        gain[n] = (arrest_real_t)g;
        n++;
    }
    if (rc < 0) {
        goto fail;
    }
    if (n < 2) {
        csv_fail(&r, "a pattern needs at least 2 points, found %u", n);
        goto fail;
    }
    e = arrest_pattern_resample(p, ang, gain, n);
    if (e != ARREST_OK) {
        csv_fail(&r, "cannot use pattern: %s", arrest_strerror(e));
        goto fail;
    }
    csv_close(&r);
    return 0;
fail:
    snprintf(err, errsize, "%s", r.err);
    csv_close(&r);
    return -1;
}
