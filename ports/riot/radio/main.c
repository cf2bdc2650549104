/*
 * ARREST TrackBot radio application (the radio MCU of Section VI-A: the OpenMote on the rotating
 * antenna platform).
 *
 * - Tracking mode (channel 26): every beacon from the Leader becomes one RSSI record (RSSI in
 *   dBm and LQI as the radio reports them, the radio's clock in ms, a sample counter), sent to
 *   the controller MCU over the UART (115200 8N1) as an HDLC frame through libarrest's
 *   stop-and-wait link: ACKed, retransmitted after 50 ms, dropped after 5 retransmissions.
 *   Records wait in a bounded queue while the link is busy; when it is full, new records are
 *   dropped and counted (the AoA estimator copes with missing samples, Section V).
 *   Between the controller's SWEEP_START and SWEEP_STOP the records carry the sweep's id.
 * - Ranging mode (Section IX-B, docs/firmware.md "Ranging"): RADIO_CFG messages retune the
 *   radio (channel 25 for ranging, 26 back to tracking); a RANGE_REQ runs the TDoA exchange of
 *   libarrest (REQ -> RDY -> GO with the Leader's RangeMote). After GO, the RangeMote's RF
 *   packet and the ultrasound ping are time-stamped here (microseconds) and handed to the
 *   exchange, which answers the controller with a RANGE_RESULT.
 *
 * Everything ARREST-specific (framing, link, messages, the exchange's state machine) is the
 * library's; this file fills arrest_platform_t with RIOT calls and moves bytes and packets.
 *
 * Time stamps: the RF packet is stamped when this thread receives it from GNRC, the ultrasound
 * ping in its GPIO interrupt. The difference carries the stack's receive latency, which the
 * controller's calibration (arrest_ranging_calibrate, latency_us) removes with the rest of the
 * fixed delays.
 */
#include <inttypes.h>
#include <stdio.h>
#include <string.h>

#include "irq.h"
#include "msg.h"
#include "net/gnrc.h"
#include "net/gnrc/netif.h"
#include "net/gnrc/netif/hdr.h"
#include "net/gnrc/netreg.h"
#include "net/gnrc/pktbuf.h"
#include "periph/uart.h"
#include "thread.h"
#include "tsrb.h"
#include "ztimer.h"
#ifdef ARREST_RADIO_US_PIN
#include "periph/gpio.h"
#endif
#ifdef MODULE_PERIPH_WDT
#include "periph/wdt.h"
#endif
#include "board.h"
#include "periph/hwrng.h"

#include "arrest/link.h"
#include "arrest/platform.h"
#include "arrest/proto.h"
#include "arrest/ranging.h"
#include "arrest/store.h"

#include "arrest_riot.h"
#include "radio_io.h"

/** UART to the controller MCU (make variable RADIO_UART). */
#ifndef ARREST_RADIO_UART
#define ARREST_RADIO_UART 0
#endif
/** Its baud rate (the prototype's 115200 8N1). */
#ifndef ARREST_RADIO_BAUD
#define ARREST_RADIO_BAUD 115200
#endif
/** Longest sleep of the main loop, ms: the link's retransmission timer and the exchange's
 *  timeouts are polled at least this often. */
#ifndef ARREST_RADIO_POLL_MS
#define ARREST_RADIO_POLL_MS 2
#endif
/** RSSI records waiting for the link (at 115200 baud ~290 records/s go through). */
#ifndef ARREST_RADIO_QUEUE
#define ARREST_RADIO_QUEUE 32
#endif
/** 1: forward records outside sweeps too (untagged, sweep id 0); 0: only during a sweep. */
#ifndef ARREST_RADIO_FORWARD_IDLE
#define ARREST_RADIO_FORWARD_IDLE 1
#endif
/** 1: print counters once a second on stdio (native; on the boards stdio is off: the only UART
 *  carries the HDLC link). */
#ifndef ARREST_RADIO_REPORT
#define ARREST_RADIO_REPORT 0
#endif
/** Hardware watchdog timeout, ms (boards with periph_wdt: the CC2538 rounds down to 250). */
#ifndef ARREST_RADIO_WDT_MS
#define ARREST_RADIO_WDT_MS 250
#endif
/** One drop counter in a STATUS report every this many ms (docs/firmware.md, "Counters in
 *  STATUS"): the whole set about once a second. */
