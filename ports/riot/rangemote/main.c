/*
 * The Leader's RangeMote, RF side (Section IX-B): on channel 25, answers REQ [0x51, session] with
 * RDY [0x52, session], and GO [0x53, session], after a short pause, with one RF packet
 * [0x54, session] followed at once by the ultrasound ping (a trigger pulse on PING_PIN). Without
 * a ping pin, e.g. on native, no ping goes out and the TrackBot's exchange ends NO_PING, which is
 * what it must do without a ping.
 * The packet layout is the one libarrest's exchange sends and expects (arrest/ranging.h).
 */
#include <stdio.h>
#include <string.h>

#include "msg.h"
#include "net/gnrc.h"
#include "net/gnrc/netif.h"
#include "net/gnrc/netif/hdr.h"
#include "net/gnrc/netreg.h"
#include "thread.h"
#include "ztimer.h"
#ifdef ARREST_RANGEMOTE_PING_PIN
#include "periph/gpio.h"
#endif

#include "arrest/ranging.h"

#include "arrest_riot.h"

/** Type byte of the RF packet sent on GO (any packet but RDY counts as t_RF at the TrackBot). */
#define PKT_RF 0x54u

/** Pause between receiving GO and sending the RF packet and the ping, us: the TrackBot's radio
 *  is still busy with GO's link-layer ACK for a moment and would miss an immediate packet. The
 *  ping follows the RF packet, so the pause is not part of the TDoA. */
#ifndef ARREST_RANGEMOTE_GO_DELAY_US
#define ARREST_RANGEMOTE_GO_DELAY_US 5000
#endif

static msg_t queue[16];

int main(void)
{
    gnrc_netif_t *netif = arrest_riot_netif();
    gnrc_netreg_entry_t reg;
    uint8_t peer[GNRC_NETIF_L2ADDR_MAXLEN];
    size_t peer_len = gnrc_netif_addr_from_str(ARREST_RIOT_TRACKBOT_ADDR, peer);
    unsigned reqs = 0, gos = 0;

    msg_init_queue(queue, 16);
    if (netif == NULL || peer_len != 2u ||
        arrest_riot_set_short_addr(netif, ARREST_RIOT_RANGEMOTE_ADDR) != ARREST_OK ||
        arrest_riot_set_channel(netif, ARREST_CHANNEL_RANGING) != ARREST_OK) {
        puts("arrest_rangemote: interface setup failed");
        return 1;
    }
    (void)arrest_riot_set_power(netif, ARREST_RADIO_POWER_DBM);
#ifdef ARREST_RANGEMOTE_PING_PIN
    gpio_init(ARREST_RANGEMOTE_PING_PIN, GPIO_OUT);
    gpio_clear(ARREST_RANGEMOTE_PING_PIN);
#endif
    gnrc_netreg_entry_init_pid(&reg, GNRC_NETREG_DEMUX_CTX_ALL, thread_getpid());
    gnrc_netreg_register(GNRC_NETTYPE_UNDEF, &reg);
    printf("arrest_rangemote: %s on channel %u, peer %s\n", ARREST_RIOT_RANGEMOTE_ADDR,
           (unsigned)ARREST_CHANNEL_RANGING, ARREST_RIOT_TRACKBOT_ADDR);

    for (;;) {
        msg_t m;
        gnrc_pktsnip_t *pkt;
        uint8_t p[ARREST_RANGE_PKT_LEN];
        msg_receive(&m);
        if (m.type != GNRC_NETAPI_MSG_TYPE_RCV) {
            continue;
        }
        pkt = m.content.ptr;
        if (pkt->size != ARREST_RANGE_PKT_LEN) {
            gnrc_pktbuf_release(pkt);
            continue;
        }
        memcpy(p, pkt->data, sizeof(p));
        gnrc_pktbuf_release(pkt);
        if (p[0] == ARREST_RANGE_PKT_REQ) {
            uint8_t rdy[ARREST_RANGE_PKT_LEN] = { ARREST_RANGE_PKT_RDY, p[1] };
            reqs++;
            (void)arrest_riot_send(netif, peer, peer_len, rdy, sizeof(rdy));
        } else if (p[0] == ARREST_RANGE_PKT_GO) {
            uint8_t rf[ARREST_RANGE_PKT_LEN] = { PKT_RF, p[1] };
            gos++;
            ztimer_sleep(ZTIMER_USEC, ARREST_RANGEMOTE_GO_DELAY_US);
            (void)arrest_riot_send(netif, peer, peer_len, rf, sizeof(rf));
#ifdef ARREST_RANGEMOTE_PING_PIN
            gpio_set(ARREST_RANGEMOTE_PING_PIN);
            ztimer_sleep(ZTIMER_USEC, ARREST_RANGEMOTE_PING_US);
            gpio_clear(ARREST_RANGEMOTE_PING_PIN);
#endif
            printf("arrest_rangemote: session %u: REQs %u, GOs %u\n", (unsigned)p[1], reqs, gos);
        }
    }
    return 0;
}
