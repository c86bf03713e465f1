#!/usr/bin/env python3
"""An independent DDS implementation plays the robot for `lqri node`.

Cyclone DDS's Python binding, with the ROS 2 message types written out here as IDL
structures (ROS 2 names them `sensor_msgs::msg::dds_::Imu_` and so on, and puts topics under
`rt/`), is the robot: it publishes IMU and odometry, integrates the commands it receives
into its pose, and shakes its IMU in proportion to its speed. It checks that

1. in track mode the node drives it to the goal, every command is finite and within the
   V_max of its own tick (from the status) and V_max within V_lim;
2. when it stops publishing the IMU, the command is zero within the watchdog's 0.5 s plus
   one tick;
3. in limit mode the node publishes absolute `nav2_msgs/SpeedLimit` messages equal to V_max,
   which come down when the robot vibrates, and the stop limit (never 0, which Nav2 reads
   as "no limit") when the IMU goes silent;
4. ROS 2's habits: `--ros-args -r __ns:=` sets the namespace and a parameter file the mode;
   `/diagnostics` arrives at 1 Hz with the state; `lqri/ratio` and `lqri/v_max` arrive as
   `std_msgs/msg/Float64`; `--record` writes an MCAP that rosbags reads with every topic;
   with `use_sim_time` the node's stamps follow a published `/clock` and it waits while the
   clock stands still; a goal in a frame other than the odometry's is refused;
5. a speed limit from Nav2's speed filter, remapped to the node's `speed_limit_in`, caps the
   published limit, and its end (0) gives the node's own back.

    python3 scripts/dds_peer.py --lqri target/release/lqri [--domain 77]

Exit status 0 when every check passes.
"""
import argparse
import math
import os
from pathlib import Path
import random
import subprocess
import tempfile
import sys
import time
from dataclasses import dataclass, field

from cyclonedds.core import Qos, Policy
from cyclonedds.domain import DomainParticipant
from cyclonedds.idl import IdlStruct
from cyclonedds.idl.annotations import final
from cyclonedds.idl.types import array, float64, int32, sequence, uint8, uint32, uint64
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration

# The message types, written out as the ROS 2 IDL lays them out (CDR has no field names: order
# is layout). They are alike because the messages are, and are kept apart from the Rust structs
# of lqri-msgs on purpose: this peer is an independent reading of the same definitions.


@final
@dataclass
class Time(IdlStruct, typename="builtin_interfaces::msg::dds_::Time_"):
    sec: int32 = 0
    nanosec: uint32 = 0


@final
@dataclass
class Header(IdlStruct, typename="std_msgs::msg::dds_::Header_"):
    stamp: Time = field(default_factory=Time)
    frame_id: str = ""


@final
@dataclass
class Vector3(IdlStruct, typename="geometry_msgs::msg::dds_::Vector3_"):
    x: float64 = 0.0
    y: float64 = 0.0
    z: float64 = 0.0


@final
@dataclass
class Point(IdlStruct, typename="geometry_msgs::msg::dds_::Point_"):
    x: float64 = 0.0
    y: float64 = 0.0
    z: float64 = 0.0


@final
@dataclass
class Quaternion(IdlStruct, typename="geometry_msgs::msg::dds_::Quaternion_"):
    x: float64 = 0.0
    y: float64 = 0.0
    z: float64 = 0.0
    w: float64 = 1.0


@final
@dataclass
class Pose(IdlStruct, typename="geometry_msgs::msg::dds_::Pose_"):
    position: Point = field(default_factory=Point)
    orientation: Quaternion = field(default_factory=Quaternion)


@final
@dataclass
class PoseWithCovariance(IdlStruct, typename="geometry_msgs::msg::dds_::PoseWithCovariance_"):
    pose: Pose = field(default_factory=Pose)
    covariance: array[float64, 36] = field(default_factory=lambda: [0.0] * 36)


@final
@dataclass
class Twist(IdlStruct, typename="geometry_msgs::msg::dds_::Twist_"):
    linear: Vector3 = field(default_factory=Vector3)
    angular: Vector3 = field(default_factory=Vector3)


@final
@dataclass
class TwistWithCovariance(IdlStruct, typename="geometry_msgs::msg::dds_::TwistWithCovariance_"):
    twist: Twist = field(default_factory=Twist)
    covariance: array[float64, 36] = field(default_factory=lambda: [0.0] * 36)


@final
@dataclass
class TwistStamped(IdlStruct, typename="geometry_msgs::msg::dds_::TwistStamped_"):
    header: Header = field(default_factory=Header)
    twist: Twist = field(default_factory=Twist)


@final
@dataclass
class Imu(IdlStruct, typename="sensor_msgs::msg::dds_::Imu_"):
    header: Header = field(default_factory=Header)
    orientation: Quaternion = field(default_factory=Quaternion)
    orientation_covariance: array[float64, 9] = field(default_factory=lambda: [-1.0] + [0.0] * 8)
    angular_velocity: Vector3 = field(default_factory=Vector3)
    angular_velocity_covariance: array[float64, 9] = field(default_factory=lambda: [0.0] * 9)
    linear_acceleration: Vector3 = field(default_factory=Vector3)
    linear_acceleration_covariance: array[float64, 9] = field(default_factory=lambda: [0.0] * 9)