#ifndef ARREST_RADIO_COUNTER_MS
#define ARREST_RADIO_COUNTER_MS 100
#endif
/** Records stay tagged this long past a sweep's duration when its SWEEP_STOP never comes. */
#define SWEEP_GRACE_MS 500u

#define MSG_UART_RX 0xA201u
#define MSG_ULTRASOUND 0xA202u

#define UART_RX_BUF 256u /* power of two (tsrb) */
#define MAIN_QUEUE 32u   /* power of two (msg) */

typedef struct {
    arrest_platform_t plat;
    arrest_link_t link;
    arrest_ranging_exchange_t xchg;
    gnrc_netif_t *netif;
    uint8_t rangemote[2];
    uint8_t leader[2];
    uint8_t channel;
    /* sweep tagging (SWEEP_START .. SWEEP_STOP) */
    uint8_t sweep_active;
    uint16_t sweep_id;
    uint16_t counter;
    uint32_t sweep_t0_ms;
    uint32_t sweep_ms;
    /* the answer to the controller's last TIME_REQ, waiting for the link */
    arrest_msg_time_resp_t time_resp;
    uint8_t time_pending;
    uint32_t time_reqs;
    /* records waiting for the link */
    arrest_msg_rssi_t q[ARREST_RADIO_QUEUE];
    unsigned q_head;
    unsigned q_len;
    /* beacon sequence numbers, for the loss count */
    uint16_t last_seq;
    uint8_t have_seq;
    /* counters */
    uint32_t beacons;
    uint32_t beacon_gaps;
    uint32_t foreign;
    uint32_t not_leader;  /* beacons from another source address: ignored */
    uint32_t replays;     /* beacons whose sequence number is not new: ignored */
    uint32_t queued;
    uint32_t queue_drops;
    uint32_t sent;
    uint32_t link_drops;
    uint32_t bad_msgs;
    uint32_t cfg_errors;
    uint32_t range_results;
    uint32_t rf_captures;
    uint32_t pings;
    uint32_t peer_reports; /* the controller's STATUS counter reports (not forwarded) */
    arrest_counter_report_t counters;
    /* the stored configuration (arrest/store.h): channel and addresses */
    arrest_store_t store;
    uint32_t store_gen;
    arrest_err_t store_err;
    arrest_msg_t config_answer; /* a CONFIG answer the busy link did not take yet */
    uint8_t config_pending;
} radio_t;

static radio_t app;
static kernel_pid_t main_pid;
static msg_t main_queue[MAIN_QUEUE];
static uint8_t uart_buf[UART_RX_BUF];
static tsrb_t uart_rb = TSRB_INIT(uart_buf);
static volatile uint32_t uart_overruns;
static volatile uint32_t irq_msg_drops; /* msg_send_int() found the main queue full */
static volatile uint8_t uart_notified;

/* ------------------------------------------------------------------ platform callbacks */

static uint32_t plat_clock_ms(void *user)
{
    (void)user;
    return ztimer_now(ZTIMER_MSEC);
}

/* Into the transmit ring, drained by its own thread: the main thread never waits for the line
 * (radio_io.c). A frame that does not fit is refused whole; the link sends it again. */
static arrest_err_t plat_uart_write(void *user, const uint8_t *data, size_t len)
{
    (void)user;
    return radio_tx_write(data, len);
}

static arrest_err_t plat_radio_channel(void *user, uint8_t channel)
{
    radio_t *r = user;
    arrest_err_t err = arrest_riot_set_channel(r->netif, channel);
    if (err == ARREST_OK) {
        r->channel = channel;
    }
    return err;
}

static arrest_err_t plat_radio_power(void *user, int8_t dbm)
{
    radio_t *r = user;
    return arrest_riot_set_power(r->netif, dbm);
}

static arrest_err_t plat_radio_send(void *user, const uint8_t *data, size_t len)
{
    radio_t *r = user;
    return arrest_riot_send(r->netif, r->rangemote, sizeof(r->rangemote), data, len);
}

/* ------------------------------------------------------------------ interrupts */

