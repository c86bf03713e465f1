# The LQR-I controller's state, published with every command (lqri_msgs/msg/Status).

std_msgs/Header header
# High-frequency content ratio r of the last completed window; NaN before the first.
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
