/*
 * LCM udpm receiving socket (lcm_sock.h).
 * ip_mreq is not POSIX: glibc declares it with _DEFAULT_SOURCE.
 */
#define _DEFAULT_SOURCE
#include "lcm_sock.h"

#include <arpa/inet.h>
#include <errno.h>
#include <netinet/in.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#include "csv.h"

/* One "name=value" option of the URL's query, value in [lo, hi]. */
static int url_opt(lcms_url_t *u, const char *opt, size_t len, char *why, size_t n)
{
    char buf[64];
    const char *eq;
    long *dst;
    long hi;
    if (len >= sizeof(buf)) {
        snprintf(why, n, "LCM URL option too long");
        return -1;
    }
    memcpy(buf, opt, len);
    buf[len] = '\0';
    eq = strchr(buf, '=');
    if (eq == NULL) {
        snprintf(why, n, "LCM URL option '%s' has no value", buf);
        return -1;
    }
    if ((size_t)(eq - buf) == 3 && strncmp(buf, "ttl", 3) == 0) {
        dst = &u->ttl;
        hi = 255;
    } else if ((size_t)(eq - buf) == 13 && strncmp(buf, "recv_buf_size", 13) == 0) {
        dst = &u->recv_buf_size;
        hi = 1L << 30;
    } else {
        snprintf(why, n, "LCM URL option '%s' is not ttl or recv_buf_size", buf);
        return -1;
    }
    if (csv_parse_long(eq + 1, 0, hi, dst) != 0) {
        snprintf(why, n, "LCM URL option '%s': not an integer in 0..%ld", buf, hi);
        return -1;
    }
    return 0;
}

static int url_addr(lcms_url_t *u, const char *s, size_t len, char *why, size_t n)
{
    char buf[64];
    const char *colon;
    struct in_addr a;
    long port;
    if (len >= sizeof(buf)) {
        snprintf(why, n, "LCM URL address too long");
        return -1;
    }
    memcpy(buf, s, len);
    buf[len] = '\0';
    colon = strrchr(buf, ':');
    if (colon == NULL || csv_parse_long(colon + 1, 1, 65535, &port) != 0) {
        snprintf(why, n, "LCM URL '%s': expected ADDRESS:PORT (port 1..65535)", buf);
        return -1;
    }
    buf[colon - buf] = '\0';
    if (inet_pton(AF_INET, buf, &a) != 1 || (ntohl(a.s_addr) >> 28) != 0xEu) {
        snprintf(why, n, "LCM URL address '%s' is not an IPv4 multicast group (224.0.0.0/4)",
                 buf);
        return -1;
    }
    u->group = ntohl(a.s_addr);
    u->port = (uint16_t)port;
    return 0;
}

int lcms_url_parse(const char *url, lcms_url_t *u, char *why, size_t n)
{
    const char *p, *q;
    if (url == NULL) {
        url = getenv("LCM_DEFAULT_URL");
    }
    if (url == NULL || url[0] == '\0') {
        url = LCMS_URL_DEFAULT;
    }
    memset(u, 0, sizeof(*u));
    if (strncmp(url, "udpm://", 7) != 0) {
        snprintf(why, n, "LCM URL '%s': arrest-listen receives udpm:// only (an event log: "
                 "--lcm-log-read FILE)", url);
        return -1;
    }
    p = url + 7;
    q = strchr(p, '?');
    if (url_addr(u, p, q != NULL ? (size_t)(q - p) : strlen(p), why, n) != 0) {
        return -1;
    }
    while (q != NULL) {
        const char *next = strchr(q + 1, '&');
        size_t len = next != NULL ? (size_t)(next - q - 1) : strlen(q + 1);
        if (url_opt(u, q + 1, len, why, n) != 0) {
            return -1;
        }
        q = next;
    }
    return 0;
}

int lcms_open(const lcms_url_t *u, char *why, size_t n)
{
    struct sockaddr_in sa;
    struct ip_mreq mr;
    int one = 1;
    int fd = socket(AF_INET, SOCK_DGRAM, 0);
    if (fd < 0) {
        snprintf(why, n, "socket: %s", strerror(errno));
        return -1;
    }
    memset(&sa, 0, sizeof(sa));
    sa.sin_family = AF_INET;
    sa.sin_addr.s_addr = htonl(INADDR_ANY);
    sa.sin_port = htons(u->port);
    memset(&mr, 0, sizeof(mr));
    mr.imr_multiaddr.s_addr = htonl(u->group);
    mr.imr_interface.s_addr = htonl(INADDR_ANY);
    /* SO_REUSEADDR as liblcm: several receivers (lcm-logger, other listeners) share the port */
    if (setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one)) != 0 ||
        bind(fd, (struct sockaddr *)&sa, sizeof(sa)) != 0 ||
        setsockopt(fd, IPPROTO_IP, IP_ADD_MEMBERSHIP, &mr, sizeof(mr)) != 0) {
        snprintf(why, n, "cannot receive on %s port %u: %s (is there a multicast route? run in "
                 "a private network namespace, test/cli/netns.sh)",
                 inet_ntoa(mr.imr_multiaddr), (unsigned)u->port, strerror(errno));
        close(fd);
        return -1;
    }
    if (u->recv_buf_size > 0) {
        int sz = (int)u->recv_buf_size; /* the kernel caps it at net.core.rmem_max */
        (void)setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &sz, sizeof(sz));
    }
    return fd;
}

long lcms_recv(int fd, uint8_t *buf, size_t cap, uint64_t *sender, char *why, size_t n)
{
    struct sockaddr_in from;
    socklen_t fl = sizeof(from);
    ssize_t got;
    memset(&from, 0, sizeof(from));
    got = recvfrom(fd, buf, cap, MSG_DONTWAIT | MSG_TRUNC, (struct sockaddr *)&from, &fl);
    if (got < 0) {
        if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) {
            return LCMS_NONE;
        }
        snprintf(why, n, "recvfrom: %s", strerror(errno));
        return -1;
    }
    *sender = (uint64_t)ntohl(from.sin_addr.s_addr) << 16 | ntohs(from.sin_port);
    if ((size_t)got > cap) {
        return LCMS_TRUNCATED;
    }
    return (long)got;
}

int lcms_wait(int fd, int timeout_ms)
{
    struct pollfd p;
    int rc;
    p.fd = fd;
    p.events = POLLIN;
    p.revents = 0;
    rc = poll(&p, 1, timeout_ms);
    return rc < 0 ? -1 : rc > 0;
}