static void uart_rx_cb(void *arg, uint8_t byte)
{
    (void)arg;
    if (tsrb_add_one(&uart_rb, byte) < 0) {
        uart_overruns++; /* the link's FCS check and retransmission recover the frame */
    }
    if (!uart_notified) {
        msg_t m;
        m.type = MSG_UART_RX;
        uart_notified = 1;
        if (msg_send_int(&m, main_pid) != 1) {
            irq_msg_drops++; /* the main loop's next pass (<= 2 ms) drains the bytes anyway */
        }
    }
}

#ifdef ARREST_RADIO_US_PIN
static void ultrasound_cb(void *arg)
{
    msg_t m;
    (void)arg;
    m.type = MSG_ULTRASOUND;
    m.content.value = ztimer_now(ZTIMER_USEC);
    if (msg_send_int(&m, main_pid) != 1) {
        irq_msg_drops++; /* the ping's time is lost: the exchange ends NO_PING */
    }
}
#endif

/* ------------------------------------------------------------ messages to the controller */

static arrest_err_t send_msg(void *user, const arrest_msg_t *msg)
{
    radio_t *r = user;
    return arrest_proto_link_send(&r->link, msg);
}

static void queue_record(radio_t *r, const gnrc_netif_hdr_t *hdr, uint16_t seq)
{
    uint32_t now = ztimer_now(ZTIMER_MSEC);
    arrest_msg_rssi_t *rec;
    if (r->sweep_active && (uint32_t)(now - r->sweep_t0_ms) > r->sweep_ms + SWEEP_GRACE_MS) {
        r->sweep_active = 0; /* its SWEEP_STOP was lost: stop tagging */
        r->counter = 0;
    }
    if (!r->sweep_active && !ARREST_RADIO_FORWARD_IDLE) {
        return;
    }
    if (r->have_seq) {
        uint16_t missed = (uint16_t)(seq - r->last_seq - 1u);
        if (missed < 1000u) { /* more: the beacon restarted its count */
            r->beacon_gaps += missed;
        }
    }
    r->last_seq = seq;
    r->have_seq = 1;
    if (r->q_len == ARREST_RADIO_QUEUE) {
        r->queue_drops++;
        r->counter++;
        return;
    }
    rec = &r->q[(r->q_head + r->q_len) % ARREST_RADIO_QUEUE];
    rec->sweep_id = r->sweep_active ? r->sweep_id : 0u;
    rec->index = r->counter++;
    rec->flags = 0; /* index counts samples: the controller bins by its antenna step */
    rec->rssi_dbm = hdr->rssi;
    rec->lqi = hdr->lqi;
    rec->timestamp_ms = now;
    r->q_len++;
    r->queued++;
}

/* The drop counters, one STATUS report at a time (after a pending TIME_RESP, before records). */
static void report_counters(radio_t *r)
{
    arrest_counter_t c[ARREST_LINK_COUNTERS + 8u];
    size_t n = arrest_link_counters(&r->link, c);
    c[n].id = (uint8_t)ARREST_CTR_UART_RX_OVERRUNS;
    c[n++].value = uart_overruns;
    c[n].id = (uint8_t)ARREST_CTR_IRQ_MSG_DROPS;
    c[n++].value = irq_msg_drops;
    c[n].id = (uint8_t)ARREST_CTR_RECORD_DROPS;
    c[n++].value = r->queue_drops;
    c[n].id = (uint8_t)ARREST_CTR_BEACONS_NOT_LEADER;
    c[n++].value = r->not_leader;
    c[n].id = (uint8_t)ARREST_CTR_BEACONS_DUPLICATE;
    c[n++].value = r->replays;
    c[n].id = (uint8_t)ARREST_CTR_BEACONS_LOST;
    c[n++].value = r->beacon_gaps;
    c[n].id = (uint8_t)ARREST_CTR_BAD_MSGS;
    c[n++].value = r->bad_msgs;
    if (!arrest_link_busy(&r->link)) {
        (void)arrest_counter_report_poll(&r->counters, ztimer_now(ZTIMER_MSEC), c, n, send_msg,
                                         r);
    }
}

