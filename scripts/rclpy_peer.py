#!/usr/bin/env python3
"""Real ROS 2 Jazzy, rclpy over Fast DDS (ROS 2's default middleware), plays the robot and the
tools for `lqri node`. Nothing of the project is on this side but the interface packages built
from its `.msg` files (scripts/build_ros_interfaces.sh): the messages, the parameter services,
the graph and the log are read as `ros2 topic`, `ros2 param` and `ros2 node` read them.

Runs, each with a node of its own:

1. humble: ROS_DISTRO=humble and a robot that takes geometry_msgs/msg/Twist, the defaults
   and a namespace: the graph (the node's name, no /clock subscriber), a goal driven to,
   /rosout under the node's logger name, /diagnostics' hardware_id, lqri_msgs/Status decoded;
2. jazzy: ROS_DISTRO=jazzy and a robot that takes TwistStamped, the defaults: a goal driven
   to; a lower set point set while it drives brings V_max down without a restart; the
   watchdog stops it when the IMU goes silent;
3. mismatch: a Twist node in front of a TwistStamped robot: /diagnostics says ERROR and
   names the flag, the status carries the warning, stderr says it once; and the parameter
   services: every field listed, read, described, the live ones set, the structural ones and
   use_sim_time refused with their reason, an out-of-range value refused and nothing changed,
   each change on /parameter_events;
4. limit: nav2_msgs/SpeedLimit decoded through the built package, and a speed filter's limit
   on speed_limit_in capping it;
5. sim time: with use_sim_time the node's only /clock subscriber is rosgraph_msgs/msg/Clock
   and its stamps follow /clock;
6. mission: a leg, a stop of 10 s, a leg: no cmd_vel from 2 s after arrival (the last a zero),
   and back at 90 % of the cruise speed within 0.9·cruise/max_accel + 1 s; in limit mode the
   limit published while the robot stands 10 s stays at 90 % of the one while it moved.
7. timing: an IMU whose stamps jitter by up to half a period (60 and 100 Hz) or are taken at a
   100 Hz loop's ticks loses at most 5 % of its windows; a real 0.3 s gap drops one, counted.
8. vector_sum: ISO 2631-1's vector sum over x, y and z (`ratio.aw_axes = "vector-sum"`) on
   lqri/comfort and lqri/status against an independent transcription of Annex A, to 1e-6;
   its factors read as a double[], its axes read-only while running.

    python3 scripts/rclpy_peer.py --lqri target/debug/lqri [--domain 88]

Exit status 0 when every check passes; the last line counts them.
"""
import argparse
import math
import os
import sys
import time
import tomllib

import rclpy
from rclpy_comfort import vector_sum
from rclpy_timing import timing
from rcl_interfaces.srv import DescribeParameters, GetParameters, ListParameters
from rosgraph_msgs.msg import Clock

from nav2_msgs.msg import SpeedLimit
from rclpy_peer_lib import (LATCHED, RELIABLE, TICK_S, TIMEOUT_S, Peer, Robot, drive_to, report, results,
                            start_node, stop_node, wait_for_match)


def ours(infos, ns):
    return [i for i in infos if i.node_name == "lqri" and i.node_namespace == ns]


def humble(lqri):
    ns = "/j100_0001"
    peer = Peer("humble_robot", ns)
    robot = Robot(peer.node, ns, stamped=False)
    node = start_node(lqri, ["--ros-args", "-r", f"__ns:={ns}"], "humble")
    up = wait_for_match(peer, robot, 20)
    names = peer.node.get_node_names_and_namespaces()
    report(up and ("lqri", ns) in names, f"humble: the graph lists the node lqri in {ns} ({len(names)} nodes)")
    peer.spin(1.0, robot)
    cmd_types = {i.topic_type for i in ours(peer.node.get_publishers_info_by_topic(f"{ns}/cmd_vel"), ns)}
    clock = peer.node.get_subscriptions_info_by_topic("/clock")
    report(cmd_types == {"geometry_msgs/msg/Twist"} and not ours(clock, ns),
           f"humble: ROS_DISTRO=humble publishes {sorted(cmd_types)}; the node's /clock subscribers: {len(ours(clock, ns))}")
    arrived = drive_to(peer, robot, 3.0, 20.0)
    report(arrived, f"humble: a Twist robot driven to the goal (3, 0): at ({robot.x:.3f}, {robot.y:.3f}) m")
    mine = [log for log in peer.logs if log.name == "j100_0001.lqri"]
    report(any(log.level == 20 and "lqri node /j100_0001/lqri" in log.msg for log in mine),
           f"humble: /rosout carries {len(mine)} lines of the logger j100_0001.lqri, INFO among them")
    diag = [s for a in peer.diagnostics for s in a.status if s.hardware_id == "j100_0001"]
    report(bool(diag) and diag[-1].name == "lqri: vibration speed limit",
           f"humble: /diagnostics with hardware_id j100_0001: {len(diag)} reports")
    report(bool(peer.status) and peer.status[-1].state == "arrived",
           f"humble: lqri_msgs/Status decoded by the built package ({len(peer.status)} messages, last "
           f"{peer.status[-1].state if peer.status else None!r})")
    stop_node(node)
    peer.close()


