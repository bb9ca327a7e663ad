"""Exact-stamp synchronization of ROS messages, without ROS (messages only need ``header.stamp``).

``ExactTimeSynchronizer`` keeps message_filters.TimeSynchronizer's semantics (a set goes out once every input
has a message with the same stamp; at most ``queue_size`` stamps waiting per input, the oldest dropped first;
the callback runs in the thread of the message that completes the set, one set at a time) at a fraction of its
cost per message: that one intersects every queue as a set and reads the ROS clock on each message, for a
reset option we do not use. On a per-frame latency budget of a few milliseconds that bookkeeping showed.
"""

from __future__ import annotations

import threading
from typing import Any, Callable


class ExactTimeSynchronizer:
    """``add(index, msg)`` per message of input ``index``; ``callback(msg_0, ..., msg_{count-1})`` per complete set."""

    def __init__(self, count: int, queue_size: int, callback: Callable[..., None]) -> None:
        if count < 1:
            raise ValueError(f"count: expected at least one input, got {count}")
        if queue_size < 1:
            raise ValueError(f"queue_size: expected at least 1, got {queue_size}")
        self._queues: list[dict[Any, Any]] = [{} for _ in range(count)]
        self._queue_size = queue_size
        self._callback = callback
        self._lock = threading.Lock()  # held through the callback, so that sets are handled one at a time

    def add(self, index: int, msg: Any) -> None:
        stamp = msg.header.stamp
        with self._lock:
            queue = self._queues[index]
            queue[stamp] = msg
            if len(queue) > self._queue_size:
                del queue[min(queue)]
            # Only this stamp can have just become complete: every earlier complete one already went out.
            if all(stamp in q for q in self._queues):
                self._callback(*[q.pop(stamp) for q in self._queues])

    def input(self, index: int) -> Callable[[Any], None]:
        """The callback to subscribe input ``index`` with."""
        if not 0 <= index < len(self._queues):
            raise IndexError(f"index: expected 0 to {len(self._queues) - 1}, got {index}")
        return lambda msg: self.add(index, msg)
