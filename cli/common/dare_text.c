/*
 * Text of the Riccati solver's faults, for the tools (the solver itself never formats text).
 */
#include "dare_text.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

typedef struct {
    char *buf;
    size_t size;
    size_t len;
    int trunc;
} sbuf_t;

static void put_fmt(sbuf_t *s, const char *fmt, ...)
{
    va_list ap;
    int n;
    size_t room = s->len < s->size ? s->size - s->len : 0;
    va_start(ap, fmt);
    n = vsnprintf(room > 0 ? s->buf + s->len : NULL, room, fmt, ap);
    va_end(ap);
    if (n < 0) {
        s->trunc = 1;
        return;
    }
    if ((size_t)n >= room) {
        s->trunc = 1;
        if (s->size > 0) {
            s->buf[s->size - 1] = '\0';
        }
    }
    s->len += (size_t)n;
}

static void put_ch(sbuf_t *s, char c)
{
    put_fmt(s, "%c", c);
}

static void put_str(sbuf_t *s, const char *str)
{
    put_fmt(s, "%s", str);
}

static void put_int(sbuf_t *s, long v)
{
    put_fmt(s, "%ld", v);
}

/* 6 significant digits */
static void put_num(sbuf_t *s, double v)
{
    put_fmt(s, "%g", v);
}

/* "Q(2,3)": rows and columns counted from 1 for people */
static void put_elem(sbuf_t *s, const char *what, int row, int col)
{
    put_fmt(s, "%s(%d,%d)", what, row + 1, col + 1);
}

arrest_err_t dare_fault_text(const arrest_dare_fault_t *fault, char *buf, size_t size)
{
    sbuf_t s;
    const char *what;
    if (fault == NULL || buf == NULL) {
        return ARREST_ERR_NULL;
    }
    s.buf = buf;
    s.size = size;
    s.len = 0;
    s.trunc = 0;
    if (size > 0) {
        buf[0] = '\0';
    }
    what = fault->what != NULL ? fault->what : "";
    switch (fault->reason) {
    case ARREST_DARE_OK:
        put_str(&s, "no fault");
        break;
    case ARREST_DARE_BAD_SIZE:
        put_str(&s, what);
        put_str(&s, " is ");
        put_int(&s, (long)fault->value[0]);
        put_ch(&s, 'x');
        put_int(&s, (long)fault->value[1]);
        if (fault->row <= 0) {
            put_str(&s, ": every dimension must be 1..");
            put_int(&s, ARREST_DARE_MAX);
        } else {
            put_str(&s, " but must be ");
            put_int(&s, fault->row);
            put_ch(&s, 'x');
            put_int(&s, fault->col);
        }
        break;
    case ARREST_DARE_BAD_PARAM:
        put_str(&s, what);
        put_str(&s, " = ");
        put_num(&s, fault->value[0]);
        if (strcmp(what, "strategy") == 0) {
            put_str(&s, " is not a strategy (optimistic or pragmatic)");
        } else if (strcmp(what, "max_iter") == 0) {
            put_str(&s, " is invalid: it must be >= 1");
        } else {
            put_str(&s, " is invalid: it must be finite and > 0");
        }
        break;
    case ARREST_DARE_NONFINITE:
        put_elem(&s, what, fault->row, fault->col);
        put_str(&s, " is not finite (");
        put_num(&s, fault->value[0]);
        put_ch(&s, ')');
        break;
    case ARREST_DARE_ASYMMETRIC:
        put_str(&s, what);
        put_str(&s, " is not symmetric: ");
        put_elem(&s, what, fault->row, fault->col);
        put_str(&s, " = ");
        put_num(&s, fault->value[0]);
        put_str(&s, " but ");
        put_elem(&s, what, fault->col, fault->row);
        put_str(&s, " = ");
        put_num(&s, fault->value[1]);
        break;
    case ARREST_DARE_NOT_PSD:
    case ARREST_DARE_NOT_PD:
        put_str(&s, what);
        put_str(&s, fault->reason == ARREST_DARE_NOT_PD ? " is not positive definite"
                                                        : " is not positive semi-definite");
        put_str(&s, " (smallest eigenvalue ");
        put_num(&s, fault->value[0]);
        put_ch(&s, ')');
        break;
    case ARREST_DARE_PRAGMATIC_SWW:
        put_str(&s, "pragmatic S_WW of eq. (15) is indefinite when v_F^max <= v_L^max"
                    " (singular when equal): v_F^max = ");
        put_num(&s, fault->value[0]);
        put_str(&s, " m/s, v_L^max = ");
        put_num(&s, fault->value[1]);
        put_str(&s, " m/s");
        break;
    case ARREST_DARE_NOT_STABILISABLE:
    case ARREST_DARE_NOT_DETECTABLE:
        put_str(&s, what);
        if (fault->reason == ARREST_DARE_NOT_STABILISABLE) {
            put_str(&s, " is not stabilisable: an uncontrollable mode has |lambda| = ");
        } else {
            put_str(&s, " is not detectable: an unobservable mode has |lambda| = ");
        }
        put_num(&s, fault->value[0]);
        put_str(&s, " (must be < 1 - ");
        put_num(&s, ARREST_DARE_UNIT_MARGIN);
        put_ch(&s, ')');
        break;
    case ARREST_DARE_NO_CONVERGENCE:
        put_str(&s, what);
        put_str(&s, " did not converge in ");
        put_int(&s, fault->row);
        put_str(&s, " doubling steps (last relative change ");
        put_num(&s, fault->value[0]);
        put_ch(&s, ')');
        break;
    case ARREST_DARE_NOT_STABILISING:
        put_str(&s, what);
        put_str(&s, ": the solution does not stabilise the closed loop (spectral radius ");
        put_num(&s, fault->value[0]);
        put_str(&s, " >= 1)");
        break;
    case ARREST_DARE_INACCURATE:
        put_str(&s, what);
        put_str(&s, ": relative residual ");
        put_num(&s, fault->value[0]);
        put_str(&s, " exceeds ");
        put_num(&s, fault->value[1]);
        put_str(&s, ": too ill-conditioned for double precision (nearly uncontrollable or"
                    " unobservable?)");
        break;
    case ARREST_DARE_SINGULAR:
        put_str(&s, what);
        put_str(&s, " is numerically singular");
        break;
    case ARREST_DARE_EIG_FAILED:
        put_str(&s, "the eigenvalues of ");
        put_str(&s, what);
        put_str(&s, " did not converge");
        break;
    default:
        put_str(&s, "unknown fault");
        break;
    }
    if (s.trunc) {
        return ARREST_ERR_NOSPACE;
    }
    return (arrest_err_t)s.len;
}
