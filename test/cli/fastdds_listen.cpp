// fastdds_listen: an Estimate subscriber built on Fast DDS with the C++ types fastddsgen
// generates from msg/arrest.idl and msg/arrest_msgs.idl: the interoperability test of
// test/cli/test_fastdds.sh. It prints every estimate as arrest-replay prints its CSV rows (no
// header), so that the two can be compared byte for byte.
//
// Usage: fastdds_listen dds|ros2 COUNT TIMEOUT_S PREC
//   dds   topic ArrestEstimate, type arrest::msg::Estimate (keyed)
//   ros2  topic rt/arrest/estimate, type arrest_msgs::msg::dds_::Estimate_
//   stops after COUNT estimates (exit 0) or TIMEOUT_S seconds (exit 1); PREC: digits of the
//   build's real type (9 float, 17 double). Reader: reliable, keep-all. Only inside
//   test/cli/netns.sh.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <thread>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "arrestPubSubTypes.h"
#include "arrest_msgsPubSubTypes.h"

using namespace eprosima::fastdds::dds;

static void real(double v, int prec)
{
    std::printf(",%.*g", prec, v);
}

static void opt(double v)
{
    if (std::isnan(v)) {
        std::printf(",");
    } else {
        std::printf(",%.9g", v);
    }
}

// One CSV row as arrest-replay writes it (cli/common/replay_out.c).
template <typename E> static void print_row(const E &e, int prec)
{
    std::printf("%lld,%.9g,%ld", static_cast<long long>(e.sweep_id()), e.t_s(),
                static_cast<long>(e.n_valid()));
    real(e.d_obs_m(), prec);
    real(e.aoa_obs_deg(), prec);
    real(e.d_post_m(), prec);
    real(e.theta_post_deg(), prec);
    real(e.v_rel_post_mps(), prec);
    real(e.v_l_est_mps(), prec);
    real(e.turn_deg(), prec);
    real(e.v_f_cmd_mps(), prec);
    std::printf(",%ld", static_cast<long>(e.n_clusters()));
    real(e.mean_cluster_deg(), prec);
    real(e.mean_gap_deg(), prec);
    real(e.contrast(), prec);
    real(e.margin(), prec);
    std::printf(",%ld,%ld", static_cast<long>(static_cast<unsigned>(e.flags())),
                static_cast<long>(e.obs_err()));
    if (e.has_truth()) {
        opt(e.err_d_m());
        opt(e.err_aoa_deg());
        opt(e.err_v_l_mps());
    }
    std::printf("\n");
}

template <typename E>
static long receive(DataReader *r, long count, double timeout_s, int prec)
{
    auto end = std::chrono::steady_clock::now() +
               std::chrono::milliseconds(static_cast<long>(timeout_s * 1000));
    long got = 0;
    E e;
    SampleInfo info;
    while (got < count && std::chrono::steady_clock::now() < end) {
        if (r->take_next_sample(&e, &info) == ReturnCode_t::RETCODE_OK) {
            if (info.valid_data) {
                print_row(e, prec);
                got++;
            }
        } else {
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
        }
    }
    return got;
}

int main(int argc, char **argv)
{
    if (argc != 5 || (std::strcmp(argv[1], "dds") != 0 && std::strcmp(argv[1], "ros2") != 0)) {
        std::fprintf(stderr, "usage: fastdds_listen dds|ros2 COUNT TIMEOUT_S PREC\n");
        return 2;
    }
    bool ros2 = std::strcmp(argv[1], "ros2") == 0;
    long count = std::atol(argv[2]);
    double timeout_s = std::atof(argv[3]);
    int prec = std::atoi(argv[4]);
    DomainParticipant *p =
        DomainParticipantFactory::get_instance()->create_participant(0, PARTICIPANT_QOS_DEFAULT);
    if (p == nullptr) {
        std::fprintf(stderr, "fastdds_listen: cannot create a participant\n");
        return 1;
    }
    TopicDataType *dt = nullptr;
    if (ros2) {
        dt = new arrest_msgs::msg::dds_::Estimate_PubSubType();
    } else {
        dt = new arrest::msg::EstimatePubSubType();
    }
    TypeSupport type(dt);
    type.register_type(p);
    Topic *t = p->create_topic(ros2 ? "rt/arrest/estimate" : "ArrestEstimate",
                               type.get_type_name(), TOPIC_QOS_DEFAULT);
    Subscriber *s = p->create_subscriber(SUBSCRIBER_QOS_DEFAULT);
    DataReaderQos q = DATAREADER_QOS_DEFAULT;
    q.reliability().kind = RELIABLE_RELIABILITY_QOS;
    q.history().kind = KEEP_ALL_HISTORY_QOS;
    DataReader *r = (t && s) ? s->create_datareader(t, q) : nullptr;
    if (r == nullptr) {
        std::fprintf(stderr, "fastdds_listen: cannot create the reader\n");
        return 1;
    }
    std::fprintf(stderr, "fastdds_listen: reading %s (%s)\n", t->get_name().c_str(),
                 type.get_type_name().c_str());
    long got = ros2 ? receive<arrest_msgs::msg::dds_::Estimate_>(r, count, timeout_s, prec)
                    : receive<arrest::msg::Estimate>(r, count, timeout_s, prec);
    std::fflush(stdout);
    std::fprintf(stderr, "fastdds_listen: %ld estimates\n", got);
    p->delete_contained_entities();
    DomainParticipantFactory::get_instance()->delete_participant(p);
    return got == count ? 0 : 1;
}
