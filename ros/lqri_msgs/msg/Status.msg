# The LQR-I controller's state, published with every command (lqri_msgs/msg/Status).

std_msgs/Header header
# High-frequency content ratio r of the last completed window; NaN before the first, and when
# the regulator reads a_w (ratio.measure = "iso2631": a_w_mps2 below is then its measure).
float64 ratio
# Speed limit V_max, m/s.
float64 v_max
# "closed-loop" or "open-loop".
string mode
# Track mode: "waiting: no goal", "tracking", "tracking: at floor" (V_max at the regulator's
# floor) or "arrived";
# limit mode: "limiting" or "limiting: at floor"; either mode: "stopped: <reason>" with the
# reason no-pose, pose-stale, imu-stale, bad-time, numerical-fault, imu-gravity, imu-frozen,
# imu-unusable (three windows in a row gave no ratio) or (track mode) odometry-stuck.
string state
# Surface under the robot when simulated; empty on a robot.
string surface
# IMU samples rejected (non-finite, or stamps not after the last).
uint64 rejected_imu_samples
# Poses rejected (non-finite, or stamps before the last).
uint64 rejected_poses
# Ratio windows discarded because they lost samples.
uint64 discarded_windows
# A finding that stands, in a few words; empty when there is none. Today: the output reaches
# nobody of its type ("nobody subscribes to the output", or its subscribers take the other
# command type). /diagnostics says more.
string warning
# What a person on board feels, whichever the measure (ISO 2631-1:1997, vertical axis, Wk;
# with ratio.aw_axes = "vector-sum" the total over x, y (Wd) and z (Wk), 6.5):
# the last completed window's frequency-weighted r.m.s. acceleration a_w, m/s^2 (NaN before the
# first window, after a window the IMU's checks refused, or with no signal on z),
float64 a_w_mps2
# the vibration dose value since the start, m/s^1.75 (6.3.2, the vertical axis's; 0 before the
# first window or with no signal on z; a refused window adds nothing to it),
float64 vdv_ms175
# and Annex C's reaction to the last a_w ("not uncomfortable", "a little to fairly
# uncomfortable", ...; empty whenever a_w_mps2 is NaN).
string comfort_class
