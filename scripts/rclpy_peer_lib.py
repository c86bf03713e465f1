"""The rclpy side of scripts/rclpy_peer.py: a kinematic robot, a peer node that hears the
node's topics, and the calls `ros2 param` makes."""
import math
import os
import random
import subprocess
import sys
import time

import rclpy
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, Twist, TwistStamped
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import Log, Parameter, ParameterEvent, ParameterType, ParameterValue
from rcl_interfaces.srv import DescribeParameters, GetParameters, ListParameters, SetParameters
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu
from std_msgs.msg import Float64

from lqri_msgs.msg import Status
from nav2_msgs.msg import SpeedLimit

IMU_HZ, ODOM_HZ, TIMEOUT_S, TICK_S = 60.0, 50.0, 0.5, 0.01
RELIABLE = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
ROSOUT = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)

results = {"passed": 0, "failed": 0}


def report(ok, text):
    results["passed" if ok else "failed"] += 1
    print(f"{'ok  ' if ok else 'FAIL'} {text}", flush=True)


def stamp(t):
    sec = int(t)
    return sec, int((t - sec) * 1e9)


class Robot:
    """A kinematic differential-drive robot on `ns`, whose IMU shakes with its speed (a 15 Hz
    body mode, 10 m/s² per m/s: r = 0.1 at about 0.65 m/s), stamping by `clock`."""

    def __init__(self, node, ns, stamped, clock=time.time, imu_hz=IMU_HZ):
        self.node, self.clock, self.imu_hz = node, clock, imu_hz
        self.imu = node.create_publisher(Imu, f"{ns}/platform/sensors/imu_0/data", qos_profile_sensor_data)
        self.odom = node.create_publisher(Odometry, f"{ns}/platform/odom/filtered", 10)
        kind = TwistStamped if stamped else Twist
        self.commands = []
        node.create_subscription(kind, f"{ns}/cmd_vel", self.take, RELIABLE)
        self.x = self.y = self.theta = self.v = self.w = 0.0
        self.rng = random.Random(5)
        self.t0 = clock()
        self.imu_on, self.samples, self.next_odom = True, 0, 0.0
        self.last = None
        # What a faulty driver makes of a message: the messages to publish instead.
        self.imu_hook = lambda m: [m]
        self.odom_hook = lambda m: [m]

    def take(self, msg):
        twist = msg.twist if isinstance(msg, TwistStamped) else msg
        self.v, self.w = twist.linear.x, twist.angular.z
        self.commands.append((time.time(), self.v, self.w))

    def step(self):
        now = self.clock()
        if self.last is not None:
            dt = now - self.last
            self.x += self.v * math.cos(self.theta) * dt
            self.y += self.v * math.sin(self.theta) * dt
            self.theta += self.w * dt
        self.last = now
        t = now - self.t0
        if not self.imu_on:
            # A silent IMU's samples are lost, not sent late.
            self.samples = int(t * self.imu_hz) + 1
        while self.imu_on and self.samples / self.imu_hz <= t:
            ts = self.samples / self.imu_hz
            self.samples += 1
            m = Imu()
            m.header.stamp.sec, m.header.stamp.nanosec = stamp(self.t0 + ts)
            m.header.frame_id = "imu_link"
            m.linear_acceleration.z = 9.81 + 10.0 * abs(self.v) * math.sin(2 * math.pi * 15.0 * ts) + self.rng.gauss(0, 0.05)
            for out in self.imu_hook(m):
                self.imu.publish(out)
        if self.next_odom <= t:
            self.next_odom = t + 1 / ODOM_HZ
            m = Odometry()
            m.header.stamp.sec, m.header.stamp.nanosec = stamp(now)
            m.header.frame_id, m.child_frame_id = "odom", "base_link"
            m.pose.pose.position.x, m.pose.pose.position.y = self.x, self.y
            m.pose.pose.orientation.z, m.pose.pose.orientation.w = math.sin(self.theta / 2), math.cos(self.theta / 2)
            m.twist.twist.linear.x, m.twist.twist.angular.z = self.v, self.w
            for out in self.odom_hook(m):
                self.odom.publish(out)