def jazzy(lqri):
    ns = "/j100_0002"
    peer = Peer("jazzy_robot", ns)
    robot = Robot(peer.node, ns, stamped=True)
    node = start_node(lqri, ["--ros-args", "-r", f"__ns:={ns}"], "jazzy")
    wait_for_match(peer, robot, 20)
    arrived = drive_to(peer, robot, 3.0, 20.0)
    report(arrived, f"jazzy: a TwistStamped robot driven to the goal (3, 0) with the defaults: at ({robot.x:.3f}, {robot.y:.3f}) m")
    peer.send_goal(60.0)
    peer.spin(8.0, robot)
    before = [v for t, v in peer.v_max if t > time.time() - 1.0]
    v_before = sum(before) / max(len(before), 1)
    answer = peer.set("controller.regulator.r0", 0.03)
    set_at = time.time()
    peer.spin(5.0, robot)
    after = [v for t, v in peer.v_max if t > time.time() - 1.0]
    v_after = sum(after) / max(len(after), 1)
    jump = max((v for t, v in peer.v_max if t > set_at), default=float("nan"))
    ok = answer is not None and answer.results[0].successful
    report(ok and v_after < 0.85 * v_before and jump <= v_before + 0.05,
           f"jazzy: r0 0.1 -> 0.03 set while driving: V_max {v_before:.3f} -> {v_after:.3f} m/s, "
           f"at most {jump:.3f} after the set (no restart at V0 = 1)")
    changed = [(e.node, p.name, p.value.double_value) for e in peer.events for p in e.changed_parameters]
    report(("/j100_0002/lqri", "controller.regulator.r0", 0.03) in changed, f"jazzy: /parameter_events: {changed}")
    moving = peer.spin(5.0, robot, until=lambda: robot.v > 0.2)
    robot.imu_on = False
    muted_at = time.time()
    peer.spin(2.0, robot, until=lambda: any(t > muted_at and v == 0.0 for t, v, _ in robot.commands))
    stopped = [t for t, v, _ in robot.commands if t > muted_at and v == 0.0]
    delay = stopped[0] - muted_at if stopped else float("inf")
    report(moving and delay <= TIMEOUT_S + TICK_S + 0.05,
           f"jazzy: the IMU silenced while driving: a zero command {delay:.3f} s later (timeout {TIMEOUT_S} s)")
    stop_node(node)
    peer.close()


def flat_config(lqri, args):
    """The node's configuration fields, by parameter name, as `lqri node --print-config` writes them."""
    text = subprocess_out([lqri, "node", "--print-config", *args])
    out = {}

    def walk(prefix, value):
        if isinstance(value, dict):
            for k, v in value.items():
                walk(f"{prefix}.{k}" if prefix else k, v)
        else:
            out["use_sim_time" if prefix == "ros.use_sim_time" else prefix] = value
    walk("", tomllib.loads(text))
    return out


def subprocess_out(argv):
    import subprocess
    return subprocess.run(argv, capture_output=True, text=True, check=True, env=dict(os.environ, ROS_DISTRO="")).stdout


def value_of(v):
    kinds = {1: v.bool_value, 2: v.integer_value, 3: v.double_value, 4: v.string_value,
             8: list(v.double_array_value), 9: list(v.string_array_value)}
    return kinds.get(v.type)


def flattened(value):
    if isinstance(value, list) and value and isinstance(value[0], list):
        return [float(x) for row in value for x in row]
    if isinstance(value, list) and value and isinstance(value[0], dict):
        return None
    if isinstance(value, list):
        return [float(x) for x in value]
    return value