@final
@dataclass
class Odometry(IdlStruct, typename="nav_msgs::msg::dds_::Odometry_"):
    header: Header = field(default_factory=Header)
    child_frame_id: str = ""
    pose: PoseWithCovariance = field(default_factory=PoseWithCovariance)
    twist: TwistWithCovariance = field(default_factory=TwistWithCovariance)


@final
@dataclass
class SpeedLimit(IdlStruct, typename="nav2_msgs::msg::dds_::SpeedLimit_"):
    header: Header = field(default_factory=Header)
    percentage: bool = False
    speed_limit: float64 = 0.0


@final
@dataclass
class Status(IdlStruct, typename="lqri_msgs::msg::dds_::Status_"):
    header: Header = field(default_factory=Header)
    ratio: float64 = 0.0
    v_max: float64 = 0.0
    mode: str = ""
    state: str = ""
    surface: str = ""
    rejected_imu_samples: uint64 = 0
    rejected_poses: uint64 = 0
    discarded_windows: uint64 = 0
    warning: str = ""
    a_w_mps2: float64 = 0.0
    vdv_ms175: float64 = 0.0
    comfort_class: str = ""


@final
@dataclass
class PoseStamped(IdlStruct, typename="geometry_msgs::msg::dds_::PoseStamped_"):
    header: Header = field(default_factory=Header)
    pose: Pose = field(default_factory=Pose)


@final
@dataclass
class Float64(IdlStruct, typename="std_msgs::msg::dds_::Float64_"):
    data: float64 = 0.0


@final
@dataclass
class Clock(IdlStruct, typename="rosgraph_msgs::msg::dds_::Clock_"):
    clock: Time = field(default_factory=Time)


@final
@dataclass
class KeyValue(IdlStruct, typename="diagnostic_msgs::msg::dds_::KeyValue_"):
    key: str = ""
    value: str = ""


@final
@dataclass
class DiagnosticStatus(IdlStruct, typename="diagnostic_msgs::msg::dds_::DiagnosticStatus_"):
    level: uint8 = 0
    name: str = ""
    message: str = ""
    hardware_id: str = ""
    values: sequence[KeyValue] = field(default_factory=list)


@final
@dataclass
class DiagnosticArray(IdlStruct, typename="diagnostic_msgs::msg::dds_::DiagnosticArray_"):
    header: Header = field(default_factory=Header)
    status: sequence[DiagnosticStatus] = field(default_factory=list)


RELIABLE = Qos(Policy.Reliability.Reliable(duration(milliseconds=100)), Policy.History.KeepLast(50))
BEST_EFFORT = Qos(Policy.Reliability.BestEffort, Policy.History.KeepLast(10))
LATCHED = Qos(Policy.Reliability.Reliable(duration(milliseconds=100)), Policy.Durability.TransientLocal,
              Policy.History.KeepLast(1))
IMU_HZ, ODOM_HZ, V_LIM, TIMEOUT, TICK = 60.0, 50.0, 2.0, 0.5, 0.01

results = {"passed": 0, "failed": 0}


def report(ok, text):
    results["passed" if ok else "failed"] += 1
    print(f"{'ok  ' if ok else 'FAIL'} {text}", flush=True)


def stamp_at(t):
    return Time(sec=int(t), nanosec=int((t - int(t)) * 1e9))


def stamp_now():
    return stamp_at(time.time())


def key(t):
    return (t.sec, t.nanosec)


class Robot:
    """A kinematic differential-drive robot whose IMU shakes with its speed."""

    def __init__(self, dp, prefix, gravity=9.81, shake=None, clock=time.time):
        # gravity: what the driver leaves of g on z (0 for a driver that removes it); shake: a
        # fixed vibration amplitude, m/s², instead of one proportional to speed; clock: the
        # time the robot stamps by (simulated time for a use_sim_time node).
        self.gravity, self.shake, self.clock = gravity, shake, clock
        # A stock J100's topics (the node's defaults).
        self.imu_w = DataWriter(dp, Topic(dp, f"rt{prefix}/platform/sensors/imu_0/data", Imu), qos=BEST_EFFORT)
        self.odom_w = DataWriter(dp, Topic(dp, f"rt{prefix}/platform/odom/filtered", Odometry), qos=RELIABLE)
        self.x = self.y = self.theta = self.v = self.w = 0.0
        self.rng = random.Random(7)
        self.t = 0.0
        # An IMU stamps its samples by its own clock: the nominal sample times.
        self.wall0, self.samples = clock(), 0

    def step(self, dt, v_cmd, w_cmd, imu_on):
        self.v, self.w = v_cmd, w_cmd
        self.x += self.v * math.cos(self.theta) * dt
        self.y += self.v * math.sin(self.theta) * dt
        self.theta += self.w * dt
        self.t += dt
        if imu_on:
            # A 15 Hz body mode excited in proportion to speed, plus sensor noise: r = 0.1 at
            # 0.65 m/s.
            t_sample = self.samples / IMU_HZ
            self.samples += 1
            amplitude = 10.0 * abs(self.v) if self.shake is None else self.shake
            az = self.gravity + amplitude * math.sin(2 * math.pi * 15.0 * t_sample) + self.rng.gauss(0, 0.05)
            self.imu_w.write(Imu(header=Header(stamp=stamp_at(self.wall0 + t_sample), frame_id="imu_link"),
                                 linear_acceleration=Vector3(z=az)))

    def publish_odom(self):
        q = Quaternion(z=math.sin(self.theta / 2), w=math.cos(self.theta / 2))
        self.odom_w.write(Odometry(header=Header(stamp=stamp_at(self.clock()), frame_id="odom"), child_frame_id="base_link",
                                   pose=PoseWithCovariance(pose=Pose(position=Point(x=self.x, y=self.y), orientation=q)),
                                   twist=TwistWithCovariance(twist=Twist(linear=Vector3(x=self.v),
                                                                         angular=Vector3(z=self.w)))))