class Peer:
    """One rclpy node on the domain, with what it heard."""

    def __init__(self, name, ns):
        self.node = Node(name)
        self.ns = ns
        self.status, self.diagnostics, self.logs, self.events, self.v_max = [], [], [], [], []
        self.comfort = []
        self.node.create_subscription(Status, f"{ns}/lqri/status", self.status.append, RELIABLE)
        self.node.create_subscription(DiagnosticArray, "/diagnostics", self.diagnostics.append, 10)
        self.node.create_subscription(Log, "/rosout", self.logs.append, ROSOUT)
        self.node.create_subscription(ParameterEvent, "/parameter_events", self.events.append, 10)
        self.node.create_subscription(Float64, f"{ns}/lqri/v_max", lambda m: self.v_max.append((time.time(), m.data)), 10)
        self.node.create_subscription(Float64, f"{ns}/lqri/comfort", lambda m: self.comfort.append((time.time(), m.data)), 10)
        self.goal = self.node.create_publisher(PoseStamped, f"{ns}/lqri/goal", 10)

    def spin(self, seconds, robot=None, until=None):
        end = time.time() + seconds
        while time.time() < end:
            rclpy.spin_once(self.node, timeout_sec=0.002)
            if robot:
                robot.step()
            if until and until():
                return True
        return False

    def send_goal(self, x, y=0.0):
        g = PoseStamped()
        g.header.frame_id = "odom"
        g.pose.position.x, g.pose.position.y = float(x), float(y)
        self.goal.publish(g)

    def call(self, kind, service, request, timeout=10.0):
        client = self.node.create_client(kind, f"{self.ns}/lqri/{service}")
        if not client.wait_for_service(timeout_sec=timeout):
            return None
        future = client.call_async(request)
        rclpy.spin_until_future_complete(self.node, future, timeout_sec=timeout)
        self.node.destroy_client(client)
        return future.result()

    def set(self, name, value):
        return self.call(SetParameters, "set_parameters", SetParameters.Request(parameters=[parameter(name, value)]))

    def close(self):
        self.node.destroy_node()


def parameter(name, value):
    v = ParameterValue()
    if isinstance(value, bool):
        v.type, v.bool_value = ParameterType.PARAMETER_BOOL, value
    elif isinstance(value, float):
        v.type, v.double_value = ParameterType.PARAMETER_DOUBLE, value
    elif isinstance(value, int):
        v.type, v.integer_value = ParameterType.PARAMETER_INTEGER, value
    else:
        v.type, v.string_value = ParameterType.PARAMETER_STRING, value
    return Parameter(name=name, value=v)


def start_node(lqri, args, distro, stderr=subprocess.PIPE):
    env = dict(os.environ)
    env.pop("ROS_DISTRO", None)
    if distro:
        env["ROS_DISTRO"] = distro
    return subprocess.Popen([lqri, "node", *args], env=env, stdout=subprocess.PIPE, stderr=stderr, text=True)


def stop_node(proc):
    proc.send_signal(2)
    try:
        _, err = proc.communicate(timeout=10)
    except subprocess.TimeoutExpired:
        proc.kill()
        _, err = proc.communicate()
    return proc.returncode, err


def drive_to(peer, robot, x, seconds):
    peer.send_goal(x)
    arrived = peer.spin(seconds, robot, until=lambda: bool(peer.status) and peer.status[-1].state == "arrived")
    return arrived and math.hypot(robot.x - x, robot.y) < 0.15


def wait_for_match(peer, robot, count, seconds=20.0):
    """Spins until the node publishes `count` status messages (it is up and matched)."""
    return peer.spin(seconds, robot, until=lambda: len(peer.status) >= count)