static void flush_records(radio_t *r)
{
    if (r->config_pending && !arrest_link_busy(&r->link)) {
        r->config_pending = send_msg(r, &r->config_answer) != ARREST_OK;
    }
    /* a clock probe's answer before any record: its round trip bounds the clock estimate */
    if (r->time_pending && !arrest_link_busy(&r->link)) {
        arrest_msg_t m;
        memset(&m, 0, sizeof(m));
        m.id = (uint8_t)ARREST_MSG_TIME_RESP;
        m.u.time_resp = r->time_resp;
        if (send_msg(r, &m) == ARREST_OK) {
            r->time_pending = 0;
        }
    }
    if (r->xchg.state != (uint8_t)ARREST_XCHG_REPORT) {
        report_counters(r);
    }
    /* a finished exchange's RANGE_RESULT goes first (arrest_ranging_exchange_poll) */
    while (r->q_len > 0u && !arrest_link_busy(&r->link) &&
           r->xchg.state != (uint8_t)ARREST_XCHG_REPORT) {
        arrest_msg_t m;
        uint8_t buf[ARREST_PROTO_MAX];
        arrest_err_t n;
        memset(&m, 0, sizeof(m));
        m.id = (uint8_t)ARREST_MSG_RSSI;
        m.u.rssi = r->q[r->q_head];
        n = arrest_proto_encode(&m, buf, sizeof(buf));
        if (n > 0 && arrest_link_send(&r->link, buf, (size_t)n) != ARREST_OK) {
            break; /* link busy after all: next poll */
        }
        /* sent, or not encodable (dropped: it would block the queue) */
        r->q_head = (r->q_head + 1u) % ARREST_RADIO_QUEUE;
        r->q_len--;
        if (n > 0) {
            r->sent++;
        } else {
            r->queue_drops++;
        }
    }
}

/* ------------------------------------------------------------ messages from the controller */

static void deliver(void *user, const uint8_t *payload, uint16_t len)
{
    radio_t *r = user;
    arrest_msg_t m;
    if (arrest_proto_decode(payload, len, &m) != ARREST_OK) {
        r->bad_msgs++;
        return;
    }
    switch (m.id) {
    case ARREST_MSG_SWEEP_START:
        r->sweep_active = 1;
        r->sweep_id = m.u.sweep_start.sweep_id;
        r->sweep_t0_ms = ztimer_now(ZTIMER_MSEC);
        r->sweep_ms = m.u.sweep_start.duration_ms;
        r->counter = 0;
        break;
    case ARREST_MSG_SWEEP_STOP:
        if (r->sweep_active && m.u.sweep_stop.sweep_id == r->sweep_id) {
            r->sweep_active = 0;
            r->counter = 0;
        }
        break;
    case ARREST_MSG_TIME_REQ:
        /* stamped now, with the clock that stamps the records (arrest/clock.h); a newer probe
         * replaces an answer not yet sent */
        r->time_resp.seq = m.u.time_req.seq;
        r->time_resp.t_ctrl_ms = m.u.time_req.t_ctrl_ms;
        r->time_resp.t_radio_ms = ztimer_now(ZTIMER_MSEC);
        r->time_pending = 1;
        r->time_reqs++;
        break;
    case ARREST_MSG_RADIO_CFG:
    case ARREST_MSG_RANGE_REQ:
        if (arrest_ranging_exchange_handle(&r->xchg, &m) != ARREST_OK) {
            r->cfg_errors++;
        }
        break;
    case ARREST_MSG_STATUS:
        r->peer_reports++; /* the controller's counters: for a host tool in its place */
        break;
    case ARREST_MSG_CONFIG:
        /* a host tool on the link (arrest-record --config): the radio's keys are in force from
         * the next start */
        if (arrest_store_serve(&r->plat, &r->store, &r->store_gen, &m.u.config,
                               &r->config_answer) != ARREST_OK) {
            r->bad_msgs++;
        } else {
            r->config_pending = 1;
        }
        break;
    default:
        r->bad_msgs++; /* RSSI, RANGE_RESULT travel the other way */
        break;
    }
}

/* ------------------------------------------------------------------ radio packets */

static int from_leader(const radio_t *r, const gnrc_netif_hdr_t *hdr)
{
    return hdr->src_l2addr_len == sizeof(r->leader) &&
           memcmp(gnrc_netif_hdr_get_src_addr(hdr), r->leader, sizeof(r->leader)) == 0;
}

