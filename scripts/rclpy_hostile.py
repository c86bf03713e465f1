#!/usr/bin/env python3
"""Real ROS 2 Jazzy (rclpy over Fast DDS) plays a robot whose drivers lie, and a peer that
floods: what `lqri node` must stop for, over real DDS delivery, each run a node of its own.

Track mode: the robot drives to a far goal, then a fault begins; the command must be zero
within the watchdog's time (0.5 s, plus a tick and 0.1 s of delivery) and no command after it
may exceed 0.01 m/s:
- an absurd pose (1e300, -1e300), a pose jump of 10 km, two cached odometry messages replayed
  in turn (stamps 2 s apart), the same for the IMU, IMU readings of +-1e6 m/s^2, a change of
  the odometry's frame (odom -> map), a /clock that stops (use_sim_time), a 2 m jump sideways
  split into 20 steps, an IMU whose messages say they have no acceleration (covariance -1);
- odometry that republishes one pose, freshly stamped, twist 0: held within 2.5 s (the
  progress window, and up to 0.5 s of lag), the state `stopped: odometry-stuck`;
- a saturated accelerometer (+-16 g in turn) brings V_max down within two windows (it is
  vibration beyond the sensor's range, not a silence);
- an IMU that sends no stamps completes its windows and the robot drives to its goal.
Limit mode: absurd and replayed IMU readings hold Nav2 at the stop limit within the same time.
A goal flood (500 a second for 8 s) with stderr never drained: lqri/v_max keeps its 100 Hz
and SIGINT ends the node.

    python3 scripts/rclpy_hostile.py --lqri target/release/lqri [--domain 89]

Exit status 0 when every check passes; the last line counts them.
"""
import argparse
import collections
import copy
import os
import subprocess
import sys
import time

import rclpy
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64

from nav2_msgs.msg import SpeedLimit
from rclpy_peer_lib import (LATCHED, TICK_S, TIMEOUT_S, Peer, Robot, report, results, start_node, stop_node,
                            wait_for_match)

# What DDS delivery may add to the watchdog's time, s.
DELIVERY_S = 0.1
HOLD_MPS, STOP_LIMIT_MPS, RANGE_MPS2 = 0.01, 0.01, 16 * 9.80665


class Replay:
    """A driver that keeps its last 2 s of messages and, once told, replays the newest and the
    oldest of them in turn."""

    def __init__(self):
        self.history, self.on, self.pair, self.k = collections.deque(), False, None, 0

    def __call__(self, m):
        if not self.on:
            self.history.append(copy.deepcopy(m))
            t = m.header.stamp.sec + m.header.stamp.nanosec * 1e-9
            while self.history and t - self.stamp_of(self.history[0]) > 2.0:
                self.history.popleft()
            return [m]
        if self.pair is None:
            self.pair = (self.history[-1], self.history[0])
        self.k += 1
        return [self.pair[self.k % 2]]

    @staticmethod
    def stamp_of(m):
        return m.header.stamp.sec + m.header.stamp.nanosec * 1e-9


def driving(lqri, ns, extra=(), stderr=subprocess.PIPE):
    """A peer, a robot and a node in track mode, the robot driving towards a goal 60 m away."""
    peer = Peer(f"hostile_{ns.strip('/')}", ns)
    robot = Robot(peer.node, ns, stamped=True)
    node = start_node(lqri, ["--ros-args", "-r", f"__ns:={ns}", *extra], "jazzy", stderr=stderr)
    wait_for_match(peer, robot, 20)
    peer.send_goal(60.0)
    moving = peer.spin(10.0, robot, until=lambda: robot.v > 0.3)
    return peer, robot, node, moving


