"""A throw-away ROS client for the node tests (run as a subprocess: one rospy node per process).

Publishes teleop-style Twists on /cmd_vel toward ``--target`` (the largest remaining axis, 0.5
m/s, 20 Hz), optionally interleaving malformed Twists, and listens to the node's belief, markers
and end-effector pose. Prints one JSON line when the belief of ``--goal`` reaches ``--threshold``
(exit 0) or when ``--timeout`` s pass (exit 1: a hang, not slowness; the default is generous).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import threading
import time
from typing import Any

from sapomdp.ros._rospy import load_ros
from sapomdp.ros.bridge import Topic, parse_belief_label, topic_name


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--target", required=True, help="x,y,z (m) to steer toward")
    ap.add_argument("--goal", required=True)
    ap.add_argument("--threshold", type=float, default=0.9)
    ap.add_argument("--timeout", type=float, default=240.0)
    ap.add_argument("--malformed", action="store_true", help="send NaN/huge Twists in between")
    ap.add_argument(
        "--arm",
        metavar="X,Y,Z",
        help="also play the external arm: start here (m), integrate /sapomdp/cmd_vel, publish "
        "PoseStamped on /sapomdp/ee_pose_in at 50 Hz",
    )
    ap.add_argument(
        "--grasp",
        action="store_true",
        help="once within 1.5 cm of the target, request the grasp on /sapomdp/grasp until the "
        "node's operator_input says 'grasp'",
    )
    args = ap.parse_args()
    target = [float(v) for v in args.target.split(",")]
    ros = load_ros()
    rospy, gm, sm, vm = ros.rospy, ros.geometry_msgs, ros.std_msgs, ros.visualization_msgs
    rospy.init_node("probe", anonymous=True, disable_signals=True)
    lock = threading.Lock()
    state: dict[str, Any] = {
        "ee": None,
        "p": 0.0,
        "belief_msgs": 0,
        "markers": None,
        "marker_msgs": 0,
        "label": None,
        "ce": None,
        "inputs": [],
    }

    def on_belief(msg: Any) -> None:
        names = parse_belief_label(msg.layout.dim[0].label)
        with lock:
            state["label"] = msg.layout.dim[0].label
            state["p"] = dict(zip(names, msg.data, strict=True)).get(args.goal, 0.0)
            state["belief_msgs"] += 1

    def on_markers(msg: Any) -> None:
        with lock:
            state["marker_msgs"] += 1
            state["markers"] = [
                {
                    "ns": m.ns,
                    "id": m.id,
                    "type": m.type,
                    "scale": m.scale.x,
                    "text": m.text,
                    "position": [m.pose.position.x, m.pose.position.y, m.pose.position.z],
                }
                for m in msg.markers
            ]

    def on_pose(msg: Any) -> None:
        with lock:
            state["ee"] = [msg.pose.position.x, msg.pose.position.y, msg.pose.position.z]

    def on_ce(msg: Any) -> None:
        with lock:
            state["ce"] = msg.data

    rospy.Subscriber(topic_name(Topic.BELIEF), sm.Float64MultiArray, on_belief)
    rospy.Subscriber(topic_name(Topic.MARKERS), vm.MarkerArray, on_markers)
    rospy.Subscriber(topic_name(Topic.EE_POSE), gm.PoseStamped, on_pose)
    rospy.Subscriber(topic_name(Topic.CROSS_ENTROPY), sm.Float64, on_ce)

    def on_input(msg: Any) -> None:
        with lock:
            if not state["inputs"] or state["inputs"][-1] != msg.data:
                state["inputs"].append(msg.data)

    rospy.Subscriber(topic_name(Topic.OPERATOR_INPUT), sm.String, on_input)
    grasp_pub = rospy.Publisher("/sapomdp/grasp", sm.Empty, queue_size=1)
    pub = rospy.Publisher("/cmd_vel", gm.Twist, queue_size=10)
    if args.arm:
        arm = {"p": [float(v) for v in args.arm.split(",")], "v": [0.0, 0.0, 0.0], "cmds": 0}
        state["arm_commands"] = 0
        pose_pub = rospy.Publisher("/sapomdp/ee_pose_in", gm.PoseStamped, queue_size=1)

        def on_cmd(msg: Any) -> None:
            with lock:
                arm["v"] = [msg.linear.x, msg.linear.y, msg.linear.z]
                state["arm_commands"] += 1

        rospy.Subscriber(topic_name(Topic.COMMAND), gm.Twist, on_cmd)

        def run_arm() -> None:
            last = time.monotonic()
            while not rospy.is_shutdown():
                now = time.monotonic()
                with lock:
                    arm["p"] = [
                        p + v * (now - last) for p, v in zip(arm["p"], arm["v"], strict=True)
                    ]
                    x, y, z = arm["p"]
                last = now
                msg = gm.PoseStamped()
                msg.header.frame_id = "sapomdp_workspace"
                msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = x, y, z
                msg.pose.orientation.w = 1.0
                pose_pub.publish(msg)
                time.sleep(0.02)

        threading.Thread(target=run_arm, daemon=True).start()
    deadline = time.monotonic() + args.timeout
    sent = malformed = 0
    while time.monotonic() < deadline:
        with lock:
            ee, p, ok = state["ee"], state["p"], state["marker_msgs"] > 0
            grasped = "grasp" in state["inputs"]
            # the cross-entropy (of the node's true goal, --goal in these tests) comes on its
            # own topic: wait until it has caught up with the belief
            ce_ok = state["ce"] is None or 2.0 ** -state["ce"] >= args.threshold - 1e-9
        if ok and p >= args.threshold and ce_ok and (not args.grasp or grasped):
            break
        if args.grasp and ee is not None and math.dist(ee, target) < 0.015:
            grasp_pub.publish(sm.Empty())
            time.sleep(0.05)
            continue
        twist = gm.Twist()
        if ee is not None:
            delta = [t - e for t, e in zip(target, ee, strict=True)]
            axis = max(range(3), key=lambda i: abs(delta[i]))
            setattr(twist.linear, "xyz"[axis], math.copysign(0.5, delta[axis]))
        pub.publish(twist)
        sent += 1
        if args.malformed:
            bad = gm.Twist()
            if sent % 2:
                bad.linear.x = float("nan")
            else:
                bad.linear.y = 1e9
            pub.publish(bad)
            malformed += 1
        time.sleep(0.05)
    with lock:
        result = dict(state, sent=sent, malformed=malformed)
    result["reached"] = result["p"] >= args.threshold and result["marker_msgs"] > 0
    print(json.dumps(result), flush=True)
    rospy.signal_shutdown("probe done")
    return 0 if result["reached"] else 1


if __name__ == "__main__":
    sys.exit(main())