/* 1 if seq is new: after the last one, or more than 1000 behind it (the beacon restarted its
 * count); a repeat of the last one or of one of the 1000 before is a duplicate or a replay. */
static int beacon_is_new(radio_t *r, uint16_t seq)
{
    uint16_t back = (uint16_t)(r->last_seq - seq);
    if (r->have_seq && back < 1000u) {
        r->replays++;
        return 0;
    }
    return 1;
}

static int from_rangemote(const radio_t *r, const gnrc_netif_hdr_t *hdr)
{
    return hdr->src_l2addr_len == sizeof(r->rangemote) &&
           memcmp(gnrc_netif_hdr_get_src_addr(hdr), r->rangemote, sizeof(r->rangemote)) == 0;
}

static void radio_packet(radio_t *r, gnrc_pktsnip_t *pkt, uint32_t t_us)
{
    gnrc_pktsnip_t *nh = gnrc_pktsnip_search_type(pkt, GNRC_NETTYPE_NETIF);
    const uint8_t *p = pkt->data;
    size_t n = pkt->size;
    const gnrc_netif_hdr_t *hdr;
    if (nh == NULL) {
        return;
    }
    hdr = nh->data;
    if (r->xchg.state != (uint8_t)ARREST_XCHG_IDLE && from_rangemote(r, hdr)) {
        if (r->xchg.state == (uint8_t)ARREST_XCHG_WAIT_PING &&
            !(n == ARREST_RANGE_PKT_LEN && p[0] == ARREST_RANGE_PKT_RDY)) {
            /* after GO the RangeMote sends exactly one RF packet: its arrival is t_RF */
            r->rf_captures++;
            (void)arrest_ranging_exchange_rf(&r->xchg, t_us);
        } else {
            (void)arrest_ranging_exchange_radio(&r->xchg, p, n);
        }
        return;
    }
    /* beacons arrive only while the radio is on the beacons' channel (26, or whatever the
     * controller's RADIO_CFG chose as its tracking channel) */
    if (n == ARREST_RIOT_BEACON_LEN && p[0] == ARREST_RIOT_BEACON_MAGIC) {
        uint16_t seq = (uint16_t)(p[1] | (p[2] << 8));
        if (!from_leader(r, hdr)) {
            r->not_leader++;
            return;
        }
        if (!beacon_is_new(r, seq)) {
            return;
        }
        r->beacons++;
        queue_record(r, hdr, seq);
        return;
    }
    r->foreign++;
}

/* ------------------------------------------------------------------ main */

static void drain_uart(radio_t *r)
{
    uint8_t buf[32];
    int n;
    uart_notified = 0;
    while ((n = tsrb_get(&uart_rb, buf, sizeof(buf))) > 0) {
        (void)arrest_link_input(&r->link, buf, (size_t)n);
    }
}

/* An init failure: a defined safe state instead of a silent return. The radio MCU drives no
 * motor; it stops here with its error on stdio (native) and LED0 blinking at 2.5 Hz (boards),
 * and sends nothing, so the controller's link supervision stops the chassis. The watchdog is not
 * running yet: no reboot loop. */
static void halt(const char *why)
{
    printf("arrest_radio: halted: %s\n", why);
    for (;;) {
#ifdef LED0_TOGGLE
        LED0_TOGGLE;
#endif
        ztimer_sleep(ZTIMER_MSEC, 200);
    }
}

static void report(const radio_t *r)
{
    if (!ARREST_RADIO_REPORT) {
        return;
    }
    printf("arrest_radio: ch %u beacons %" PRIu32 " lost %" PRIu32 " queued %" PRIu32
           " qdrop %" PRIu32 " sent %" PRIu32 " acked %" PRIu32 " retries %" PRIu32
           " dropped %" PRIu32 " rx_msgs %" PRIu32 " ranging %" PRIu32 " (rf %" PRIu32
           " ping %" PRIu32 ") uart_ovr %" PRIu32 " not_leader %" PRIu32 " replays %" PRIu32
           " time_reqs %" PRIu32 " tx_ring_drops %" PRIu32 " tx_ring_max %u\n",
           (unsigned)r->channel, r->beacons, r->beacon_gaps, r->queued, r->queue_drops, r->sent,
           r->link.stats.tx_acked, r->link.stats.tx_retries, r->link.stats.tx_dropped,
           r->link.stats.rx_delivered, r->range_results, r->rf_captures, r->pings,
           (uint32_t)uart_overruns, r->not_leader, r->replays, r->time_reqs, radio_tx_drops(),
           radio_tx_high_water());
}

