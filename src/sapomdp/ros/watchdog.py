"""Keeping the node known to a ROS master that restarted, and waiting for one at start-up.

rospy registers with the master once; a restarted master knows nothing of the node, so new
subscribers would never find its topics. :class:`MasterWatchdog` asks the master every
``period_s`` s whether it knows this node (``lookupNode``); when it does not (a new master), it
registers every publication, subscription and service again and feeds the returned publisher
lists to the node's own ``publisherUpdate`` slave API — exactly what rospy does at start-up.
"""

from __future__ import annotations

import threading
import time
import xmlrpc.client
from typing import Any

from sapomdp.errors import UserError
from sapomdp.ros._rospy import RosModules


class _TimeoutTransport(xmlrpc.client.Transport):
    def __init__(self, timeout_s: float) -> None:
        super().__init__()
        self._timeout_s = timeout_s

    def make_connection(self, host: Any) -> Any:
        conn = super().make_connection(host)
        conn.timeout = self._timeout_s
        return conn


class MasterWatchdog(threading.Thread):
    """Re-registers the node's topics and services with a master that restarted.

    Args:
        ros: the rospy modules.
        master_uri: the master's XML-RPC URI.
        period_s: how often to ask the master whether it knows this node, s.
        stop: set to end the thread.
    """

    def __init__(
        self, ros: RosModules, master_uri: str, period_s: float, stop: threading.Event
    ) -> None:
        super().__init__(name="sapomdp-master-watchdog", daemon=True)
        self.ros = ros
        self.master_uri = master_uri
        self.period_s = period_s
        self.stop = stop
        self.reregistrations = 0
        self._unreachable = False

    def _proxy(self, uri: str) -> xmlrpc.client.ServerProxy:
        return xmlrpc.client.ServerProxy(uri, transport=_TimeoutTransport(2.0), allow_none=True)

    def check_once(self) -> bool:
        """One check; True if the node had to be registered again."""
        rospy = self.ros.rospy
        caller_id = rospy.get_caller_id()
        node_uri = rospy.core.get_node_uri()
        if node_uri is None:
            return False  # rospy has not started its slave API yet
        master = self._proxy(self.master_uri)
        try:
            if self._fully_registered(master, caller_id, node_uri):
                if self._unreachable:
                    rospy.loginfo("sapomdp: master at %s is reachable again", self.master_uri)
                self._unreachable = False
                return False
            counts = self._register(master, caller_id, node_uri)
        except (OSError, xmlrpc.client.Error) as exc:
            if not self._unreachable:
                rospy.logwarn(
                    "sapomdp: master at %s unreachable (%s); control continues, topics will be "
                    "registered again when it is back",
                    self.master_uri,
                    exc,
                )
            self._unreachable = True
            return False
        self._unreachable = False
        self.reregistrations += 1
        rospy.logwarn(
            "sapomdp: the master at %s did not know this node (restarted?); registered %d "
            "publications, %d subscriptions and %d services again",
            self.master_uri,
            *counts,
        )
        return True

    def _fully_registered(
        self, master: xmlrpc.client.ServerProxy, caller_id: str, node_uri: str
    ) -> bool:
        """Whether the master lists this node for every topic it publishes and subscribes to.

        ``lookupNode`` alone is not enough: after a restart one stray registration (rospy's own
        /rosout publisher, say) makes the master know the node while its other topics are lost.
        """
        reply: Any = master.lookupNode(caller_id, caller_id)
        code, _msg, known_uri = reply
        if code != 1 or known_uri != node_uri:
            return False
        state: Any = master.getSystemState(caller_id)
        code, _msg, (publishers, subscribers, _services) = state
        if code != 1:
            return False
        published = {topic for topic, nodes in publishers if caller_id in nodes}
        subscribed = {topic for topic, nodes in subscribers if caller_id in nodes}
        tm = self.ros.rospy.impl.registration.get_topic_manager()
        return all(t in published for t, _ in tm.get_publications()) and all(
            t in subscribed for t, _ in tm.get_subscriptions()
        )

    def _register(
        self, master: xmlrpc.client.ServerProxy, caller_id: str, node_uri: str
    ) -> tuple[int, int, int]:
        registration = self.ros.rospy.impl.registration
        tm = registration.get_topic_manager()
        sm = registration.get_service_manager()
        pubs, subs, srvs = tm.get_publications(), tm.get_subscriptions(), sm.get_services()
        for topic, dtype in pubs:
            master.registerPublisher(caller_id, topic, dtype, node_uri)
        slave = self._proxy(node_uri)
        for topic, dtype in subs:
            reply: Any = master.registerSubscriber(caller_id, topic, dtype, node_uri)
            code, msg, publishers = reply
            if code == 1:
                # Same as rospy's start-up: tell our own slave API who publishes the topic.
                slave.publisherUpdate("/master", topic, publishers)
            else:
                self.ros.rospy.logerr("sapomdp: could not subscribe to %s again: %s", topic, msg)
        for name, service_uri in srvs:
            master.registerService(caller_id, name, service_uri, node_uri)
        return len(pubs), len(subs), len(srvs)

    def run(self) -> None:
        while not self.stop.wait(self.period_s):
            self.check_once()


def wait_for_master(ros: RosModules, master_uri: str, timeout_s: float) -> None:
    """Return once the master at ``master_uri`` answers; UserError after ``timeout_s`` s."""
    deadline = time.monotonic() + timeout_s
    while not ros.rosgraph.is_master_online(master_uri):
        if time.monotonic() >= deadline:
            raise UserError(
                f"no ROS master at {master_uri} after {timeout_s:g} s; start `roscore` or set "
                "ROS_MASTER_URI"
            )
        time.sleep(0.2)
