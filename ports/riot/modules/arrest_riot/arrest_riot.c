/*
 * RIOT glue shared by the beacon and radio applications (see arrest_riot.h).
 */
#include "arrest_riot.h"

#include "net/gnrc.h"
#include "net/gnrc/netapi.h"
#include "net/gnrc/netif/hdr.h"
#include "net/netopt.h"

gnrc_netif_t *arrest_riot_netif(void)
{
    return gnrc_netif_iter(NULL);
}

arrest_err_t arrest_riot_set_channel(gnrc_netif_t *netif, uint8_t channel)
{
    uint16_t ch = channel;
    if (channel < 11u || channel > 26u) {
        return ARREST_ERR_RANGE;
    }
    if (netif == NULL ||
        gnrc_netapi_set(netif->pid, NETOPT_CHANNEL, 0, &ch, sizeof(ch)) < 0) {
        return ARREST_ERR_STATE;
    }
    return ARREST_OK;
}

arrest_err_t arrest_riot_set_power(gnrc_netif_t *netif, int8_t dbm)
{
    int16_t p = dbm;
    if (netif == NULL || gnrc_netapi_set(netif->pid, NETOPT_TX_POWER, 0, &p, sizeof(p)) < 0) {
        return ARREST_ERR_STATE;
    }
    return ARREST_OK;
}

arrest_err_t arrest_riot_set_short_addr(gnrc_netif_t *netif, const char *addr)
{
    uint8_t a[GNRC_NETIF_L2ADDR_MAXLEN];
    size_t n = gnrc_netif_addr_from_str(addr, a);
    if (n != 2u) {
        return ARREST_ERR_PARAM;
    }
    if (netif == NULL || gnrc_netapi_set(netif->pid, NETOPT_ADDRESS, 0, a, n) < 0) {
        return ARREST_ERR_STATE;
    }
    return ARREST_OK;
}

arrest_err_t arrest_riot_set_ack_req(gnrc_netif_t *netif, int on)
{
    netopt_enable_t e = on ? NETOPT_ENABLE : NETOPT_DISABLE;
    if (netif == NULL || gnrc_netapi_set(netif->pid, NETOPT_ACK_REQ, 0, &e, sizeof(e)) < 0) {
        return ARREST_ERR_STATE;
    }
    return ARREST_OK;
}

arrest_err_t arrest_riot_send(gnrc_netif_t *netif, const uint8_t *dst, size_t dst_len,
                              const uint8_t *payload, size_t len)
{
    gnrc_pktsnip_t *pkt;
    gnrc_pktsnip_t *hdr;
    if (netif == NULL) {
        return ARREST_ERR_STATE;
    }
    pkt = gnrc_pktbuf_add(NULL, payload, len, GNRC_NETTYPE_UNDEF);
    if (pkt == NULL) {
        return ARREST_ERR_NOSPACE;
    }
    hdr = gnrc_netif_hdr_build(NULL, 0, dst, (uint8_t)dst_len);
    if (hdr == NULL) {
        gnrc_pktbuf_release(pkt);
        return ARREST_ERR_NOSPACE;
    }
    pkt = gnrc_pkt_prepend(pkt, hdr);
    /* a refused packet (interface queue full) stays ours to release */
    if (gnrc_netif_send(netif, pkt) < 1) {
        gnrc_pktbuf_release(pkt);
        return ARREST_ERR_STATE;
    }
    return ARREST_OK;
}