def mismatch(lqri):
    ns = "/j100_0003"
    peer = Peer("mismatch_robot", ns)
    robot = Robot(peer.node, ns, stamped=True)
    args = ["--ros-args", "-r", f"__ns:={ns}"]
    node = start_node(lqri, args, "humble")
    wait_for_match(peer, robot, 20)
    peer.spin(6.0, robot)
    diag = [s for a in peer.diagnostics for s in a.status if s.hardware_id == "j100_0003"]
    last = diag[-1] if diag else None
    report(last is not None and last.level == b"\x02" and "--cmd-type twist-stamped" in last.message,
           f"mismatch: /diagnostics {last.level if last else None!r}: {last.message if last else None!r}")
    report(bool(peer.status) and "other command type" in peer.status[-1].warning,
           f"mismatch: the status's warning: {peer.status[-1].warning if peer.status else None!r}")
    parameters(lqri, peer, args, "twist")
    _, err = stop_node(node)
    told = [line for line in err.splitlines() if "--cmd-type twist-stamped" in line]
    report(len(told) == 1, f"mismatch: told once on stderr: {told}")
    peer.close()


def parameters(lqri, peer, args, cmd_type):
    want = flat_config(lqri, args)
    # The node reports the command type it resolved from ROS_DISTRO, where the file says auto.
    want["ros.cmd_type"] = cmd_type
    listed = peer.call(ListParameters, "list_parameters", ListParameters.Request())
    names = set(listed.result.names) if listed else set()
    report(names == set(want), f"parameters: {len(names)} listed, {len(want)} fields in --print-config; "
           f"missing {sorted(set(want) - names)[:3]}, extra {sorted(names - set(want))[:3]}")
    got = peer.call(GetParameters, "get_parameters", GetParameters.Request(names=sorted(want)))
    values = dict(zip(sorted(want), (value_of(v) for v in got.values))) if got else {}
    wrong = [n for n, v in want.items() if flattened(v) is not None and values.get(n) != flattened(v)
             and not (isinstance(v, float) and isinstance(values.get(n), float) and math.isclose(values[n], v))]
    report(got is not None and not wrong, f"parameters: {len(values)} read, each the configuration's value (wrong: {wrong[:3]})")
    described = peer.call(DescribeParameters, "describe_parameters", DescribeParameters.Request(names=sorted(want)))
    d = {x.name: x for x in described.descriptors} if described else {}
    tick, r0 = d.get("ros.tick_hz"), d.get("controller.regulator.r0")
    ok = (len(d) == len(want) and all(x.description for x in d.values()) and tick and tick.read_only
          and [(f.from_value, f.to_value) for f in tick.floating_point_range] == [(1.0, 1000.0)]
          and r0 and not r0.read_only and r0.additional_constraints == "(0, 1)")
    report(ok, f"parameters: {len(d)} described; ros.tick_hz read-only in [1, 1000]; r0 {r0.additional_constraints if r0 else None!r}")
    refused = peer.set("ros.tick_hz", 50.0)
    reason = refused.results[0].reason if refused else ""
    report(refused is not None and not refused.results[0].successful and "read-only while running" in reason,
           f"parameters: a structural field refused: {reason[:70]!r}")
    sim = peer.set("use_sim_time", True)
    report(sim is not None and not sim.results[0].successful, "parameters: use_sim_time refused at run time: "
           f"{sim.results[0].reason[:60] if sim else None!r}")
    bad = peer.set("controller.regulator.r0", 2.0)
    after = peer.call(GetParameters, "get_parameters", GetParameters.Request(names=["controller.regulator.r0"]))
    report(bad is not None and not bad.results[0].successful and "allowed (0, 1)" in bad.results[0].reason
           and after is not None and after.values[0].double_value == 0.1,
           f"parameters: r0 = 2 refused ({bad.results[0].reason if bad else None!r}), r0 still "
           f"{after.values[0].double_value if after else None}")


