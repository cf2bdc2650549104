/*
 * Error strings (in their own module: an estimator image that never prints an error does not
 * carry the text).
 */
#include "arrest/types.h"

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
