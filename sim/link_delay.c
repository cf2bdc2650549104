/*
 * arrest-emulate's serial link between the radio MCU and the controller (sim/link_delay.h,
 * docs/emulation.md "The serial link").
 */
#include <math.h>
#include <string.h>

#include "link_delay.h"

#define NB ARREST_SWEEP_BINS
#define ST_LINK 7 /* after emulate_sim.c's streams 1-6 */

void emu_link_init(emu_link_t *lk, const emu_link_config_t *cfg, uint64_t seed)
{
    memset(lk, 0, sizeof(*lk));
    lk->cfg = *cfg;
    lk->t_free_ms = -INFINITY;
    synth_rng_seed(&lk->rng, seed, ST_LINK);
}

/* The step current at time t of the revolution [t0, t0 + dur) (NB steps of dur / NB); -1 before
 * it, NB at or after its end. */
static int step_at(double t, double t0_ms, double dur_ms)
{
    double j = floor((t - t0_ms) / (dur_ms / (double)NB));
    if (j < 0.0) {
        return -1;
    }
    return j >= (double)NB ? NB : (int)j;
}

static void put(arrest_sweep_t *sw, int bin, int rssi, int heard_bin, emu_link_stats_t *st)
{
    (void)arrest_sweep_add_bin(sw, (uint16_t)bin, (int16_t)rssi);
    st->binned++;
    st->shifted += bin != heard_bin;
}

/* Arrival binning: the records that arrived after the last revolution, into this one (or later). */
static void take_carried(emu_link_t *lk, double t0_ms, double dur_ms, const int *bin_of,
                         arrest_sweep_t *sw, emu_link_stats_t *st)
{
    int i;
    int kept = 0;
    for (i = 0; i < lk->n_carry; i++) {
        int j = step_at(lk->carry_t[i], t0_ms, dur_ms);
        if (j < NB) {
            put(sw, bin_of[j < 0 ? 0 : j], lk->carry_rssi[i], lk->carry_bin[i], st);
        } else {
            lk->carry_t[kept] = lk->carry_t[i];
            lk->carry_rssi[kept] = lk->carry_rssi[i];
            lk->carry_bin[kept] = lk->carry_bin[i];
            kept++;
        }
    }
    lk->n_carry = kept;
}

/* The radio's queue and the stop-and-wait link for one record heard at h: 0 and its arrival
 * time in *a, or 1 (dropped: queue full) or 2 (dropped: every try lost). u: its
 * EMU_LINK_RETRIES + 1 draws. */
static int transmit(emu_link_t *lk, double h, const double *u, double *a)
{
    double s;
    int k;
    if (lk->n_wait == EMU_LINK_QUEUE && lk->wait[lk->wait_head] > h) {
        return 1; /* the last 32 records accepted are all still waiting: the queue is full */
    }
    s = h > lk->t_free_ms ? h : lk->t_free_ms;
    lk->wait[(lk->wait_head + lk->n_wait) % EMU_LINK_QUEUE] = s;
    if (lk->n_wait < EMU_LINK_QUEUE) {
        lk->n_wait++;
    } else {
        lk->wait_head = (lk->wait_head + 1) % EMU_LINK_QUEUE;
    }
    for (k = 0; k <= EMU_LINK_RETRIES; k++) {
        if (u[k] >= lk->cfg.loss) {
            lk->t_free_ms = s + (double)k * EMU_LINK_RTO_MS + EMU_LINK_TX_MS;
            *a = lk->t_free_ms;
            return 0;
        }
    }
    lk->t_free_ms = s + (double)(EMU_LINK_RETRIES + 1) * EMU_LINK_RTO_MS;
    return 2;
}

void emu_link_sweep(emu_link_t *lk, double t0_ms, double dur_ms, const int *bin_of,
                    const unsigned char *valid, const int *rssi, arrest_sweep_t *sw,
                    emu_link_stats_t *st)
{
    double slot = dur_ms / (double)NB;
    double eps = lk->cfg.clock_err_ms * (2.0 * synth_rng_uniform(&lk->rng) - 1.0);
    int j;
    memset(st, 0, sizeof(*st));
    take_carried(lk, t0_ms, dur_ms, bin_of, sw, st);
    for (j = 0; j < NB; j++) {
        double u[EMU_LINK_RETRIES + 1];
        int k = bin_of[j];
        /* heard at a uniformly random moment of its step's dwell (the geometry is the one of
         * the dwell's middle: at most half a step, 2.5 ms at 1 s revolutions, away) */
        double h = t0_ms + ((double)j + synth_rng_uniform(&lk->rng)) * slot;
        double a = 0.0;
        int r;
        for (r = 0; r <= EMU_LINK_RETRIES; r++) {
            u[r] = synth_rng_uniform(&lk->rng);
        }
        if (!valid[k]) {
            continue;
        }
        st->heard++;
        r = transmit(lk, h, u, &a);
        if (r != 0) {
            st->queue_drops += r == 1;
            st->retry_drops += r == 2;
            continue;
        }
        st->delayed++;
        st->delay_sum_ms += a - h;
        st->delay_max_ms = a - h > st->delay_max_ms ? a - h : st->delay_max_ms;
        if (lk->cfg.by_arrival) {
            int ja = step_at(a, t0_ms, dur_ms);
            if (ja < NB) {
                put(sw, bin_of[ja], rssi[k], k, st);
            } else if (lk->n_carry < EMU_LINK_CARRY) {
                lk->carry_t[lk->n_carry] = a;
                lk->carry_rssi[lk->n_carry] = rssi[k];
                lk->carry_bin[lk->n_carry] = k;
                lk->n_carry++;
            } else {
                st->late++; /* more in flight than the model keeps (never at 32 queued) */
            }
        } else {
            int je = step_at(h + eps, t0_ms, dur_ms);
            if (a > t0_ms + dur_ms || je < 0 || je >= NB) {
                st->late++; /* after the decision, or its estimated time outside the revolution */
                continue;
            }
            put(sw, bin_of[je], rssi[k], k, st);
        }
    }
}
