"""Message collection for the node tests (imports rospy)."""

from __future__ import annotations

import threading
import time
from typing import Any, Optional

from .ros_paths import RECEIVE_TIMEOUT, START_TIMEOUT, use_ros_python

use_ros_python()
import rospy  # noqa: E402  (needs the path above)


class Collector:
    """Messages received per topic, keyed by stamp; wait() blocks until the wanted ones are in."""

    def __init__(self) -> None:
        self._cond = threading.Condition()
        self.messages: dict[str, dict[Any, Any]] = {}

    def subscribe(self, topic: str, msg_type: Any) -> rospy.Subscriber:
        self.messages[topic] = {}

        def store(msg: Any) -> None:
            with self._cond:
                self.messages[topic][msg.header.stamp] = msg
                self._cond.notify_all()

        return rospy.Subscriber(topic, msg_type, store, queue_size=50, buff_size=1 << 24)

    def wait(self, stamps: list[Any], timeout: float = RECEIVE_TIMEOUT, topics: Optional[list[str]] = None) -> None:
        """Until every stamp is in on every topic (or those of ``topics``)."""
        watched = list(self.messages) if topics is None else topics

        def done() -> bool:
            return all(s in self.messages[t] for t in watched for s in stamps)

        with self._cond:
            if not self._cond.wait_for(done, timeout=timeout):
                missing = {t: [s for s in stamps if s not in self.messages[t]] for t in watched}
                raise AssertionError(f"outputs missing after {timeout} s: {missing}")


def wait_for_connections(publisher: rospy.Publisher, count: int, timeout: float = START_TIMEOUT) -> None:
    deadline = time.monotonic() + timeout
    while publisher.get_num_connections() < count:
        assert time.monotonic() < deadline, (
            f"{publisher.resolved_name}: {publisher.get_num_connections()} of {count} subscribers after {timeout} s"
        )
        time.sleep(0.05)
