/*
 * ARREST Leader beacon (Section VI-A, "The Leader node is currently implemented as an OpenMote
 * transmitting beacons with the standard omnidirectional antenna and a transmit power of 7 dBm
 * ... capable of transmitting 200 packets/second"): raw 802.15.4 frames on channel 26, unicast
 * to the TrackBot's short address (unicast, not broadcast, kept other devices' traffic out of
 * the TrackBot's samples: Section X-C, "Missing Samples").
 *
 * Payload (arrest_riot.h): 0xAA, sequence number (u16, little-endian). Once a second the
 * beacon prints how many frames it sent and how many the interface refused.
 */
#include <inttypes.h>
#include <stdio.h>

#include "msg.h"
#include "net/gnrc/netif.h"
#include "ztimer.h"

#include "arrest_riot.h"

#ifndef ARREST_BEACON_RATE
#define ARREST_BEACON_RATE 200
#endif
#ifndef ARREST_BEACON_CHANNEL
#define ARREST_BEACON_CHANNEL 26
#endif
#ifndef ARREST_BEACON_POWER
#define ARREST_BEACON_POWER 7
#endif
#ifndef ARREST_BEACON_ACK_REQ
#define ARREST_BEACON_ACK_REQ 0
#endif

#if ARREST_BEACON_RATE < 1 || ARREST_BEACON_RATE > 1000
#error "BEACON_RATE must be within 1..1000 packets/s"
#endif

#define PERIOD_US (1000000u / (uint32_t)ARREST_BEACON_RATE)

static msg_t queue[8];

int main(void)
{
    gnrc_netif_t *netif = arrest_riot_netif();
    uint8_t dst[GNRC_NETIF_L2ADDR_MAXLEN];
    size_t dst_len = gnrc_netif_addr_from_str(ARREST_RIOT_TRACKBOT_ADDR, dst);
    uint32_t sent = 0, refused = 0, last_sent = 0, last_refused = 0;
    uint16_t seq = 0;
    uint32_t wake, t_report;

    msg_init_queue(queue, 8);
    if (netif == NULL || dst_len != 2u) {
        printf("arrest_beacon: %s\n", netif == NULL ? "no 802.15.4 interface"
                                                    : "TRACKBOT_ADDR is not a short address");
        return 1;
    }
    /* the radio application takes beacons from this source address only */
    if (arrest_riot_set_short_addr(netif, ARREST_RIOT_LEADER_ADDR) != ARREST_OK) {
        printf("arrest_beacon: cannot set LEADER_ADDR %s\n", ARREST_RIOT_LEADER_ADDR);
        return 1;
    }
    if (arrest_riot_set_channel(netif, ARREST_BEACON_CHANNEL) != ARREST_OK) {
        printf("arrest_beacon: cannot tune to channel %d\n", ARREST_BEACON_CHANNEL);
        return 1;
    }
    /* not every driver takes 7 dBm (socket_zep has no power): report and carry on */
    if (arrest_riot_set_power(netif, ARREST_BEACON_POWER) != ARREST_OK) {
        printf("arrest_beacon: transmit power %d dBm not set\n", ARREST_BEACON_POWER);
    }
    if (arrest_riot_set_ack_req(netif, ARREST_BEACON_ACK_REQ) != ARREST_OK) {
        printf("arrest_beacon: ACK request setting refused\n");
    }
    printf("arrest_beacon: channel %d, %d dBm, %d packets/s to %s\n", ARREST_BEACON_CHANNEL,
           ARREST_BEACON_POWER, ARREST_BEACON_RATE, ARREST_RIOT_TRACKBOT_ADDR);

    wake = ztimer_now(ZTIMER_USEC);
    t_report = ztimer_now(ZTIMER_MSEC);
    for (;;) {
        uint8_t payload[ARREST_RIOT_BEACON_LEN];
        payload[0] = ARREST_RIOT_BEACON_MAGIC;
        payload[1] = (uint8_t)(seq & 0xFFu);
        payload[2] = (uint8_t)(seq >> 8);
        if (arrest_riot_send(netif, dst, dst_len, payload, sizeof(payload)) == ARREST_OK) {
            sent++;
        } else {
            refused++;
        }
        seq++;
        /* anchored to the first wake-up: a late send does not shift the following ones */
        ztimer_periodic_wakeup(ZTIMER_USEC, &wake, PERIOD_US);
        if ((uint32_t)(ztimer_now(ZTIMER_MSEC) - t_report) >= 1000u) {
            t_report += 1000u;
            printf("arrest_beacon: sent %" PRIu32 " (+%" PRIu32 "/s), refused %" PRIu32
                   " (+%" PRIu32 ")\n", sent, sent - last_sent, refused, refused - last_refused);
            last_sent = sent;
            last_refused = refused;
        }
    }
    return 0;
}
