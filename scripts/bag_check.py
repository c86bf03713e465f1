"""rosbag2 folders written by an independent writer (rosbags), in SQLite storage (Humble's
default) and in MCAP storage, read by `lqri tune`: both must give the same tuning, and the
fitted slope must be the one the synthetic data were made with. `lqri analyze` reads the same
folders: its windows are numpy's (scripts/ratio_oracle.py) on the data written, and each
window's speed from the bag's odometry is the speed driven.

The data: a Husky driving straight at 0.3, 0.5 and 0.7 m/s for 30 s each, its IMU at 100 Hz
with a 20 Hz vibration whose amplitude grows as v^1.5 (so r, a power share, grows as v^3
while the high band dominates the noise), odometry at 20 Hz.

Usage: python3 scripts/bag_check.py --lqri target/release/lqri
"""
import argparse
import json
import math
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

FAILED = []


def report(ok, what):
    print(("PASS " if ok else "FAIL ") + what)
    if not ok:
        FAILED.append(what)


def write_bag(path, plugin):
    ts = get_typestore(Stores.ROS2_HUMBLE)
    T = ts.types
    Header, Time = T["std_msgs/msg/Header"], T["builtin_interfaces/msg/Time"]
    Vec3, Quat = T["geometry_msgs/msg/Vector3"], T["geometry_msgs/msg/Quaternion"]
    Imu, Odom = T["sensor_msgs/msg/Imu"], T["nav_msgs/msg/Odometry"]
    Pose, PoseCov = T["geometry_msgs/msg/Pose"], T["geometry_msgs/msg/PoseWithCovariance"]
    Twist, TwistCov = T["geometry_msgs/msg/Twist"], T["geometry_msgs/msg/TwistWithCovariance"]
    Point = T["geometry_msgs/msg/Point"]
    rng = np.random.default_rng(7)

    def header(t):
        sec = int(t)
        return Header(stamp=Time(sec=sec, nanosec=int(round((t - sec) * 1e9)) % 1_000_000_000), frame_id="base_link")

    segments = [(0.3, 30.0), (0.5, 30.0), (0.7, 30.0)]
    written = ([], [])
    with Writer(path, version=8, storage_plugin=plugin) as w:
        imu_c = w.add_connection("/imu/data", Imu.__msgtype__, typestore=ts)
        odom_c = w.add_connection("/odom", Odom.__msgtype__, typestore=ts)
        t0 = 1_700_000_000.0
        t, x = 0.0, 0.0
        for v, duration in segments:
            end = t + duration
            while t < end - 1e-9:
                az = 9.80665 + 2.0 * v**1.5 * math.sin(2 * math.pi * 20.0 * t) + 0.002 * rng.standard_normal()
                imu = Imu(
                    header=header(t0 + t),
                    orientation=Quat(x=0.0, y=0.0, z=0.0, w=1.0),
                    orientation_covariance=np.zeros(9),
                    angular_velocity=Vec3(x=0.0, y=0.0, z=0.0),
                    angular_velocity_covariance=np.zeros(9),
                    linear_acceleration=Vec3(x=0.0, y=0.0, z=az),
                    linear_acceleration_covariance=np.zeros(9),
                )
                stamp_ns = int(round((t0 + t) * 1e9))
                written[0].append(imu.header.stamp.sec + imu.header.stamp.nanosec * 1e-9)
                written[1].append(az)
                w.write(imu_c, stamp_ns, ts.serialize_cdr(imu, Imu.__msgtype__))
                if round(t * 100) % 5 == 0:
                    odom = Odom(
                        header=header(t0 + t),
                        child_frame_id="base_link",
                        pose=PoseCov(pose=Pose(position=Point(x=x, y=0.0, z=0.0), orientation=Quat(x=0.0, y=0.0, z=0.0, w=1.0)), covariance=np.zeros(36)),
                        twist=TwistCov(twist=Twist(linear=Vec3(x=v, y=0.0, z=0.0), angular=Vec3(x=0.0, y=0.0, z=0.0)), covariance=np.zeros(36)),
                    )
                    w.write(odom_c, stamp_ns, ts.serialize_cdr(odom, Odom.__msgtype__))
                t += 0.01
                x += v * 0.01
    return written


def tune(lqri, bag):
    out = subprocess.run(
        [lqri, "tune", "--vehicle", "husky", "--target-speed-mps", "0.5", "--json", str(bag)],
        capture_output=True,
        text=True,
    )
    if out.returncode != 0:
        report(False, f"lqri tune {bag.name}: {out.stderr.strip()}")
        return None
    return json.loads(out.stdout)


def analyze(lqri, bag, written):
    out = subprocess.run([lqri, "analyze", str(bag), "--odom", "/odom", "--json"], capture_output=True, text=True)
    if out.returncode != 0:
        report(False, f"lqri analyze {bag.name}: {out.stderr.strip()}")
        return None
    got = json.loads(out.stdout)
    sys.path.insert(0, str(Path(__file__).parent))
    from ratio_oracle import ratio_windows  # noqa: E402
    want = ratio_windows(written[0], [written[1]], [1.0])
    worst = max((abs(g["r"] - w["r"]) for g, w in zip(got["windows"], want["windows"])), default=math.inf)
    same = len(got["windows"]) == len(want["windows"]) and worst <= 1e-9
    report(same, f"lqri analyze {bag.name}: {len(got['windows'])} windows, max |r - numpy| = {worst:.1e}")
    # Windows wholly inside a segment (0-30, 30-60, 60-90 s) have its speed.
    t0 = got["windows"][0]["t_start_s"]
    off = [abs(w["speed_mps"] - (0.3, 0.5, 0.7)[int((w["t_start_s"] - t0) // 30)])
           for w in got["windows"] if (w["t_start_s"] - t0) % 30 <= 28.9]
    report(bool(off) and max(off) < 1e-9, f"lqri analyze {bag.name}: {len(off)} windows' speed from the bag's odometry")
    return got


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--lqri", required=True)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        results = {}
        for name, plugin in [("sqlite3", StoragePlugin.SQLITE3), ("mcap", StoragePlugin.MCAP)]:
            bag = Path(tmp) / f"bag_{name}"
            written = write_bag(bag, plugin)
            results[name] = tune(args.lqri, bag)
            analyze(args.lqri, bag, written)
        a, b = results["sqlite3"], results["mcap"]
        if a and b:
            report(a["r0"] == b["r0"] and a["groups"][0]["windows"] == b["groups"][0]["windows"],
                   f"SQLite and MCAP storage give the same tuning (r0 {a['r0']:.6g}, {a['groups'][0]['windows']} windows)")
            report(a["fs_hz"] == 100.0, f"the IMU's rate is read as 100 Hz ({a['fs_hz']})")
            report(abs(a["slope"] - 3.0) < 0.1 and a["slope_source"] == "fitted",
                   f"the fitted slope is the data's v^3 ({a['slope']:.3f})")
            report(a["config"]["imu"]["gravity"] == "included", "gravity is read as included")
    print(f"{'FAILED' if FAILED else 'passed'}: bag_check")
    sys.exit(1 if FAILED else 0)


if __name__ == "__main__":
    main()
