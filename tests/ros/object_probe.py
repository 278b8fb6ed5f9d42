"""A throw-away ROS client for the moving-goals node test (run as a subprocess: one rospy node
per process). It plays the external arm (holds ``--arm``, publishing PoseStamped on
/sapomdp/ee_pose_in at 50 Hz) and a perception node (the paper's objects as a MarkerArray on
/sapomdp/objects_in at 10 Hz). After 5 belief messages it adds ``cup``; once the belief names
the cup for 5 messages it drops the lemon; 5 messages after the lemon is gone it prints one JSON
line (every belief message's label and sum) and exits 0, or 1 after ``--timeout`` s (a hang).
"""

from __future__ import annotations

import argparse
import json
import sys
import threading
import time
from typing import Any

from sapomdp.ros._rospy import load_ros
from sapomdp.ros.bridge import DEFAULT_FRAME_ID, Topic, topic_name

PAPER = {"bowl": (0.62, -0.15, 0.83), "spoon": (0.48, 0.20, 0.81), "lemon": (0.70, 0.16, 0.83)}
CUP = (0.55, 0.0, 0.83)
PER_PHASE = 5  #: belief messages in each phase


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--arm", default="0.5,0.0,1.0", help="x,y,z (m): where the arm stays")
    ap.add_argument("--timeout", type=float, default=240.0)
    args = ap.parse_args()
    arm = [float(v) for v in args.arm.split(",")]
    ros = load_ros()
    rospy, gm, sm, vm = ros.rospy, ros.geometry_msgs, ros.std_msgs, ros.visualization_msgs
    rospy.init_node("object_probe", anonymous=True, disable_signals=True)
    lock = threading.Lock()
    beliefs: list[dict[str, Any]] = []
    objects = dict(PAPER)

    def on_belief(msg: Any) -> None:
        with lock:
            beliefs.append({"label": msg.layout.dim[0].label, "sum": sum(msg.data)})

    rospy.Subscriber(topic_name(Topic.BELIEF), sm.Float64MultiArray, on_belief)
    pose_pub = rospy.Publisher("/sapomdp/ee_pose_in", gm.PoseStamped, queue_size=1)
    objects_pub = rospy.Publisher("/sapomdp/objects_in", vm.MarkerArray, queue_size=1)

    def markers() -> Any:
        out = vm.MarkerArray()
        with lock:
            present = list(objects.items())
        for i, (name, (x, y, z)) in enumerate(present):
            m = vm.Marker()
            m.header.frame_id = DEFAULT_FRAME_ID
            m.ns, m.id, m.type, m.action, m.text = "objects", i, vm.Marker.SPHERE, 0, name
            m.pose.position.x, m.pose.position.y, m.pose.position.z = x, y, z
            m.pose.orientation.w = 1.0
            out.markers.append(m)
        return out

    def publish() -> None:
        k = 0
        while not rospy.is_shutdown():
            msg = gm.PoseStamped()
            msg.header.frame_id = DEFAULT_FRAME_ID
            msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = arm
            msg.pose.orientation.w = 1.0
            pose_pub.publish(msg)
            if k % 5 == 0:
                objects_pub.publish(markers())
            k += 1
            time.sleep(0.02)

    threading.Thread(target=publish, daemon=True).start()
    deadline = time.monotonic() + args.timeout
    phase, since = 0, 0  # phase 0: the paper's objects, 1: + cup, 2: − lemon
    done = False
    while time.monotonic() < deadline and not done:
        with lock:
            seen = len(beliefs)
            label = beliefs[-1]["label"] if beliefs else ""
        if phase == 0 and seen >= PER_PHASE:
            with lock:
                objects["cup"] = CUP
            phase, since = 1, seen
        elif phase == 1 and "cup" in label.split(",") and seen - since >= PER_PHASE:
            with lock:
                del objects["lemon"]
            phase, since = 2, seen
        elif phase == 2 and "lemon" not in label.split(",") and seen - since >= PER_PHASE:
            done = True
        time.sleep(0.02)
    with lock:
        result = {"done": done, "phase": phase, "beliefs": list(beliefs)}
    print(json.dumps(result), flush=True)
    rospy.signal_shutdown("probe done")
    return 0 if done else 1


if __name__ == "__main__":
    sys.exit(main())
