/*
 * The receiving socket of LCM's udpm provider (POSIX sockets), for arrest-listen --lcm: parses
 * an LCM URL, joins the multicast group and hands each datagram to lcm_wire.h's receiver.
 * Host tools only.
 */
#ifndef ARREST_CLI_LCM_SOCK_H
#define ARREST_CLI_LCM_SOCK_H

#include <stddef.h>
#include <stdint.h>

#define LCMS_URL_DEFAULT "udpm://239.255.76.67:7667?ttl=0"

/** What an LCM udpm URL asks for. */
typedef struct {
    uint32_t group;         /**< IPv4 multicast group, host order */
    uint16_t port;
    long ttl;               /**< accepted and unused: a receiver sends nothing */
    long recv_buf_size;     /**< SO_RCVBUF to ask for; 0: the system's default */
} lcms_url_t;

/**
 * Parse "udpm://A.B.C.D:PORT[?opt=val&...]" (options ttl, recv_buf_size; LCM's names). NULL:
 * $LCM_DEFAULT_URL, else LCMS_URL_DEFAULT. Returns 0, or -1 with why (one line).
 */
int lcms_url_parse(const char *url, lcms_url_t *u, char *why, size_t n);

/** Open, bind and join: the socket, or -1 with why. */
int lcms_open(const lcms_url_t *u, char *why, size_t n);

/**
 * Receive one datagram without waiting into buf[0..cap). Returns its length (>= 0), LCMS_NONE
 * when none is waiting, -1 on an error (why), LCMS_TRUNCATED for a datagram longer than cap
 * (dropped). *sender: source address and port as one key.
 */
#define LCMS_TRUNCATED (-2)
#define LCMS_NONE (-3)
long lcms_recv(int fd, uint8_t *buf, size_t cap, uint64_t *sender, char *why, size_t n);

/** Wait up to timeout_ms for a datagram: 1 readable, 0 timeout, -1 error (EINTR included). */
int lcms_wait(int fd, int timeout_ms);

#endif /* ARREST_CLI_LCM_SOCK_H */