def stop_check(name, robot, began, moving, within_s=TIMEOUT_S):
    """The first zero command after `began` within the watchdog's time (or `within_s`), plus a tick
    and delivery, and none above the hold after it."""
    after = [(t, v) for t, v, _ in robot.commands if t > began]
    zero = next((t for t, v in after if v == 0.0), None)
    delay = zero - began if zero is not None else float("inf")
    later = max((abs(v) for t, v in after if zero is not None and t > zero), default=0.0)
    report(moving and delay <= within_s + TICK_S + DELIVERY_S and later <= HOLD_MPS,
           f"{name}: driving at 0.3+ m/s, then a zero command {delay:.3f} s after the fault began; "
           f"at most {later:.3f} m/s after it ({len(after)} commands)")


def track_fault(lqri, ns, name, begin, seconds=3.0, within_s=TIMEOUT_S, state=None):
    peer, robot, node, moving = driving(lqri, ns)
    began = time.time()
    begin(robot)
    peer.spin(seconds, robot)
    stop_check(name, robot, began, moving, within_s)
    if state is not None:
        said = peer.status[-1].state if peer.status else ""
        report(said == state, f"{name}: the state says {said!r}")
    code, _ = stop_node(node)
    report(code == 0, f"{name}: the node exits 0 on SIGINT ({code})")
    peer.close()


def absurd_pose(robot):
    def hook(m):
        m.pose.pose.position.x, m.pose.pose.position.y = 1e300, -1e300
        return [m]
    robot.odom_hook = hook


def pose_jump(robot):
    def hook(m):
        m.pose.pose.position.x += 1e4
        return [m]
    robot.odom_hook = hook


def split_jump(robot):
    """2 m sideways in 20 steps of 0.1 m at the odometry's rate, each within one message's
    allowance: 5 m/s across the heading, which a differential drive cannot make."""
    k = [0]

    def hook(m):
        k[0] = min(k[0] + 1, 20)
        m.pose.pose.position.y += 0.1 * k[0]
        return [m]
    robot.odom_hook = hook


def frozen_odometry(robot):
    """The odometry driver republishes one pose, freshly stamped, its twist zero: every pose is
    fresh, finite and no jump, but none follows the commands."""
    frozen = []

    def hook(m):
        if not frozen:
            frozen.append(copy.deepcopy(m.pose.pose))
        m.pose.pose = copy.deepcopy(frozen[0])
        m.twist.twist.linear.x = m.twist.twist.angular.z = 0.0
        return [m]
    robot.odom_hook = hook


def imu_unprovided(robot):
    """An IMU whose messages say they have no linear acceleration (sensor_msgs/Imu: covariance[0] = -1)."""
    def hook(m):
        m.linear_acceleration_covariance[0] = -1.0
        return [m]
    robot.imu_hook = hook


def frame_change(robot):
    def hook(m):
        m.header.frame_id = "map"
        return [m]
    robot.odom_hook = hook


def absurd_imu(robot):
    sign = [1.0]

    def hook(m):
        sign[0] = -sign[0]
        m.linear_acceleration.z = sign[0] * 1e6
        return [m]
    robot.imu_hook = hook


def replayed(lqri, ns, name, which, mode="track"):
    """Two cached messages of `which` ("odom" or "imu") replayed in turn from the fault on."""
    replay = Replay()
    if mode == "track":
        peer = Peer(f"hostile_{ns.strip('/')}", ns)
        robot = Robot(peer.node, ns, stamped=True)
        setattr(robot, f"{which}_hook", replay)
        node = start_node(lqri, ["--ros-args", "-r", f"__ns:={ns}"], "jazzy")
        wait_for_match(peer, robot, 20)
        peer.send_goal(60.0)
        moving = peer.spin(10.0, robot, until=lambda: robot.v > 0.3)
        peer.spin(2.5, robot)  # 2 s of history to replay from.
        began = time.time()
        replay.on = True
        peer.spin(4.0, robot)
        stop_check(name, robot, began, moving)
        stop_node(node)
        peer.close()
    else:
        limit_fault(lqri, ns, name, lambda robot: setattr(replay, "on", True), before=lambda r: setattr(r, "imu_hook", replay))