/* The stored configuration (periph_flashpage, radio_io.c): a valid record's tracking channel,
 * Leader and TrackBot addresses replace the compiled-in ones; an erased area keeps them; anything
 * else keeps them with a warning on stdio (native). The settings served over CONFIG start from
 * the ones in force, so that a SET of one key stores the others as they are. */
static void setup_store(radio_t *r)
{
    r->plat.flash_read = radio_flash_read;
    r->plat.flash_write = radio_flash_write;
    r->store_err = radio_flash_available() ? arrest_store_load(&r->plat, &r->store, &r->store_gen)
                                           : ARREST_ERR_EMPTY;
    if (r->store_err == ARREST_OK) {
        r->leader[0] = (uint8_t)(r->store.leader_addr >> 8);
        r->leader[1] = (uint8_t)(r->store.leader_addr & 0xFFu);
        return;
    }
    if (r->store_err != ARREST_ERR_EMPTY && ARREST_RADIO_REPORT) {
        printf("arrest_radio: warning: stored configuration unusable (%s): compiled-in defaults\n",
               arrest_strerror(r->store_err));
    }
    {
        uint8_t a[GNRC_NETIF_L2ADDR_MAXLEN];
        (void)arrest_store_default(&r->store);
        r->store.channel = ARREST_CHANNEL_TRACKING;
        r->store.leader_addr = (uint16_t)((r->leader[0] << 8) | r->leader[1]);
        if (gnrc_netif_addr_from_str(ARREST_RIOT_TRACKBOT_ADDR, a) != 2) {
            halt("TRACKBOT_ADDR is not a short address");
        }
        r->store.trackbot_addr = (uint16_t)((a[0] << 8) | a[1]);
    }
}

