# Estimate: one decision period of the ARREST tracker on one TrackBot (robot): the observations,
# the LQG filter's state, the command for the motion controller and quality figures.
# arrest-replay --ros2 and arrest-listen --ros2 use it on the topic /arrest/estimate (DDS topic
# rt/arrest/estimate). It carries the same fields, in the same order and units, as the Estimate of
# msg/arrest.idl; there robot_id is the DDS key, here it is an ordinary field (ROS 2 types have
# no key): every robot publishes on the same topic and subscribers select by robot_id.
#
# Units: angles in degrees, counter-clockwise positive, in the TrackBot frame, in [-180, 180);
# distances in m, speeds in m/s, power in dBm, times in s or ns as the name says. A quantity that
# is absent is NaN.
int32 robot_id  # robot (TrackBot) id, set by the publisher (--robot-id), >= 0
int64 sweep_id  # sweep id of the trace (plus --loop offsets): the CSV 'sweep'
int64 t_ns  # trace time of the sweep's last sample, ns (round(t_s * 1e9))
float64 t_s  # the same time, s, exactly as the CSV 't_s' column
int32 period  # tracker period index n, 0 for the first sweep

# observations (CANE, Section V)
float64 d_obs_m  # d^m[n]: distance observation, m (eq. (6))
float64 aoa_obs_deg  # theta^m[n]: angle-of-arrival observation, deg (eq. (8)-(11))
float64 p_mean_dbm  # sweep power the distance observation used, dBm
float64 d_e_m  # d^e[n] the speed observation used, m
float64 v_rel_obs_mps  # v_rel^m[n]: relative-speed observation, m/s (eq. (12)/(13))

# state estimate S = (d, v_rel, theta) of the LQG filter (Section V-C)
float64 d_prior_m  # S^-[n] distance, m
float64 v_rel_prior_mps  # S^-[n] relative speed, m/s (> 0: closing in)
float64 theta_prior_deg  # S^-[n] Leader bearing, deg
float64 d_post_m  # S^[n] distance, m: the CSV 'd_est_m'
float64 v_rel_post_mps  # S^[n] relative speed, m/s: the CSV 'v_rel_est_mps'
float64 theta_post_deg  # S^[n] bearing before the rotation tweak, deg: CSV 'aoa_est_deg'
float64 v_l_est_mps  # v_L^e[n+1]: Leader speed estimate, m/s
float64 v_rel_next_mps  # v_rel^e[n+1] = v_rel^e[n] + u_2, m/s

# command for PRICE: rotate by turn_deg, then drive at v_f_cmd_mps for duration_s
float64 turn_deg  # chassis rotation, deg
float64 v_f_cmd_mps  # forward speed, m/s, in [0, v_F^max]; < 0: backing away in hold
float64 duration_s  # drive time (delta t), s

# quality figures of the angle estimate (arrest/aoa.h)
int32 n_valid  # valid sweep bins (samples)
int32 n_clusters  # angular clusters (wrap-around counted once)
float64 mean_cluster_deg  # lambda_a: mean cluster size, deg (eq. (11))
float64 mean_gap_deg  # mu_a: mean gap size, deg (0: no gap)
float64 contrast  # (mean cost - min) / mean, [0, 1]; 0 = no information
float64 margin  # (runner-up - min) / (mean - min), [0, 1]; near 0 = multipath
float64 aoa_basic_deg  # theta_m^1 (basic correlation, eq. (9)), deg, 0 if not computed
float64 aoa_cluster_deg  # theta_m^2 (clustering, eq. (10)), deg, 0 if not computed
float64 blend  # weight of theta_m^1 in the estimate, [0, 1]
float64 cost_min  # correlation cost at the minimum, dB^2 (l2) or dB (l1)
float64 cost_mean  # mean cost over all candidate bearings, same unit
int32 flags  # ARREST_TRK_* bits: 0x01 init, 0x02 predict only, 0x04 no state,
#   0x08 external, 0x10 clamp low, 0x20 clamp high,
#   0x40 randomised (Multipath Angle Correction); bits 8-10 (0x700): following
#   mode, 0 track, 1 hold, 2 predict, 3 stop, 4 search (0 from the paper's tracker)
int32 obs_err  # 0 if the observation was used, else an ARREST_ERR_* code (< 0)
int32 method  # AoA method used: 0 basic, 1 cluster, 2 weighted
int32 strategy  # speed strategy: 0 optimistic, 1 pragmatic, 2 baseline, 3 blended

# ground truth, when the trace has it (has_truth); NaN where a value is absent
bool has_truth  # the trace has ground-truth columns (the CSV has err_* columns)
float64 truth_d_m  # true distance, m (mean over the sweep's rows)
float64 truth_aoa_deg  # true bearing, deg (circular mean over the sweep's rows)
float64 truth_v_l_mps  # true Leader speed, m/s (mean over the sweep's rows)
float64 err_d_m  # d_post_m - truth_d_m, m
float64 err_aoa_deg  # theta_post_deg - truth_aoa_deg wrapped to [-180, 180), deg
float64 err_v_l_mps  # v_l_est_mps - truth_v_l_mps, m/s
