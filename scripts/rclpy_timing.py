"""Check 7 of scripts/rclpy_peer.py: a real IMU's timing over DDS, with rclpy as the robot.
Stamps jittered by up to half a period (60 and 100 Hz), or taken at a late 100 Hz loop's
ticks, lose at most 5 % of the windows; a real 0.3 s gap drops one, counted."""
import math
import random

from rclpy_peer_lib import Peer, Robot, report, stamp, start_node, stop_node, wait_for_match


def windows_seen(peer, hardware_id):
    """(completed, discarded, gaps) in the node's last /diagnostics report."""
    diag = [s for a in peer.diagnostics for s in a.status if s.hardware_id == hardware_id]
    if not diag:
        return None
    values = {kv.key: kv.value for kv in diag[-1].values}
    return tuple(int(values[k]) for k in ("completed_windows", "discarded_windows", "imu_gaps"))


def timing(lqri):
    """A real IMU's timing (lqri_core::grid): stamps jittered by up to half a period at 60 and
    100 Hz, or taken at a late 100 Hz loop's ticks, lose at most 5 % of the windows (the rule
    before dropped every window with a step over 1.5 periods: 43 of 46 for a loop's ticks); a
    real 0.3 s gap drops its window, counted."""
    cases = [
        ("60 Hz, stamps jittered by up to half a period", 60.0, "jitter", False),
        ("100 Hz, stamps jittered by up to half a period", 100.0, "jitter", False),
        ("60 Hz, stamped at a 100 Hz loop's ticks", 60.0, "ticks", False),
        ("60 Hz with a 0.3 s gap", 60.0, "regular", True),
    ]
    for k, (what, hz, stamping, gap) in enumerate(cases):
        ns = f"/j100_001{k}"
        peer = Peer(f"timing_{k}", ns)
        robot = Robot(peer.node, ns, stamped=True, imu_hz=hz)
        rng = random.Random(11 + k)

        def restamp(m, hz=hz, stamping=stamping, rng=rng):
            t = m.header.stamp.sec + m.header.stamp.nanosec * 1e-9
            if stamping == "jitter":
                t += rng.uniform(-0.5, 0.5) / hz
            elif stamping == "ticks":
                # Published from a 100 Hz loop that runs up to 8 ms late, stamped with its tick:
                # steps of one or two ticks, and now and then two samples in one tick (the
                # second, a repeated stamp, is no fresh data: its slot is bridged).
                t = math.ceil((t + rng.uniform(0.0, 0.008)) * 100.0) / 100.0
            m.header.stamp.sec, m.header.stamp.nanosec = stamp(t)
            return [m]

        robot.imu_hook = restamp
        node = start_node(lqri, ["--ros-args", "-r", f"__ns:={ns}", "-p", f"ros.hardware_id:=timing_{k}",
                                 "-p", f"controller.ratio.fs_hz:={hz}"], "jazzy")
        wait_for_match(peer, robot, 20)
        peer.spin(2.5, robot)
        before = windows_seen(peer, f"timing_{k}")
        if gap:
            peer.spin(3.2, robot)
            robot.imu_on = False
            peer.spin(0.3, robot)
            robot.imu_on = True
            peer.spin(8.5, robot)
        else:
            peer.spin(12.0, robot)
        after = windows_seen(peer, f"timing_{k}")
        stop_node(node)
        peer.close()
        if before is None or after is None:
            report(False, f"timing: {what}: no /diagnostics report")
            continue
        done, dropped, gaps = (a - b for a, b in zip(after, before))
        total = done + dropped
        if gap:
            ok = dropped == 1 and gaps == 1 and done >= 9
        else:
            ok = total >= 10 and dropped <= 0.05 * total and gaps == 0
        report(ok, f"timing: {what}: {done} windows completed, {dropped} dropped, {gaps} gaps in 12 s")