def limit(lqri):
    ns = "/j100_0004"
    peer = Peer("limit_robot", ns)
    robot = Robot(peer.node, ns, stamped=True)
    limits = []
    peer.node.create_subscription(SpeedLimit, f"{ns}/speed_limit", lambda m: limits.append((time.time(), m)), LATCHED)
    zone = peer.node.create_publisher(SpeedLimit, f"{ns}/speed_filter_limit", RELIABLE)
    node = start_node(lqri, ["--mode", "limit", "--ros-args", "-r", f"__ns:={ns}",
                             "-p", "ros.topics.speed_limit_in:=speed_filter_limit"], "jazzy")
    wait_for_match(peer, robot, 20)
    robot.v = 0.2  # Nav2 drives it.
    peer.spin(3.0, robot)
    seen = [m for _, m in limits]
    report(bool(seen) and all(not m.percentage and 0.0 < m.speed_limit <= 0.26 for m in seen),
           f"limit: {len(seen)} nav2_msgs/SpeedLimit decoded by the built package, absolute, in (0, 0.26] m/s")
    m = SpeedLimit()
    m.speed_limit = 0.1
    zone.publish(m)
    began = time.time()
    peer.spin(2.0, robot)
    capped = [m.speed_limit for t, m in limits if t > began + 0.3]
    m.speed_limit = 0.0
    zone.publish(m)
    ended = time.time()
    peer.spin(2.0, robot)
    freed = [m.speed_limit for t, m in limits if t > ended + 0.3]
    report(bool(capped) and max(capped) <= 0.1 + 1e-9 and bool(freed) and max(freed) > 0.1,
           f"limit: a speed filter's 0.1 m/s caps the limit (at most {max(capped, default=float('nan')):.3f}); "
           f"its end frees it (up to {max(freed, default=float('nan')):.3f})")
    stop_node(node)
    peer.close()


def sim_time(lqri):
    ns = "/j100_0005"
    peer = Peer("sim_time_robot", ns)
    clock_pub = peer.node.create_publisher(Clock, "/clock", 10)
    node = start_node(lqri, ["--ros-args", "-r", f"__ns:={ns}", "-p", "use_sim_time:=true"], "jazzy")
    t0, start = 5000.0, time.time()
    sent = []
    while time.time() - start < 6.0:
        c = Clock()
        sim = t0 + (time.time() - start)
        c.clock.sec, c.clock.nanosec = int(sim), int((sim - int(sim)) * 1e9)
        clock_pub.publish(c)
        sent.append(sim)
        peer.spin(0.01)
    subs = peer.node.get_subscriptions_info_by_topic("/clock")
    mine = {i.topic_type for i in ours(subs, ns)}
    others = {i.topic_type for i in subs}
    report(mine == {"rosgraph_msgs/msg/Clock"} and others == {"rosgraph_msgs/msg/Clock"},
           f"sim time: the node subscribes /clock as {sorted(mine)}; every /clock subscriber's type: {sorted(others)}")
    stamps = [s.header.stamp.sec + s.header.stamp.nanosec * 1e-9 for s in peer.status]
    report(bool(stamps) and all(t0 <= s <= sent[-1] + 1e-6 for s in stamps),
           f"sim time: {len(stamps)} status stamps on /clock's time, from {min(stamps, default=0):.2f} s")
    stop_node(node)
    peer.close()