def start_node(lqri, domain, args):
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain))
    return subprocess.Popen([lqri, "node", *args], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def stop_node(proc):
    proc.send_signal(2)
    try:
        out, err = proc.communicate(timeout=10)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, err = proc.communicate()
    return proc.returncode, err


def wait_matched(reader, seconds=20.0):
    deadline = time.time() + seconds
    while time.time() < deadline:
        if reader.get_subscription_matched_status().current_count > 0:
            return True
        time.sleep(0.01)
    return False


def track(lqri, domain):
    dp = DomainParticipant(domain)
    robot = Robot(dp, "")
    cmd_r = DataReader(dp, Topic(dp, "rt/cmd_vel", TwistStamped), qos=RELIABLE)
    status_r = DataReader(dp, Topic(dp, "rt/lqri/status", Status), qos=RELIABLE)
    node = start_node(lqri, domain, ["--cmd-type", "twist-stamped", "--goal", "3,0"])
    report(wait_matched(cmd_r), "track: the node's cmd_vel matched a Cyclone DDS reader")
    v_max_at, commands, states = {}, [], []
    v_cmd = w_cmd = 0.0
    start = last = time.time()
    next_imu = next_odom = 0.0
    imu_on, muted_at, stopped_at, arrived = True, None, None, False
    while time.time() - start < 20.0:
        now = time.time()
        for s in status_r.take(N=1000):
            v_max_at[key(s.header.stamp)] = s.v_max
            if not states or states[-1] != s.state:
                states.append(s.state)
            arrived |= s.state == "arrived"
        for c in cmd_r.take(N=1000):
            commands.append((c.twist.linear.x, c.twist.angular.z, key(c.header.stamp), now))
            v_cmd, w_cmd = c.twist.linear.x, c.twist.angular.z
            if muted_at and stopped_at is None and v_cmd == 0.0:
                stopped_at = now
        if arrived and muted_at is None:
            # Arrived: drive off again by moving the goal is not needed; silence the IMU while
            # the node still holds the robot, and check the watchdog takes over.
            imu_on, muted_at = False, now
        t = now - start
        robot.step(now - last, v_cmd, w_cmd, False)
        while imu_on and next_imu <= t:
            robot.step(0.0, v_cmd, w_cmd, True)
            next_imu += 1 / IMU_HZ
        if next_odom <= t:
            robot.publish_odom()
            next_odom += 1 / ODOM_HZ
        last = now
        if muted_at and now - muted_at > 2.0:
            break
        time.sleep(0.002)
    code, err = stop_node(node)
    time.sleep(0.3)
    for c in cmd_r.take(N=1000):
        commands.append((c.twist.linear.x, c.twist.angular.z, key(c.header.stamp), time.time()))
    report(arrived and math.hypot(robot.x - 3.0, robot.y) < 0.15,
           f"track: arrived at ({robot.x:.3f}, {robot.y:.3f}) m, goal (3, 0)")
    finite = all(math.isfinite(v) and math.isfinite(w) for v, w, _, _ in commands)
    paired = [(v, v_max_at[k]) for v, _, k, _ in commands if k in v_max_at]
    within = all(abs(v) <= vm + 1e-9 and vm <= V_LIM + 1e-12 for v, vm in paired)
    report(finite and within and len(paired) > 0.9 * len(commands) > 50,
           f"track: {len(commands)} commands finite, {len(paired)} checked |v| <= V_max <= V_lim")
    report("stopped: imu-stale" in states, f"track: states {states}")
    # The node was holding the robot at the goal: the command was already zero, so the
    # check is the state's change, seen on the status topic.
    report(code == 0 and commands and commands[-1][0] == 0.0, f"track: clean exit ({code}) with a final zero command")
    dp = None
    return err


def moving_watchdog(lqri, domain):
    dp = DomainParticipant(domain)
    robot = Robot(dp, "")
    cmd_r = DataReader(dp, Topic(dp, "rt/cmd_vel", Twist), qos=RELIABLE)
    node = start_node(lqri, domain, ["--goal", "50,0"])
    report(wait_matched(cmd_r), "watchdog: the node's cmd_vel (Twist) matched")
    v_cmd = w_cmd = 0.0
    start = last = time.time()
    next_imu = next_odom = 0.0
    muted_at = stopped_at = None
    moving, top = False, 0.0
    while time.time() - start < 15.0 and stopped_at is None:
        now = time.time()
        for c in cmd_r.take(N=1000):
            v_cmd, w_cmd = c.linear.x, c.angular.z
            moving |= v_cmd > 0.1
            top = max(top, v_cmd)
            if muted_at and v_cmd == 0.0 and stopped_at is None:
                stopped_at = now
        t = now - start
        robot.step(now - last, v_cmd, w_cmd, False)
        if moving and muted_at is None and t > 5.0:
            muted_at = last_imu
        while muted_at is None and next_imu <= t:
            robot.step(0.0, v_cmd, w_cmd, True)
            last_imu = time.time()
            next_imu += 1 / IMU_HZ
        if next_odom <= t:
            robot.publish_odom()
            next_odom += 1 / ODOM_HZ
        last = now
        time.sleep(0.001)
    stop_node(node)
    delay = (stopped_at - muted_at) if stopped_at and muted_at else float("inf")
    report(moving and delay <= TIMEOUT + TICK + 0.05,
           f"watchdog: driving at up to {top:.2f} m/s; zero command {delay:.3f} s after the last IMU message "
           f"(timeout {TIMEOUT} s + one {TICK} s tick)")


def limit(lqri, domain):
    dp = DomainParticipant(domain)
    robot = Robot(dp, "/j100_0001")
    lim_r = DataReader(dp, Topic(dp, "rt/j100_0001/speed_limit", SpeedLimit), qos=LATCHED)
    status_r = DataReader(dp, Topic(dp, "rt/j100_0001/lqri/status", Status), qos=RELIABLE)
    node = start_node(lqri, domain, ["--namespace", "j100_0001", "--mode", "limit", "--config", nav2_config()])
    report(wait_matched(lim_r), "limit: the node's speed_limit matched a Cyclone DDS reader")
    v_max_at, limits = {}, []
    cap = 1.0
    start = last = time.time()
    next_imu = next_odom = 0.0
    muted_at = None
    while time.time() - start < 16.0:
        now = time.time()
        for s in status_r.take(N=1000):
            v_max_at[key(s.header.stamp)] = (s.v_max, s.state)
        for m in lim_r.take(N=1000):
            limits.append((m.speed_limit, m.percentage, key(m.header.stamp), now))
            cap = m.speed_limit
        # Nav2's part: drive at 1 m/s, capped by the limit.
        t = now - start
        robot.step(now - last, min(1.0, cap), 0.0, False)
        if muted_at is None and t > 12.0:
            muted_at = now
        while muted_at is None and next_imu <= t:
            robot.step(0.0, min(1.0, cap), 0.0, True)
            next_imu += 1 / IMU_HZ
        if next_odom <= t:
            robot.publish_odom()
            next_odom += 1 / ODOM_HZ
        last = now
        time.sleep(0.002)
    stop_node(node)
    absolute = all(not p and 0.0 < v <= V_LIM for v, p, _, _ in limits)
    paired = [(v, v_max_at[k]) for v, _, k, _ in limits if k in v_max_at]
    follows = all((abs(v - max(vm, 0.01)) < 1e-12) if st.startswith("limiting") else v == 0.01
                  for v, (vm, st) in paired)
    report(absolute and follows and len(paired) > 0.9 * len(limits) > 20,
           f"limit: {len(limits)} absolute limits in (0, V_lim], {len(paired)} equal to their tick's V_max")
    moving = [v for v, _, _, t in limits if t < muted_at and v > 0.01]
    report(moving and min(moving) < 0.9, f"limit: vibration brings the limit down to {min(moving):.3f} m/s")
    after = [(v, t) for v, _, _, t in limits if t > muted_at]
    stop_t = next((t for v, t in after if v == 0.01), None)
    delay = stop_t - muted_at if stop_t else float("inf")
    report(delay <= TIMEOUT + TICK + 0.1 and after[-1][0] == 0.01,
           f"limit: IMU silent, stop limit 0.01 m/s {delay:.3f} s later (never 0, Nav2's no-limit)")


def nav2_config():
    """A node configuration for a Nav2 whose base speed (2.5 m/s) is above V_lim, so the
    published limit is V_max itself."""
    path = os.path.join(tempfile.mkdtemp(), "nav2.toml")
    with open(path, "w") as f:
        f.write("[ros]\nnav2_max_speed_mps = 2.5\n")
    return path


def drive(robot, seconds, take):
    """Run `robot` in real time for `seconds`: each turn `take(t)` reads what arrived and
    returns the command (v, w); the robot moves by it, its IMU publishes at IMU_HZ and its
    odometry at ODOM_HZ."""
    start = last = time.time()
    next_imu = next_odom = 0.0
    while time.time() - start < seconds:
        now = time.time()
        t = now - start
        v, w = take(t)
        robot.step(now - last, v, w, False)
        while next_imu <= t:
            robot.step(0.0, v, w, True)
            next_imu += 1 / IMU_HZ
        if next_odom <= t:
            robot.publish_odom()
            next_odom += 1 / ODOM_HZ
        last = now
        time.sleep(0.002)


def seen_states(status_r, states, t):
    """Appends each new state of the status messages waiting on `status_r`, with `t`."""
    for s in status_r.take(N=1000):
        if not states or states[-1][0] != s.state:
            states.append((s.state, t))


def drive_nav2(robot, lim_r, status_r, seconds):
    """Nav2's part for `seconds`: drive at 1 m/s under the latest limit (0 = no limit, as
    Nav2 reads it); returns the limits and the states seen."""
    limits, states, cap = [], [], [1.0]

    def take(t):
        seen_states(status_r, states, t)
        for m in lim_r.take(N=1000):
            limits.append(m.speed_limit)
            cap[0] = m.speed_limit if m.speed_limit != 0.0 else 1.0
        return min(1.0, cap[0]), 0.0

    drive(robot, seconds, take)
    return limits, states


def strong_vibration(lqri, domain):
    """The roughest ground: V_max is driven to its floor; the limit must never be 0 (Nav2's
    no-limit) nor below the stop limit."""
    dp = DomainParticipant(domain)
    robot = Robot(dp, "", shake=40.0)
    lim_r = DataReader(dp, Topic(dp, "rt/speed_limit", SpeedLimit), qos=LATCHED)
    status_r = DataReader(dp, Topic(dp, "rt/lqri/status", Status), qos=RELIABLE)
    node = start_node(lqri, domain, ["--mode", "limit", "--config", nav2_config()])
    report(wait_matched(lim_r), "strong vibration: the node's speed_limit matched a Cyclone DDS reader")
    limits, states = drive_nav2(robot, lim_r, status_r, 8.0)
    stop_node(node)
    names = [s for s, _ in states]
    report(len(limits) > 20 and min(limits) >= 0.01,
           f"strong vibration: {len(limits)} limits, lowest {min(limits, default=float('nan')):.3f} m/s (never 0, "
           f"Nav2's no-limit); states {names}")
    report("limiting: at floor" in names, "strong vibration: the regulator at its floor is a named state")


def gravity_removed(lqri, domain):
    """An IMU driver that removes gravity: with the default setting the node stops the robot
    and says which setting fits; with imu.gravity = "removed" it drives."""
    for configured in (False, True):
        dp = DomainParticipant(domain)
        robot = Robot(dp, "", gravity=0.0, shake=0.3)
        cmd_r = DataReader(dp, Topic(dp, "rt/cmd_vel", Twist), qos=RELIABLE)
        status_r = DataReader(dp, Topic(dp, "rt/lqri/status", Status), qos=RELIABLE)
        args = ["--goal", "20,0"]
        if configured:
            path = os.path.join(tempfile.mkdtemp(), "removed.toml")
            with open(path, "w") as f:
                f.write('[controller.imu]\ngravity = "removed"\n')
            args += ["--config", path]
        node = start_node(lqri, domain, args)
        report(wait_matched(cmd_r), f"gravity removed ({'configured' if configured else 'default'}): cmd_vel matched")
        states, top, cmd = [], [0.0], [0.0, 0.0]

        def take(t):
            seen_states(status_r, states, t)
            for c in cmd_r.take(N=1000):
                cmd[:] = [c.linear.x, c.angular.z]
                top[0] = max(top[0], abs(c.linear.x))
            return cmd[0], cmd[1]

        drive(robot, 5.0, take)
        top, v_cmd = top[0], cmd[0]
        _, err = stop_node(node)
        if configured:
            names = [s for s, _ in states]
            report("stopped: imu-gravity" not in names and top > 0.3,
                   f"gravity removed, imu.gravity = \"removed\": drives (top command {top:.2f} m/s), states {names}")
        else:
            when = next((t for s, t in states if s == "stopped: imu-gravity"), None)
            named = 'controller.imu.gravity = "removed"' in err
            report(when is not None and when <= 2.0 and named and abs(v_cmd) == 0.0,
                   f"gravity removed, default setting: 'stopped: imu-gravity' after {when if when is None else round(when, 3)} s, "
                   f"the fix on stderr: {named}")
        domain += 1


def conventions(lqri, domain):
    """`-r __ns:=` sets the namespace and a ROS 2 parameter file the mode; /diagnostics at
    1 Hz; lqri/ratio and lqri/v_max as std_msgs/Float64; --record read back by rosbags."""
    from mcap.reader import make_reader
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    ns, d = "/j100_0003", tempfile.mkdtemp()
    params, rec = os.path.join(d, "lqri.yaml"), os.path.join(d, "run.mcap")
    with open(params, "w") as f:
        f.write("/**:\n  ros__parameters:\n    ros:\n      mode: limit\n      nav2_max_speed_mps: 2.5\n")
    dp = DomainParticipant(domain)
    robot = Robot(dp, ns)
    lim_r = DataReader(dp, Topic(dp, f"rt{ns}/speed_limit", SpeedLimit), qos=LATCHED)
    status_r = DataReader(dp, Topic(dp, f"rt{ns}/lqri/status", Status), qos=RELIABLE)
    diag_r = DataReader(dp, Topic(dp, "rt/diagnostics", DiagnosticArray), qos=RELIABLE)
    ratio_r = DataReader(dp, Topic(dp, f"rt{ns}/lqri/ratio", Float64), qos=RELIABLE)
    vmax_r = DataReader(dp, Topic(dp, f"rt{ns}/lqri/v_max", Float64), qos=RELIABLE)
    comfort_r = DataReader(dp, Topic(dp, f"rt{ns}/lqri/comfort", Float64), qos=RELIABLE)
    started = time.time()
    node = start_node(lqri, domain, ["--record", rec, "--ros-args", "-r", f"__ns:={ns}", "--params-file", params])
    report(wait_matched(lim_r), f"ros-args: {ns}/speed_limit matched (-r __ns:= set the namespace, the params file limit mode)")
    diags, ratios, vmaxes, limits, comforts, statuses = [], [], [], [], [], []

    def take(t):
        comforts.extend(m.data for m in comfort_r.take(N=100))
        statuses.extend(status_r.take(N=1000))
        limits.extend(m.speed_limit for m in lim_r.take(N=1000))
        diags.extend((time.time(), a) for a in diag_r.take(N=100))
        ratios.extend(m.data for m in ratio_r.take(N=100))
        vmaxes.extend(m.data for m in vmax_r.take(N=1000))
        return min(1.0, limits[-1] if limits else 1.0), 0.0

    drive(robot, 7.0, take)
    _, err = stop_node(node)
    ended = time.time()
    ours = [(t, st) for t, a in diags for st in a.status if st.name.startswith("lqri:")]
    gaps = [b[0] - a[0] for a, b in zip(ours, ours[1:])]
    values = {kv.key: kv.value for kv in ours[-1][1].values} if ours else {}
    level = ours[-1][1].level if ours else None
    report(len(ours) >= 5 and all(0.8 <= g <= 1.2 for g in gaps) and values.get("state", "").startswith("limiting")
           and level in (0, 1, 2) and abs(float(values.get("imu_rate_hz", "nan")) - IMU_HZ) < 0.1 * IMU_HZ,
           f"diagnostics: {len(ours)} reports, {min(gaps, default=0):.3f}–{max(gaps, default=0):.3f} s apart, level {level}, "
           f"state {values.get('state')!r}, IMU {values.get('imu_rate_hz')} Hz, name {ours[-1][1].name if ours else None!r}")
    report(len(ratios) >= 5 and all(math.isfinite(r) and r > 0 for r in ratios)
           and len(vmaxes) > 300 and all(0 < v <= V_LIM for v in vmaxes),
           f"Float64: {len(ratios)} on lqri/ratio (one a window, last {ratios[-1] if ratios else None}), "
           f"{len(vmaxes)} on lqri/v_max within (0, V_lim]")
    comfort_check(comforts, len(ratios), values, statuses)
    want = {
        f"{ns}/platform/sensors/imu_0/data": "sensor_msgs/msg/Imu",
        f"{ns}/platform/odom/filtered": "nav_msgs/msg/Odometry",
        f"{ns}/speed_limit": "nav2_msgs/msg/SpeedLimit",
        f"{ns}/lqri/status": "lqri_msgs/msg/Status",
        f"{ns}/lqri/ratio": "std_msgs/msg/Float64",
        f"{ns}/lqri/v_max": "std_msgs/msg/Float64",
        f"{ns}/lqri/comfort": "std_msgs/msg/Float64",
        "/diagnostics": "diagnostic_msgs/msg/DiagnosticArray",
    }
    counts, times, types = {}, [], {}
    try:
        with AnyReader([Path(rec)], default_typestore=get_typestore(Stores.ROS2_HUMBLE)) as r:
            types = {c.topic: c.msgtype for c in r.connections}
            for conn, t, raw in r.messages():
                r.deserialize(raw, conn.msgtype)
                counts[conn.topic] = counts.get(conn.topic, 0) + 1
                times.append(t * 1e-9)
        with open(rec, "rb") as f:
            meta = {m.name: m.metadata for m in make_reader(f).iter_metadata()}
    except Exception as e:  # the check reports any reader failure
        report(False, f"record: rosbags cannot read {rec}: {e}")
        return
    every = all(types.get(t) == ty and counts.get(t, 0) > 0 for t, ty in want.items())
    wall = bool(times) and started - 1 <= min(times) and max(times) <= ended + 1
    lq = meta.get("lqri", {})
    report(every and wall and lq.get("version") and 'mode = "limit"' in lq.get("configuration", "") and "wrote" in err,
           f"record: rosbags reads {sum(counts.values())} messages on {len(counts)} topics "
           f"({', '.join(f'{t} {counts.get(t, 0)}' for t in want)}), wall-clock times {wall}, metadata {sorted(lq)}")


def comfort_check(comforts, windows, values, statuses):
    """What a person on board feels, whichever the measure: one a_w a window on lqri/comfort,
    /diagnostics's last a_w_mps2, dose and Annex C class, and lqri/status's fields for them
    (each a_w it gave one of the topic's)."""
    report(len(comforts) >= 5 and abs(len(comforts) - windows) <= 1 and all(math.isfinite(a) and a > 0 for a in comforts)
           and values.get("measure") == "ratio" and float(values.get("vdv_ms175", "nan")) > 0
           and values.get("comfort_class", "none") != "none",
           f"comfort: {len(comforts)} a_w on lqri/comfort (last {comforts[-1] if comforts else None} m/s²), "
           f"diagnostics a_w {values.get('a_w_mps2')}, VDV {values.get('vdv_ms175')}, class {values.get('comfort_class')!r}")
    status = statuses[-1] if statuses else None
    unheard = status_aw_unheard(statuses, comforts)
    report(status is not None and not unheard and math.isfinite(status.ratio)
           and status.vdv_ms175 > 0 and status.comfort_class != "",
           f"comfort: lqri/status a_w {status.a_w_mps2 if status else None} m/s² (of {len(statuses)} messages, "
           f"{len(unheard)} a_w not on lqri/comfort), VDV {status.vdv_ms175 if status else None}, "
           f"class {status.comfort_class if status else None!r}, ratio {status.ratio if status else None}")


def status_aw_unheard(statuses, comforts):
    """The a_w values lqri/status gave that lqri/comfort did not (but for the last, whose
    window's message may still be on its way)."""
    seen = set(comforts)
    values = [s.a_w_mps2 for s in statuses if math.isfinite(s.a_w_mps2)]
    return [a for a in dict.fromkeys(values) if a not in seen and a != values[-1]]


def sim_time(lqri, domain):
    """With use_sim_time the node's stamps follow /clock, and it waits while the clock stands
    still, but for one stop once it has stood longer than the watchdog's 0.5 s."""
    dp = DomainParticipant(domain)
    sim = {"t": 5000.0}
    clock_w = DataWriter(dp, Topic(dp, "rt/clock", Clock), qos=RELIABLE)
    robot = Robot(dp, "", clock=lambda: sim["t"])
    cmd_r = DataReader(dp, Topic(dp, "rt/cmd_vel", TwistStamped), qos=RELIABLE)
    node = start_node(lqri, domain, ["--cmd-type", "twist-stamped", "--goal", "3,0", "--ros-args", "-p", "use_sim_time:=true"])
    report(wait_matched(cmd_r), "use_sim_time: cmd_vel matched")
    commands = []
    start = last = time.time()
    next_imu = next_odom = 0.0
    pause = (4.0, 5.0)
    v_cmd = w_cmd = 0.0
    while time.time() - start < 8.0:
        now = time.time()
        wall_t = now - start
        paused = pause[0] <= wall_t < pause[1]
        dt = 0.0 if paused else now - last
        sim["t"] += dt
        clock_w.write(Clock(clock=stamp_at(sim["t"])))
        for c in cmd_r.take(N=1000):
            commands.append((c.header.stamp.sec + c.header.stamp.nanosec * 1e-9, sim["t"], wall_t, c.twist.linear.x))
            v_cmd, w_cmd = c.twist.linear.x, c.twist.angular.z
        robot.step(dt, v_cmd, w_cmd, False)
        t = sim["t"] - 5000.0
        while next_imu <= t:
            robot.step(0.0, v_cmd, w_cmd, True)
            next_imu += 1 / IMU_HZ
        if next_odom <= t:
            robot.publish_odom()
            next_odom += 1 / ODOM_HZ
        last = now
        time.sleep(0.002)
    stop_node(node)
    lags = sorted(abs(s - c) for s, c, _, _ in commands)
    near = lags[int(0.95 * len(lags))] if lags else float("inf")
    report(len(commands) > 200 and all(5000.0 <= s <= sim["t"] + 0.05 for s, _, _, _ in commands) and near < 0.1,
           f"use_sim_time: {len(commands)} commands stamped by /clock (from 5000 s), 95 % within {near:.3f} s of it")
    during = [(w - pause[0], v) for _, _, w, v in commands if pause[0] + 0.2 <= w < pause[1]]
    after = [w for _, _, w, _ in commands if w >= pause[1] + 0.2]
    # One stop once the clock has stood 0.5 s (plus delivery), a zero; nothing else.
    stop_only = len(during) <= 1 and all(v == 0.0 and 0.45 <= t <= 0.7 for t, v in during)
    report(stop_only and during and after and robot.x > 0.3,
           f"use_sim_time: while /clock stood still for 1 s, {len(during)} command(s) {during}; {len(after)} after; "
           f"the robot drove to x = {robot.x:.2f} m")


def foreign_goal(lqri, domain):
    """A goal in a frame other than the odometry's is refused and counted; one in the
    odometry's frame is taken."""
    dp = DomainParticipant(domain)
    robot = Robot(dp, "")
    cmd_r = DataReader(dp, Topic(dp, "rt/cmd_vel", Twist), qos=RELIABLE)
    goal_w = DataWriter(dp, Topic(dp, "rt/lqri/goal", PoseStamped), qos=RELIABLE)
    diag_r = DataReader(dp, Topic(dp, "rt/diagnostics", DiagnosticArray), qos=RELIABLE)
    node = start_node(lqri, domain, ["--goal", "0,0"])
    report(wait_matched(cmd_r), "goal: cmd_vel matched")
    deadline = time.time() + 20
    while goal_w.get_publication_matched_status().current_count == 0 and time.time() < deadline:
        time.sleep(0.01)
    top = {"map": 0.0, "odom": 0.0}
    phase, refused = [None], [None]
    cmd = [0.0, 0.0]

    def take(t):
        if t >= 1.5 and phase[0] is None:
            phase[0] = "map"
            goal_w.write(PoseStamped(header=Header(stamp=stamp_now(), frame_id="map"), pose=Pose(position=Point(x=3.0))))
        if t >= 4.5 and phase[0] == "map":
            phase[0] = "odom"
            goal_w.write(PoseStamped(header=Header(stamp=stamp_now(), frame_id="odom"), pose=Pose(position=Point(x=1.5))))
        for c in cmd_r.take(N=1000):
            cmd[:] = [c.linear.x, c.angular.z]
            if phase[0]:
                top[phase[0]] = max(top[phase[0]], abs(c.linear.x))
        for a in diag_r.take(N=100):
            for st in a.status:
                values = {kv.key: kv.value for kv in st.values}
                refused[0] = values.get("goals_refused", refused[0])
        return cmd[0], cmd[1]

    drive(robot, 8.0, take)
    _, err = stop_node(node)
    told = "goal refused" in err and '"map"' in err
    report(top["map"] < 1e-9 and top["odom"] > 0.1 and refused[0] == "1" and told,
           f"goal: one in \"map\" refused (top command {top['map']:.3f} m/s, told on stderr {told}, "
           f"diagnostics goals_refused {refused[0]}); one in \"odom\" driven to (top {top['odom']:.2f} m/s)")


def speed_filter(lqri, domain):
    """Nav2's speed filter remapped to the node's speed_limit_in: the published limit is the
    lower of the zone's and V_max, and the node's own again when the zone ends (0)."""
    dp = DomainParticipant(domain)
    robot = Robot(dp, "")
    lim_r = DataReader(dp, Topic(dp, "rt/speed_limit", SpeedLimit), qos=LATCHED)
    zone_w = DataWriter(dp, Topic(dp, "rt/speed_filter_limit", SpeedLimit), qos=RELIABLE)
    node = start_node(lqri, domain, ["--mode", "limit", "--ros-args", "-p", "ros.topics.speed_limit_in:=speed_filter_limit",
                                     "-p", "ros.nav2_max_speed_mps:=2.5"])
    report(wait_matched(lim_r), "speed filter: the node's speed_limit matched")
    deadline = time.time() + 20
    while zone_w.get_publication_matched_status().current_count == 0 and time.time() < deadline:
        time.sleep(0.01)
    limits, sent = [], []

    def take(t):
        if t >= 3.0 and not sent:
            zone_w.write(SpeedLimit(header=Header(stamp=stamp_now()), percentage=False, speed_limit=0.2))
            sent.append(t)
        if t >= 6.0 and len(sent) == 1:
            zone_w.write(SpeedLimit(header=Header(stamp=stamp_now()), percentage=False, speed_limit=0.0))
            sent.append(t)
        limits.extend((t, m.speed_limit) for m in lim_r.take(N=1000))
        cap = limits[-1][1] if limits else 1.0
        return min(1.0, cap), 0.0

    drive(robot, 9.0, take)
    stop_node(node)
    zone = [v for t, v in limits if 3.3 <= t < 6.0]
    after = [v for t, v in limits if t >= 6.3]
    report(zone and max(zone) <= 0.2 + 1e-12 and after and max(after) > 0.2,
           f"speed filter: in the zone {len(zone)} limits, highest {max(zone, default=float('nan')):.3f} m/s (zone 0.2); "
           f"after it {len(after)}, highest {max(after, default=float('nan')):.3f} m/s")


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--lqri", required=True)
    p.add_argument("--domain", type=int, default=77)
    a = p.parse_args()
    track(a.lqri, a.domain)
    moving_watchdog(a.lqri, a.domain + 1)
    limit(a.lqri, a.domain + 2)
    strong_vibration(a.lqri, a.domain + 3)
    gravity_removed(a.lqri, a.domain + 4)
    conventions(a.lqri, a.domain + 6)
    sim_time(a.lqri, a.domain + 7)
    foreign_goal(a.lqri, a.domain + 8)
    speed_filter(a.lqri, a.domain + 9)
    print(f"dds_peer: {results['passed']} passed, {results['failed']} failed")
    sys.exit(1 if results["failed"] else 0)


if __name__ == "__main__":
    main()
