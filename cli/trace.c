/*
 * Trace reader: header, row validation, sweeps.
 */
#include "trace.h"

#include <math.h>
#include <string.h>

#define TRACE_PI 3.14159265358979323846

static const char *known[10] = { "t_s", "sweep", "angle_deg", "rssi_dbm", "v_f_mps", "turn_deg",
                                 "obstacle", "true_d_m", "true_aoa_deg", "true_v_l_mps" };

static int *slot(trace_cols_t *c, int k)
{
    int *s[10];
    s[0] = &c->t; s[1] = &c->sweep; s[2] = &c->angle; s[3] = &c->rssi; s[4] = &c->vf;
    s[5] = &c->turn; s[6] = &c->obstacle; s[7] = &c->td; s[8] = &c->ta; s[9] = &c->tv;
    return s[k];
}

static int map_header(trace_reader_t *t, FILE *warn, const char *prog)
{
    csv_reader_t *r = &t->r;
    char unknown[512] = "";
    int i, k;
    for (k = 0; k < 10; k++) {
        *slot(&t->c, k) = -1;
    }
    for (i = 0; i < r->nfield; i++) {
        int found = 0;
        double dummy;
        if (csv_parse_double(r->field[i], &dummy) == 0) {
            return csv_fail(r, "missing header row: field %d is the number '%s' (expected a header "
                            "naming t_s,sweep,angle_deg,rssi_dbm)", i + 1, r->field[i]);
        }
        for (k = 0; k < 10; k++) {
            if (strcmp(r->field[i], known[k]) == 0) {
                if (*slot(&t->c, k) >= 0) {
                    return csv_fail(r, "column '%s' appears twice in the header", known[k]);
                }
                *slot(&t->c, k) = i;
                found = 1;
            }
        }
        if (!found && strlen(unknown) + strlen(r->field[i]) + 6 < sizeof(unknown)) {
            strcat(unknown, unknown[0] ? ", '" : "'");
            strcat(unknown, r->field[i]);
            strcat(unknown, "'");
        }
    }
    for (k = 0; k < 4; k++) {
        if (*slot(&t->c, k) < 0) {
            return csv_fail(r, "header lacks required column '%s' (need t_s,sweep,angle_deg,rssi_dbm)",
                            known[k]);
        }
    }
    if (unknown[0] && warn != NULL) {
        fprintf(warn, "%s: %s:%lu: warning: ignoring unknown column(s) %s\n", prog, r->name, r->line,
                unknown);
    }
    t->c.max_index = 0;
    for (k = 0; k < 10; k++) {
        if (*slot(&t->c, k) > t->c.max_index) {
            t->c.max_index = *slot(&t->c, k);
        }
    }
    t->has_truth = t->c.td >= 0 || t->c.ta >= 0 || t->c.tv >= 0;
    return 0;
}

int trace_open(trace_reader_t *t, const char *path, FILE *warn, const char *prog)
{
    int rc;
    memset(t, 0, sizeof(*t));
    t->prev_t = -INFINITY;
    t->prev_sweep = -1;
    if (csv_open(&t->r, path) != 0) {
        return -1;
    }
    rc = csv_next(&t->r);
    if (rc <= 0) {
        if (rc == 0) {
            csv_fail(&t->r, "empty trace (no header row)");
        }
        return -1;
    }
    return map_header(t, warn, prog);
}

void trace_close(trace_reader_t *t)
{
    csv_close(&t->r);
}

/* optional numeric field: empty means absent; returns 1 present, 0 absent, -1 error */
static int opt_field(csv_reader_t *r, int idx, const char *name, double *v)
{
    *v = 0.0;
    if (idx < 0 || r->field[idx][0] == '\0') {
        return 0;
    }
    return csv_field_double(r, idx, name, v) == 0 ? 1 : -1;
}