int main(void)
{
    radio_t *r = &app;
    gnrc_netreg_entry_t reg;
    uint32_t t_report;
    arrest_err_t err;

    main_pid = thread_getpid();
    msg_init_queue(main_queue, MAIN_QUEUE);
    memset(r, 0, sizeof(*r));

    r->netif = arrest_riot_netif();
    if (r->netif == NULL) {
        halt("no 802.15.4 interface");
    }
    {
        uint8_t a[GNRC_NETIF_L2ADDR_MAXLEN];
        if (gnrc_netif_addr_from_str(ARREST_RIOT_RANGEMOTE_ADDR, a) != sizeof(r->rangemote)) {
            halt("RANGEMOTE_ADDR is not a short address");
        }
        memcpy(r->rangemote, a, sizeof(r->rangemote));
        if (gnrc_netif_addr_from_str(ARREST_RIOT_LEADER_ADDR, a) != sizeof(r->leader)) {
            halt("LEADER_ADDR is not a short address");
        }
        memcpy(r->leader, a, sizeof(r->leader));
    }
    setup_store(r);
    {
        /* "hh:hh" without the printf family (it would take ~3 KB of the board's flash) */
        static const char hex[] = "0123456789abcdef";
        uint16_t v = r->store.trackbot_addr;
        char own[6] = { hex[(v >> 12) & 0xFu], hex[(v >> 8) & 0xFu], ':', hex[(v >> 4) & 0xFu],
                        hex[v & 0xFu], '\0' };
        if (arrest_riot_set_short_addr(r->netif, own) != ARREST_OK) {
            halt("cannot set TRACKBOT_ADDR");
        }
    }

    r->plat.user = r;
    r->plat.clock_ms = plat_clock_ms;
    r->plat.uart_write = plat_uart_write;
    r->plat.radio_channel = plat_radio_channel;
    r->plat.radio_power = plat_radio_power;
    r->plat.radio_send = plat_radio_send;

    if (plat_radio_channel(r, r->store.channel) != ARREST_OK) {
        halt("cannot tune to the tracking channel");
    }
    (void)plat_radio_power(r, ARREST_RADIO_POWER_DBM); /* socket_zep has no transmit power */

    {
        /* the link's boot nonce: a new session on every boot, so that the controller does not
         * take the first frame after a reset for a retransmission (docs/firmware.md) */
        arrest_link_config_t lcfg = ARREST_LINK_CONFIG_INIT;
        hwrng_read(&lcfg.boot_nonce, sizeof(lcfg.boot_nonce));
        err = arrest_link_init(&r->link, &lcfg, &r->plat, deliver, r);
    }
    if (err == ARREST_OK) {
        err = arrest_ranging_exchange_init(&r->xchg, NULL, &r->plat, send_msg, r);
    }
    if (err == ARREST_OK) {
        err = arrest_counter_report_init(&r->counters, ARREST_RADIO_COUNTER_MS);
    }
    if (err != ARREST_OK) {
        halt(arrest_strerror(err));
    }
    if (uart_init(UART_DEV(ARREST_RADIO_UART), ARREST_RADIO_BAUD, uart_rx_cb, NULL) != UART_OK) {
        halt("cannot open the UART (native: start with -c <tty>)");
    }
    if (radio_tx_start(UART_DEV(ARREST_RADIO_UART)) != 0) {
        halt("cannot start the UART transmit thread");
    }
#ifdef ARREST_RADIO_US_PIN
    if (gpio_init_int(ARREST_RADIO_US_PIN, GPIO_IN, ARREST_RADIO_US_FLANK, ultrasound_cb, NULL) !=
        0) {
        halt("cannot arm the ultrasound input");
    }
#endif

    gnrc_netreg_entry_init_pid(&reg, GNRC_NETREG_DEMUX_CTX_ALL, main_pid);
    gnrc_netreg_register(GNRC_NETTYPE_UNDEF, &reg);

    /* tell the controller we (re)started (the link starts a new session with this frame) */
    {
        arrest_msg_t hello;
        memset(&hello, 0, sizeof(hello));
        hello.id = (uint8_t)ARREST_MSG_STATUS;
        hello.u.status.source = ARREST_STATUS_SRC_APP;
        hello.u.status.state = 1u;
        hello.u.status.value = ARREST_PROTO_VERSION;
        (void)send_msg(r, &hello);
    }
    if (ARREST_RADIO_REPORT) {
        printf("arrest_radio: %s on channel %u, UART %d at %d baud\n", ARREST_RIOT_TRACKBOT_ADDR,
               (unsigned)r->channel, ARREST_RADIO_UART, ARREST_RADIO_BAUD);
    }

    t_report = ztimer_now(ZTIMER_MSEC);
#ifdef MODULE_PERIPH_WDT
    /* fed by this loop only (it turns at least every ARREST_RADIO_POLL_MS): a hang resets the
     * MCU; the CC2538's intervals are 1.9, 15.6, 250 and 1000 ms, RIOT picks the one <= max */
    wdt_setup_reboot(0, ARREST_RADIO_WDT_MS);
    wdt_start();
#endif
    for (;;) {
        msg_t m;
#ifdef MODULE_PERIPH_WDT
        wdt_kick();
#endif
        if (ztimer_msg_receive_timeout(ZTIMER_MSEC, &m, ARREST_RADIO_POLL_MS) >= 0) {
            switch (m.type) {
            case GNRC_NETAPI_MSG_TYPE_RCV: {
                uint32_t t_us = ztimer_now(ZTIMER_USEC);
                radio_packet(r, m.content.ptr, t_us);
                gnrc_pktbuf_release(m.content.ptr);
                break;
            }
            case GNRC_NETAPI_MSG_TYPE_SND:
                gnrc_pktbuf_release(m.content.ptr); /* nobody sends through us */
                break;
            case MSG_ULTRASOUND:
                r->pings++;
                (void)arrest_ranging_exchange_ultrasound(&r->xchg, m.content.value);
                break;
            default:
                break; /* MSG_UART_RX: drained below */
            }
        }
        drain_uart(r);
        if (arrest_link_poll(&r->link) == ARREST_ERR_TIMEOUT) {
            r->link_drops++;
        }
        if (arrest_ranging_exchange_poll(&r->xchg) == 1) {
            r->range_results++;
        }
        flush_records(r);
        if ((uint32_t)(ztimer_now(ZTIMER_MSEC) - t_report) >= 1000u) {
            t_report += 1000u;
            report(r);
        }
    }
    return 0;
}
