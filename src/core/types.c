/*
 * Error strings and angle helpers.
 */
#include "arrest/types.h"

#include "mathx.h"

/* the ABI symbol of this build's configuration (arrest/types.h) */
const int ARREST_ABI_SYMBOL = 1;

const char *arrest_strerror(arrest_err_t err)
{
    switch (err) {
    case ARREST_OK:
        return "ARREST_OK: success";
    case ARREST_ERR_NULL:
        return "ARREST_ERR_NULL: a required pointer was NULL";
    case ARREST_ERR_RANGE:
        return "ARREST_ERR_RANGE: argument outside its documented range";
    case ARREST_ERR_NONFINITE:
        return "ARREST_ERR_NONFINITE: argument is NaN or infinite";
    case ARREST_ERR_EMPTY:
        return "ARREST_ERR_EMPTY: the sweep holds no valid sample";
    case ARREST_ERR_TOO_FEW:
        return "ARREST_ERR_TOO_FEW: too few valid samples for the method";
    case ARREST_ERR_FLAT:
        return "ARREST_ERR_FLAT: all values are equal (RSSI samples or pattern gains): no angle information";
    case ARREST_ERR_PARAM:
        return "ARREST_ERR_PARAM: invalid configuration parameter";
    case ARREST_ERR_CALIB:
        return "ARREST_ERR_CALIB: calibration impossible with these data";
    case ARREST_ERR_OVERFLOW:
        return "ARREST_ERR_OVERFLOW: a counter would overflow";
    case ARREST_ERR_NOSPACE:
        return "ARREST_ERR_NOSPACE: buffer too small";
    case ARREST_ERR_CORRUPT:
        return "ARREST_ERR_CORRUPT: integrity check failed";
    case ARREST_ERR_TIMEOUT:
        return "ARREST_ERR_TIMEOUT: timed out";
    case ARREST_ERR_STATE:
        return "ARREST_ERR_STATE: call not valid in the current state";
    default:
        return "unknown error";
    }
}

int arrest_isfinite(arrest_real_t x)
{
    /* x - x is 0 for finite x and NaN for NaN or infinity; no dependence on isfinite()'s
     * behaviour under -ffast-math. */
    arrest_real_t z = x - x;
    return z == z;
}

arrest_real_t arrest_wrap_deg(arrest_real_t deg)
{
    arrest_real_t r = RFMOD(deg + ARREST_R(180.0), ARREST_R(360.0));
    if (r < ARREST_R(0.0)) {
        r += ARREST_R(360.0);
    }
    r -= ARREST_R(180.0);
    /* fmod of values just below a multiple of 360 can round up to 180 */
    if (r >= ARREST_R(180.0)) {
        r -= ARREST_R(360.0);
    }
    return r;
}

arrest_real_t arrest_wrap_rad(arrest_real_t rad)
{
    const arrest_real_t two_pi = ARREST_R(2.0) * ARREST_PI;
    arrest_real_t r = RFMOD(rad + ARREST_PI, two_pi);
    if (r < ARREST_R(0.0)) {
        r += two_pi;
    }
    r -= ARREST_PI;
    if (r >= ARREST_PI) {
        r -= two_pi;
    }
    return r;
}

arrest_real_t arrest_deg2rad(arrest_real_t deg)
{
    return deg * (ARREST_PI / ARREST_R(180.0));
}

arrest_real_t arrest_rad2deg(arrest_real_t rad)
{
    return rad * (ARREST_R(180.0) / ARREST_PI);
}
