"""Check 8 of scripts/rclpy_peer.py: ISO 2631-1's vector sum over three axes
(`ratio.aw_axes = "vector-sum"`), with rclpy as the robot. An IMU whose x, y and z carry a sine
each, at frequencies of the 1 s window's bins, gives every window's total on `lqri/comfort`
and in `lqri/status` equal to an independent transcription of Annex A (Wd on x and y, Wk on z,
the health factors 1.4, 1.4, 1), to 1e-6; `ros2 param get` reads the factors as a double[],
and a set of the axes while running is refused as read-only."""
import math
import os
import tempfile
import time

from rcl_interfaces.srv import GetParameters
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import Imu

from rclpy_peer_lib import Peer, report, stamp, start_node, stop_node

CONFIG = """[controller.ratio]
measure = "iso2631"
aw_axes = "vector-sum"
aw_factors = [1.4, 1.4, 1.0]
fs_hz = 100.0
[controller.regulator]
r0 = 0.5
[controller.imu]
signals = [{ axis = "x", weight = 0.25 }, { axis = "y", weight = 0.25 }, { axis = "z", weight = 0.5 }]
"""
# (amplitude m/s², frequency Hz) on x, y and z.
TONES = [(0.6, 2.0), (0.4, 3.0), (0.8, 5.0)]


def weighting(f, transition_hz, upward_step):
    """|W(f)| of ISO 2631-1 Annex A: band limiting 0.4-100 Hz, the a-v transition (Q 0.63) at
    `transition_hz`, and for Wk the upward step (2.37 Hz and 3.35 Hz, Q 0.91)."""
    s = 2j * math.pi * f
    w1, w2, w3 = 2 * math.pi * 0.4, 2 * math.pi * 100.0, 2 * math.pi * transition_hz
    high = s * s / (s * s + math.sqrt(2) * w1 * s + w1 * w1)
    low = 1 / (1 + math.sqrt(2) * s / w2 + (s / w2) ** 2)
    transition = (1 + s / w3) / (1 + s / (0.63 * w3) + (s / w3) ** 2)
    step = 1.0
    if upward_step:
        w5, w6 = 2 * math.pi * 2.37, 2 * math.pi * 3.35
        step = (1 + s / (0.91 * w5) + (s / w5) ** 2) / (1 + s / (0.91 * w6) + (s / w6) ** 2) * (w5 / w6) ** 2
    return abs(high * low * transition * step)


def expected_total():
    """√Σ (k·A·|W(f)|/√2)², Wd (transition 2 Hz) on x and y, Wk (12.5 Hz, the step) on z."""
    (ax, fx), (ay, fy), (az, fz) = TONES
    rms = 1 / math.sqrt(2)
    return math.sqrt((1.4 * ax * weighting(fx, 2.0, False) * rms) ** 2
                     + (1.4 * ay * weighting(fy, 2.0, False) * rms) ** 2
                     + (az * weighting(fz, 12.5, True) * rms) ** 2)


def vector_sum(lqri):
    """The node's vector sum against Annex A, heard over DDS (see the module's doc)."""
    ns = "/lqri_vs"
    with tempfile.NamedTemporaryFile("w", suffix=".toml", delete=False) as f:
        f.write(CONFIG)
    node = start_node(lqri, ["--config", f.name, "--ros-args", "-r", f"__ns:={ns}"], "jazzy")
    peer = Peer("lqri_vector_sum", ns)
    imu = peer.node.create_publisher(Imu, f"{ns}/platform/sensors/imu_0/data", qos_profile_sensor_data)
    # Stamps on whole seconds, so each 1 s window holds whole periods of every tone.
    t0, n = math.floor(time.time()), 0
    end = time.time() + 10.0
    while time.time() < end:
        peer.spin(0.001)
        while t0 + n / 100.0 <= time.time():
            t = n / 100.0
            m = Imu()
            m.header.stamp.sec, m.header.stamp.nanosec = stamp(t0 + t)
            m.header.frame_id = "imu_link"
            x, y, z = (a * math.sin(2 * math.pi * f * t) for a, f in TONES)
            m.linear_acceleration.x, m.linear_acceleration.y, m.linear_acceleration.z = x, y, 9.81 + z
            imu.publish(m)
            n += 1
    want = expected_total()
    heard = [a for _, a in peer.comfort]
    # The first window may start mid-stream and the last be cut by the stop.
    inner = heard[1:-1]
    report(len(inner) >= 5 and all(abs(a - want) < 1e-6 * want for a in inner),
           f"vector sum: {len(heard)} windows on lqri/comfort, {['%.6f' % a for a in inner[:3]]} ..., "
           f"Annex A's total {want:.6f} m/s²")
    status = [s.a_w_mps2 for s in peer.status if math.isfinite(s.a_w_mps2)]
    report(bool(status) and abs(status[-1] - want) < 1e-6 * want,
           f"vector sum: lqri/status a_w_mps2 {status[-1] if status else None}")
    names = ["controller.ratio.aw_factors", "controller.ratio.aw_axes"]
    got = peer.call(GetParameters, "get_parameters", GetParameters.Request(names=names))
    values = [(list(v.double_array_value), v.string_value) for v in got.values] if got else None
    report(values == [([1.4, 1.4, 1.0], ""), ([], "vector-sum")], f"vector sum: get_parameters {values}")
    answer = peer.set("controller.ratio.aw_axes", "vertical")
    reason = answer.results[0].reason if answer else None
    report(answer is not None and not answer.results[0].successful and "read-only" in reason,
           f"vector sum: a set of the axes while running is refused: {reason}")
    rc, _ = stop_node(node)
    report(rc == 0, f"vector sum: the node exits 0 on SIGINT ({rc})")
    peer.close()
    os.unlink(f.name)