int trace_next_row(trace_reader_t *t, trace_row_t *row)
{
    csv_reader_t *r = &t->r;
    const trace_cols_t *c = &t->c;
    int rc;
    int prc;
    double v;
    memset(row, 0, sizeof(*row));
    rc = csv_next(r);
    if (rc <= 0) {
        return rc;
    }
    t->rows++;
    if (r->nfield <= c->max_index) {
        return csv_fail(r, "expected %d fields as in the header, found %d", c->max_index + 1, r->nfield);
    }
    if (csv_field_double(r, c->t, "t_s", &row->t_s) != 0) {
        return -1;
    }
    if (csv_parse_long(r->field[c->sweep], 0, 2000000000L, &row->sweep) != 0) {
        return csv_fail(r, "column 'sweep': '%s' is not a non-negative integer", r->field[c->sweep]);
    }
    if (csv_field_double(r, c->angle, "angle_deg", &row->angle_deg) != 0) {
        return -1;
    }
    if (row->angle_deg < -180.0 || row->angle_deg >= 180.0) {
        return csv_fail(r, "angle_deg %s outside [-180, 180)", r->field[c->angle]);
    }
    prc = csv_parse_long(r->field[c->rssi], ARREST_RSSI_MIN_DBM, ARREST_RSSI_MAX_DBM, &row->rssi_dbm);
    if (prc != 0) {
        double dv;
        int drc = csv_parse_double(r->field[c->rssi], &dv);
        if (drc == -2) {
            return csv_fail(r, "column 'rssi_dbm': '%s' is not finite", r->field[c->rssi]);
        }
        if (prc == -2 || drc == 0) {
            return csv_fail(r, "rssi_dbm %s outside the radio range [%d, %d] dBm (or not an integer)",
                            r->field[c->rssi], ARREST_RSSI_MIN_DBM, ARREST_RSSI_MAX_DBM);
        }
        return csv_fail(r, "column 'rssi_dbm': '%s' is not an integer", r->field[c->rssi]);
    }
    if (row->t_s < t->prev_t) {
        return csv_fail(r, "t_s %s goes backwards (previous row %.9g)", r->field[c->t], t->prev_t);
    }
    if (row->sweep < t->prev_sweep) {
        return csv_fail(r, "sweep id %ld goes backwards (previous row %ld)", row->sweep, t->prev_sweep);
    }
    t->prev_t = row->t_s;
    t->prev_sweep = row->sweep;
    if ((row->has_vf = opt_field(r, c->vf, "v_f_mps", &row->vf)) < 0 ||
        (row->has_turn = opt_field(r, c->turn, "turn_deg", &row->turn)) < 0 ||
        (row->has_d = opt_field(r, c->td, "true_d_m", &row->true_d)) < 0 ||
        (row->has_aoa = opt_field(r, c->ta, "true_aoa_deg", &row->true_aoa)) < 0 ||
        (row->has_vl = opt_field(r, c->tv, "true_v_l_mps", &row->true_vl)) < 0 ||
        (row->has_obstacle = opt_field(r, c->obstacle, "obstacle", &v)) < 0) {
        return -1;
    }
    if (row->has_obstacle) {
        if (v != 0.0 && v != 1.0) {
            return csv_fail(r, "obstacle '%s' is not 0 or 1", r->field[c->obstacle]);
        }
        row->obstacle = v == 1.0;
    }
    return 1;
}

static int add_row(trace_reader_t *t, trace_sweep_t *s, const trace_row_t *row)
{
    arrest_err_t e;
    if (s->rows == 0) {
        memset(s, 0, sizeof(*s));
        s->id = row->sweep;
        arrest_sweep_init(&s->sw);
        s->t_first = row->t_s;
        s->has_vf = row->has_vf;
        s->vf = row->vf;
        s->has_turn = row->has_turn;
        s->turn = row->turn;
        s->obstacle = row->obstacle;
    }
    s->rows++;
    s->t_last = row->t_s;
    e = arrest_sweep_add(&s->sw, (arrest_real_t)row->angle_deg, (int16_t)row->rssi_dbm);
    if (e != ARREST_OK) {
        return csv_fail(&t->r, "sample refused: %s", arrest_strerror(e));
    }
    if (row->has_d) {
        s->sum_d += row->true_d;
        s->n_d++;
    }
    if (row->has_aoa) {
        s->sum_s += sin(row->true_aoa * TRACE_PI / 180.0);
        s->sum_c += cos(row->true_aoa * TRACE_PI / 180.0);
        s->n_a++;
    }
    if (row->has_vl) {
        s->sum_v += row->true_vl;
        s->n_v++;
    }
    return 0;
}

int trace_next_sweep(trace_reader_t *t, trace_sweep_t *s)
{
    trace_row_t row;
    s->rows = 0;
    if (t->have_pending) {
        t->have_pending = 0;
        if (add_row(t, s, &t->pending) != 0) {
            return -1;
        }
    } else if (t->eof) {
        return 0;
    }
    for (;;) {
        int rc = trace_next_row(t, &row);
        if (rc < 0) {
            return -1;
        }
        if (rc == 0) {
            t->eof = 1;
            return s->rows > 0 ? 1 : 0;
        }
        if (s->rows > 0 && row.sweep != s->id) {
            t->pending = row;
            t->have_pending = 1;
            return 1;
        }
        if (add_row(t, s, &row) != 0) {
            return -1;
        }
    }
}

double trace_sweep_true_d(const trace_sweep_t *s)
{
    return s->n_d ? s->sum_d / (double)s->n_d : NAN;
}

double trace_sweep_true_aoa(const trace_sweep_t *s)
{
    return s->n_a ? atan2(s->sum_s, s->sum_c) * 180.0 / TRACE_PI : NAN;
}

double trace_sweep_true_vl(const trace_sweep_t *s)
{
    return s->n_v ? s->sum_v / (double)s->n_v : NAN;
}
