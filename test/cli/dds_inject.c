/*
 * dds_inject: a hostile or mistaken DDS participant for the DDS Security tests
 * (test/cli/test_security.sh): it writes Estimate samples whose robot_id need not be the robot
 * its writer's partition (and permissions) name.
 *
 * Usage: dds_inject DIR|- PARTITION_ROBOT ROBOT_ID N
 *   DIR       --dds-security directory (scripts/dds-pki.sh), or - for none
 *   writes N Estimates with robot_id ROBOT_ID and sweep ids 1000.. from a writer in partition
 *   robot_PARTITION_ROBOT (with security; without, the default partition), after waiting up to
 *   5 s for a matched reader; exit 0 if the writer could be created (whether or not anything
 *   matched), 1 if DDS refused it (e.g. by the permissions). Only inside test/cli/netns.sh.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "publish.h"

int main(int argc, char **argv)
{
    publish_opts_t o;
    publish_estimate_t m;
    char err[512];
    void *h;
    long i, n, matched;
    if (argc != 5) {
        fprintf(stderr, "usage: dds_inject DIR|- PARTITION_ROBOT ROBOT_ID N\n");
        return 2;
    }
    publish_opts_init(&o, 0);
    o.dds = 1;
    o.dds_depth = 0;
    o.dds_security = strcmp(argv[1], "-") == 0 ? NULL : argv[1];
    o.robot_id = atol(argv[2]);
    n = atol(argv[4]);
    h = publish_dds_open(&o, err, sizeof(err));
    if (h == NULL) {
        fprintf(stderr, "dds_inject: %s\n", err);
        return 1;
    }
    matched = publish_dds_wait_readers(h, 1, 5.0);
    memset(&m, 0, sizeof(m));
    m.robot_id = (int32_t)atol(argv[3]);
    for (i = 0; i < n; i++) {
        m.sweep_id = 1000 + i;
        m.t_s = (double)i;
        m.d_post_m = 12345.678;
        if (publish_dds_estimate(h, &m, err, sizeof(err)) != 0) {
            fprintf(stderr, "dds_inject: %s\n", err);
            break;
        }
    }
    publish_dds_close(h, 5.0, 0.5, err, sizeof(err));
    fprintf(stderr, "dds_inject: %ld written, %ld reader(s) matched\n", i, matched);
    return 0;
}