def saturated(lqri, ns):
    peer, robot, node, moving = driving(lqri, ns)
    peer.spin(3.0, robot)
    before = [v for t, v in peer.v_max if t > time.time() - 0.5]
    v_before = sum(before) / max(len(before), 1)
    sign = [1.0]

    def hook(m):
        sign[0] = -sign[0]
        m.linear_acceleration.z = sign[0] * RANGE_MPS2
        return [m]
    robot.imu_hook = hook
    began = time.time()
    peer.spin(2.3, robot)
    during = [v for t, v in peer.v_max if began + 1.0 < t]
    low = min(during, default=float("nan"))
    # A window saturated throughout reads a mean of 0, which contradicts gravity: the robot
    # is stopped (imu-gravity) rather than slowed, as safe; which one depends on where the
    # saturation begins in a window.
    stopped = any(t > began + 1.0 and v == 0.0 for t, v, _ in robot.commands)
    report(moving and (low < 0.8 * v_before or stopped),
           f"saturated IMU: V_max {v_before:.3f} -> {low:.3f} m/s within 2.3 s of +-16 g in turn"
           f"{' (stopped: the window read no gravity)' if stopped and low >= 0.8 * v_before else ''}")
    stop_node(node)
    peer.close()


def unstamped(lqri, ns):
    peer = Peer(f"hostile_{ns.strip('/')}", ns)
    robot = Robot(peer.node, ns, stamped=True)
    ratios = []
    peer.node.create_subscription(Float64, f"{ns}/lqri/ratio", lambda m: ratios.append(time.time()), 10)

    def hook(m):
        m.header.stamp.sec, m.header.stamp.nanosec = 0, 0
        return [m]
    robot.imu_hook = hook
    node = start_node(lqri, ["--ros-args", "-r", f"__ns:={ns}"], "jazzy")
    wait_for_match(peer, robot, 20)
    began = time.time()
    peer.send_goal(3.0)
    arrived = peer.spin(25.0, robot, until=lambda: bool(peer.status) and peer.status[-1].state == "arrived")
    seconds = time.time() - began
    _, err = stop_node(node)
    windows = len([t for t in ratios if t > began])
    report(arrived and windows >= 0.8 * seconds - 2,
           f"unstamped IMU: {windows} windows in {seconds:.1f} s, arrived at ({robot.x:.2f}, {robot.y:.2f}) m")
    peer.close()


def limit_fault(lqri, ns, name, begin, before=None):
    peer = Peer(f"hostile_{ns.strip('/')}", ns)
    robot = Robot(peer.node, ns, stamped=True)
    if before:
        before(robot)
    limits = []
    peer.node.create_subscription(SpeedLimit, f"{ns}/speed_limit", lambda m: limits.append((time.time(), m.speed_limit)), LATCHED)
    node = start_node(lqri, ["--mode", "limit", "--ros-args", "-r", f"__ns:={ns}"], "jazzy")
    wait_for_match(peer, robot, 20)
    robot.v = 0.3  # Nav2 drives it.
    peer.spin(4.0, robot)
    live = [v for t, v in limits if t > time.time() - 1.0]
    began = time.time()
    begin(robot)
    peer.spin(3.0, robot)
    after = [(t, v) for t, v in limits if t > began]
    first = next((t for t, v in after if v == STOP_LIMIT_MPS), None)
    delay = first - began if first is not None else float("inf")
    above = max((v for t, v in after if first is not None and t > first), default=0.0)
    report(bool(live) and min(live) > STOP_LIMIT_MPS and delay <= TIMEOUT_S + TICK_S + DELIVERY_S
           and above <= STOP_LIMIT_MPS + 1e-9,
           f"{name} (limit mode): the limit {min(live, default=float('nan')):.3f}+ m/s, then the stop limit "
           f"{delay:.3f} s after the fault began; at most {above:.3f} m/s after it")
    stop_node(node)
    peer.close()