def mission(lqri):
    ns = "/j100_0006"
    peer = Peer("mission_robot", ns)
    robot = Robot(peer.node, ns, stamped=True)
    node = start_node(lqri, ["--ros-args", "-r", f"__ns:={ns}"], "jazzy")
    wait_for_match(peer, robot, 20)
    speeds = []
    peer.send_goal(8.0)
    leg = time.time()
    peer.spin(14.0, robot, until=lambda: (speeds.append((time.time() - leg, robot.v)) or False)
              or (bool(peer.status) and peer.status[-1].state == "arrived"))
    arrived_at = time.time()
    # The cruise before the stop: the fastest of the leg's last 3 s, before it slowed for the
    # goal (the limit is still coming down from V0 early in the leg).
    end = arrived_at - leg
    cruise = max((v for t, v in speeds if end - 3.0 < t), default=0.0)
    peer.spin(10.0, robot)
    after = [(t - arrived_at, v) for t, v, _ in robot.commands if t > arrived_at]
    late = [t for t, _ in after if t > 2.0]
    report(cruise > 0.3 and not late and bool(after) and after[-1][1] == 0.0,
           f"mission: {len(after)} commands after arrival, the last a zero at {after[-1][0] if after else float('nan'):.2f} s; "
           f"{len(late)} from 2 s on")
    peer.send_goal(16.0)
    went = time.time()
    back = peer.spin(10.0, robot, until=lambda: robot.v >= 0.9 * cruise)
    took = time.time() - went
    bar = 0.9 * cruise / 1.0 + 1.0
    report(back and took <= bar, f"mission: cruise {cruise:.3f} m/s; after 10 s standing, back at 90 % in {took:.2f} s (bar {bar:.2f} s)")
    # What a person on board feels, over the legs and the stand between them: one a_w a window
    # on lqri/comfort, finite, and /diagnostics's dose and Annex C class beside it.
    ours_diag = [s for a in peer.diagnostics for s in a.status if s.name.startswith("lqri")]
    values = {kv.key: kv.value for kv in ours_diag[-1].values} if ours_diag else {}
    spent = time.time() - leg
    comforts = [a for t, a in peer.comfort if t >= leg]
    report(abs(len(comforts) - spent) <= 3 and all(math.isfinite(a) and a >= 0 for a in comforts)
           and float(values.get("vdv_ms175", "nan")) > 0 and values.get("comfort_class", "none") != "none",
           f"mission: {len(comforts)} a_w on lqri/comfort over {spent:.1f} s (one a window), last "
           f"{comforts[-1] if comforts else float('nan'):.3f} m/s²; diagnostics VDV {values.get('vdv_ms175')}, "
           f"class {values.get('comfort_class')!r}")
    # lqri_msgs/Status as the built package decodes it carries them too: each a_w one of the
    # topic's (but the last, whose window's message may be on its way), a dose that never falls.
    last = peer.status[-1] if peer.status else None
    doses = [s.vdv_ms175 for s in peer.status]
    heard = set(a for _, a in peer.comfort)
    values = [s.a_w_mps2 for s in peer.status if math.isfinite(s.a_w_mps2)]
    unheard = [a for a in dict.fromkeys(values) if a not in heard and a != values[-1]]
    report(last is not None and bool(values) and not unheard and last.comfort_class != ""
           and all(b >= a for a, b in zip(doses, doses[1:])) and last.vdv_ms175 > 0,
           f"mission: lqri/status a_w {last.a_w_mps2 if last else None} m/s² ({len(unheard)} of {len(set(values))} "
           f"not on lqri/comfort), VDV {last.vdv_ms175 if last else None} (never falling over {len(doses)} "
           f"messages), class {last.comfort_class if last else None!r}")
    stop_node(node)
    peer.close()
    ns = "/j100_0007"
    peer = Peer("mission_limit", ns)
    robot = Robot(peer.node, ns, stamped=True)
    limits = []
    peer.node.create_subscription(SpeedLimit, f"{ns}/speed_limit", lambda m: limits.append((time.time(), m.speed_limit)), LATCHED)
    node = start_node(lqri, ["--mode", "limit", "--ros-args", "-r", f"__ns:={ns}",
                             "-p", "ros.nav2_max_speed_mps:=1.5"], "jazzy")
    wait_for_match(peer, robot, 20)
    # Nav2 (base speed 1.5 m/s, so the regulator sets the limit) drives at up to 1.5 m/s, held to the published limit, for 10 s; then pauses 10 s.
    end = time.time() + 10.0
    while time.time() < end:
        robot.v = min(1.5, limits[-1][1]) if limits else 0.0
        peer.spin(0.01, robot)
    moving = [v for t, v in limits if t > end - 3.0]
    robot.v = 0.0
    paused = time.time()
    peer.spin(10.0, robot)
    standing = [v for t, v in limits if t > paused + 0.1]
    mean_moving = sum(moving) / max(len(moving), 1)
    report(bool(moving) and bool(standing) and min(standing) >= 0.9 * mean_moving,
           f"mission (limit mode): limit {mean_moving:.3f} m/s moving, at least {min(standing, default=float('nan')):.3f} "
           f"over the 10 s standing ({len(standing)} published)")
    stop_node(node)
    peer.close()


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--lqri", required=True)
    parser.add_argument("--domain", type=int, default=88)
    parser.add_argument("--only", help="run only these checks, comma-separated (humble, jazzy, ...)")
    args = parser.parse_args()
    # One domain for every run (each on a namespace of its own), read by rclpy and the node.
    os.environ["ROS_DOMAIN_ID"] = str(args.domain)
    rclpy.init()
    for run in (humble, jazzy, mismatch, limit, sim_time, mission, timing, vector_sum):
        if not args.only or run.__name__ in args.only.split(","):
            run(args.lqri)
    rclpy.shutdown()
    print(f"rclpy_peer: {results['passed']} passed, {results['failed']} failed")
    return 0 if results["failed"] == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
