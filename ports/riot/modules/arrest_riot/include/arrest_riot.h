/*
 * RIOT glue shared by the ARREST beacon (Leader) and radio (TrackBot) applications: the 802.15.4
 * settings of the prototype (Section VI-A: channel 26 at 7 dBm for the beacons, channel 25 for
 * ranging) applied through GNRC's netapi, raw link-layer sends, and the beacon format.
 *
 * Nothing here is ARREST logic: the radio application fills libarrest's arrest_platform_t with
 * these helpers and leaves framing, the link, the messages and the ranging exchange to the
 * library.
 */
#ifndef ARREST_RIOT_H
#define ARREST_RIOT_H

#include <stddef.h>
#include <stdint.h>

#include "net/gnrc/netif.h"

#include "arrest/types.h"

#ifdef __cplusplus
extern "C" {
#endif

/** TrackBot's 802.15.4 short address, RIOT's l2 string form (make variable TRACKBOT_ADDR). */
#ifndef ARREST_RIOT_TRACKBOT_ADDR
#define ARREST_RIOT_TRACKBOT_ADDR "54:42"
#endif
/** The Leader's beacon short address (make variable LEADER_ADDR): the only source the radio
 *  application takes beacons from. */
#ifndef ARREST_RIOT_LEADER_ADDR
#define ARREST_RIOT_LEADER_ADDR "4c:45"
#endif
/** The Leader's RangeMote short address, for the TDoA exchange (make variable RANGEMOTE_ADDR). */
#ifndef ARREST_RIOT_RANGEMOTE_ADDR
#define ARREST_RIOT_RANGEMOTE_ADDR "52:4d"
#endif

/** First byte of a beacon (the prototype's beaconer sent this single byte). */
#define ARREST_RIOT_BEACON_MAGIC 0xAAu
/** Beacon payload: magic, then a 16-bit little-endian sequence number (gaps = lost beacons). */
#define ARREST_RIOT_BEACON_LEN 3u

/** @brief The 802.15.4 interface (the first GNRC interface), or NULL. */
gnrc_netif_t *arrest_riot_netif(void);

/** @brief Tune to an 802.15.4 channel, 11..26. @return ARREST_OK, ARREST_ERR_RANGE, or
 *         ARREST_ERR_STATE when the driver refuses it */
arrest_err_t arrest_riot_set_channel(gnrc_netif_t *netif, uint8_t channel);

/** @brief Transmit power, dBm (the CC2538 reaches 7). @return ARREST_OK, ARREST_ERR_STATE */
arrest_err_t arrest_riot_set_power(gnrc_netif_t *netif, int8_t dbm);

/** @brief Set the interface's short address from its string form ("54:42").
 *  @return ARREST_OK, ARREST_ERR_PARAM (not a 2-byte address), ARREST_ERR_STATE */
arrest_err_t arrest_riot_set_short_addr(gnrc_netif_t *netif, const char *addr);

/** @brief Link-layer acknowledgement requests on unicast frames on (1) or off (0).
 *  @return ARREST_OK, ARREST_ERR_STATE */
arrest_err_t arrest_riot_set_ack_req(gnrc_netif_t *netif, int on);

/**
 * @brief Send one raw 802.15.4 frame (no network layer) to a link-layer address.
 * @param[in] dst     destination address bytes (a short address: 2 bytes)
 * @param[in] payload len bytes, copied into the packet buffer
 * @return ARREST_OK; ARREST_ERR_NOSPACE (packet buffer full); ARREST_ERR_STATE (the interface
 *         did not take it)
 */
arrest_err_t arrest_riot_send(gnrc_netif_t *netif, const uint8_t *dst, size_t dst_len,
                              const uint8_t *payload, size_t len);

#ifdef __cplusplus
}
#endif

#endif /* ARREST_RIOT_H */
