#!/usr/bin/env python3
"""Reads the ROS 2 MCAP files `lqri` writes with two independent readers, rosbags (AnyReader)
and mcap-ros2-support, and checks every message against the run's CSV series.

    python3 scripts/mcap_check.py --lqri target/release/lqri

Prints one line per check and a closing 'N passed, N failed' line; exits 1 on any failure.
"""
import argparse
import csv
import math
import os
import subprocess
import sys
import tempfile
from pathlib import Path

from mcap.reader import make_reader
from mcap_ros2.reader import read_ros2_messages
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

results = {"passed": 0, "failed": 0}
TOPICS = {
    "/imu/data": "sensor_msgs/msg/Imu",
    "/odom": "nav_msgs/msg/Odometry",
    "/cmd_vel": "geometry_msgs/msg/Twist",
    "/lqri/status": "lqri_msgs/msg/Status",
}


def report(ok, what):
    results["passed" if ok else "failed"] += 1
    print(("ok   " if ok else "FAIL ") + what)


def close(a, b, tol=1e-5):
    return abs(a - b) <= tol * (1 + abs(b))


def read_rosbags(path):
    out = {}
    with AnyReader([Path(path)], default_typestore=get_typestore(Stores.ROS2_HUMBLE)) as reader:
        types = {c.topic: c.msgtype for c in reader.connections}
        for conn, t, raw in reader.messages():
            out.setdefault(conn.topic, []).append((t, reader.deserialize(raw, conn.msgtype)))
    return types, out


def read_mcap_ros2(path):
    out = {}
    for m in read_ros2_messages(path):
        out.setdefault(m.channel.topic, []).append((m.log_time_ns, m.ros_msg))
    return out


def stamp(msg):
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


def metadata(path):
    with open(path, "rb") as f:
        return {m.name: m.metadata for m in make_reader(f).iter_metadata()}


def check_run(path, csv_path, prefix=""):
    rows = list(csv.DictReader(open(csv_path)))
    types, rb = read_rosbags(path)
    mr = read_mcap_ros2(path)
    name = os.path.basename(path) + (f" {prefix}" if prefix else "")
    # Simulated time 0 is the file's time origin, a date (not 1970), named in its metadata.
    meta = metadata(path).get("lqri", {})
    origin = int(meta.get("time_origin_s", "0"))
    report(origin >= 1_700_000_000 and meta.get("version") and meta.get("command", "").startswith("lqri "),
           f"{name}: metadata record lqri {sorted(meta)}, time origin {origin} s")
    for r in rows:
        r["t_s"] = str(float(r["t_s"]) + origin)
    for topic, ty in TOPICS.items():
        report(types.get(prefix + topic) == ty, f"{name}: {prefix}{topic} is {ty} (rosbags sees {types.get(prefix + topic)})")
    odom, cmd, status = rb[prefix + "/odom"], rb[prefix + "/cmd_vel"], rb[prefix + "/lqri/status"]
    report(len(odom) == len(rows) == len(cmd) == len(status),
           f"{name}: one /odom, /cmd_vel and /lqri/status message per CSV row ({len(rows)})")
    bad = 0
    for row, (t, o), (_, c), (_, s) in zip(rows, odom, cmd, status):
        tt = float(row["t_s"])
        ok = (abs(t * 1e-9 - tt) < 1e-6 and abs(stamp(o) - tt) < 1e-6 and o.header.frame_id == "odom"
              and o.child_frame_id == "base_link"
              and close(o.pose.pose.position.x, float(row["x_m"])) and close(o.pose.pose.position.y, float(row["y_m"]))
              and close(2 * math.atan2(o.pose.pose.orientation.z, o.pose.pose.orientation.w), float(row["theta_rad"]))
              and close(o.twist.twist.linear.x, float(row["speed_mps"]))
              and len(o.pose.covariance) == 36 and len(o.twist.covariance) == 36
              and close(c.linear.x, float(row["cmd_speed_mps"]))
              and close(s.v_max, float(row["v_max_mps"])) and s.surface == row["surface"]
              and s.mode in ("closed-loop", "open-loop"))
        if row["r"]:
            ok &= close(s.ratio, float(row["r"]), 1e-12)
        bad += not ok
    report(bad == 0, f"{name}: every /odom, /cmd_vel, /lqri/status field matches the CSV ({bad} rows differ)")
    imu = rb[prefix + "/imu/data"]
    by_time = [(t * 1e-9, m) for t, m in imu]
    bad = 0
    for row in rows:
        tt = float(row["t_s"])
        last = [m for t, m in by_time if t <= tt + 1e-6]
        if last and not close(last[-1].linear_acceleration.z, float(row["az_mps2"])):
            bad += 1
    report(bad == 0 and all(len(m.orientation_covariance) == 9 and m.orientation_covariance[0] == -1.0 for _, m in imu),
           f"{name}: /imu/data ({len(imu)} samples) matches the CSV's a_z at every tick ({bad} differ)")
    same = all(len(rb[prefix + t]) == len(mr[prefix + t]) for t in TOPICS)
    for topic in TOPICS:
        for (t1, a), (t2, b) in zip(rb[prefix + topic], mr[prefix + topic]):
            if t1 != t2 or stamp_of(a) != stamp_of(b):
                same = False
                break
    report(same, f"{name}: mcap-ros2-support reads the same messages at the same times as rosbags")
    for (_, a), (_, b) in zip(rb[prefix + "/odom"], mr[prefix + "/odom"]):
        if a.pose.pose.position.x != b.pose.pose.position.x or a.twist.twist.angular.z != b.twist.twist.angular.z:
            report(False, f"{name}: the two readers disagree on /odom values")
            break


def stamp_of(msg):
    return stamp(msg) if hasattr(msg, "header") else None


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--lqri", required=True)
    a = p.parse_args()
    with tempfile.TemporaryDirectory() as d:
        mcap = os.path.join(d, "run.mcap")
        subprocess.run([a.lqri, "simulate", "--out", d, "--mcap", mcap], check=True, capture_output=True)
        check_run(mcap, os.path.join(d, "concrete-closed-loop.csv"))
        mcap = os.path.join(d, "experiment.mcap")
        out = os.path.join(d, "exp")
        subprocess.run([a.lqri, "experiment", "concrete-mulch", "--out", out, "--mcap", mcap], check=True,
                       capture_output=True)
        for run in ["concrete-mulch-open-loop", "concrete-mulch-closed-loop"]:
            check_run(mcap, os.path.join(out, run + ".csv"), "/" + run.replace("-", "_"))
    print(f"mcap_check: {results['passed']} passed, {results['failed']} failed")
    sys.exit(1 if results["failed"] else 0)


if __name__ == "__main__":
    main()