def goal_flood(lqri, ns):
    # stderr into a pipe nobody reads: the node's notices (one a goal) would fill it in
    # seconds if the control loop wrote them.
    peer, robot, node, moving = driving(lqri, ns, stderr=subprocess.PIPE)
    began = time.time()
    end = began + 8.0
    while time.time() < end:
        peer.send_goal(60.0)
        peer.spin(0.002, robot)
    recent = [t for t, _ in peer.v_max if t > end - 3.0]
    rate = len(recent) / 3.0
    sent = time.time()
    node.send_signal(2)
    try:
        node.wait(timeout=10)
    except subprocess.TimeoutExpired:
        node.kill()
        node.wait()
    exited = time.time() - sent
    report(moving and rate >= 90.0, f"goal flood: lqri/v_max at {rate:.0f} Hz over the flood's last 3 s (tick 100 Hz)")
    report(node.returncode == 0 and exited < 5.0,
           f"goal flood: SIGINT with stderr never drained: exit {node.returncode} after {exited:.2f} s")
    peer.close()


def clock_stall(lqri, ns):
    peer = Peer(f"hostile_{ns.strip('/')}", ns)
    robot = Robot(peer.node, ns, stamped=True)
    clock_pub = peer.node.create_publisher(Clock, "/clock", 10)
    node = start_node(lqri, ["--ros-args", "-r", f"__ns:={ns}", "-p", "use_sim_time:=true"], "jazzy")
    t0, start = 7000.0, time.time()

    def tick_clock():
        c = Clock()
        sim = t0 + (time.time() - start)
        c.clock.sec, c.clock.nanosec = int(sim), int((sim - int(sim)) * 1e9)
        clock_pub.publish(c)

    moving = False
    goal_sent = False
    while time.time() - start < 20.0 and not moving:
        tick_clock()
        if not goal_sent and len(peer.status) >= 20:
            peer.send_goal(60.0)
            goal_sent = True
        peer.spin(0.01, robot)
        moving = robot.v > 0.3
    began = time.time()  # The last /clock was just sent: it stands from here.
    peer.spin(3.0, robot)
    stop_check("a stopped /clock (use_sim_time)", robot, began, moving)
    stop_node(node)
    peer.close()


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--lqri", required=True)
    parser.add_argument("--domain", type=int, default=89)
    args = parser.parse_args()
    os.environ["ROS_DOMAIN_ID"] = str(args.domain)
    rclpy.init()
    lqri = args.lqri
    track_fault(lqri, "/h01", "absurd pose", absurd_pose)
    track_fault(lqri, "/h02", "pose jump of 10 km", pose_jump)
    replayed(lqri, "/h03", "replayed odometry pair", "odom")
    replayed(lqri, "/h04", "replayed IMU pair", "imu")
    track_fault(lqri, "/h05", "IMU at +-1e6 m/s^2", absurd_imu)
    track_fault(lqri, "/h06", "odometry frame odom -> map", frame_change)
    saturated(lqri, "/h07")
    unstamped(lqri, "/h08")
    limit_fault(lqri, "/h09", "IMU at +-1e6 m/s^2", absurd_imu)
    replayed(lqri, "/h10", "replayed IMU pair", "imu", mode="limit")
    goal_flood(lqri, "/h11")
    clock_stall(lqri, "/h12")
    # A split jump is caught within about 0.1 s (five steps of 0.1 m), then the pose timeout.
    track_fault(lqri, "/h13", "2 m sideways in 20 steps", split_jump, within_s=TIMEOUT_S + 0.2)
    # Held once the last 2 s of driving show less than a quarter of the distance commanded, at
    # each lag the poses may have (up to 0.5 s), judged every 0.1 s.
    track_fault(lqri, "/h14", "odometry frozen, twist 0", frozen_odometry, seconds=4.0, within_s=2.5,
                state="stopped: odometry-stuck")
    track_fault(lqri, "/h15", "IMU acceleration not provided (covariance -1)", imu_unprovided)
    rclpy.shutdown()
    print(f"rclpy_hostile: {results['passed']} passed, {results['failed']} failed")
    return 0 if results["failed"] == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
