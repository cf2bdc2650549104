# Sweep: one closed 360-degree RSSI sweep of one TrackBot, the tracker's input for one period:
# enough to replay it elsewhere (arrest-listen --ros2 --sweeps writes it back as a trace).
# Topic /arrest/sweep (DDS topic rt/arrest/sweep), published with arrest-replay --ros2
# --publish-sweeps. Same fields, order and units as the Sweep of msg/arrest.idl (robot_id is a
# field here, not a key).

# Number of antenna orientations of one sweep (1.8 degrees apart)
int32 SWEEP_BINS=200

int32 robot_id  # robot (TrackBot) id, >= 0
int64 sweep_id  # sweep id, as the Estimate of the same period
int64 t_ns  # trace time of the sweep's last sample, ns
float64 t_s  # the same time, s (as Estimate.t_s)
float64 t_first_s  # trace time of the sweep's first sample, s
int32 n_bins  # bins in use, = SWEEP_BINS
float64 first_bin_deg  # antenna orientation of bin 0, deg (-180)
float64 bin_step_deg  # orientation step between bins, deg (360 / n_bins = 1.8)
int32 n_valid  # bins with count > 0
int32 n_samples  # samples (beacons received) in the sweep
int32[200] count  # samples per bin; 0 = missing bin (the indicator of eq. (9))
int32[200] rssi_sum_dbm  # sum of the bin's RSSI samples, dBm (integer readings of the radio):
#   the exact input of the estimator
float64[200] rssi_dbm  # bin mean RSSI = rssi_sum_dbm / count, dBm; NaN if missing
float64 v_f_mps  # TrackBot's own speed over the last period, m/s; NaN if the trace has
#   none (the replay then assumes the last command)
float64 turn_deg  # rotation the TrackBot actually made, deg; NaN if not given
bool obstacle  # the TrackBot hit an obstacle during the last period
bool has_truth  # the trace has ground-truth columns
float64 truth_d_m  # true distance, m; NaN if absent
float64 truth_aoa_deg  # true bearing, deg; NaN if absent
float64 truth_v_l_mps  # true Leader speed, m/s; NaN if absent
