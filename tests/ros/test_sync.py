"""stereorig.ros.sync.ExactTimeSynchronizer against message_filters.TimeSynchronizer on the same message orders."""

from __future__ import annotations

import random
import threading
from types import SimpleNamespace
from typing import Any

import message_filters  # on the path from conftest
import pytest
import rospy

from stereorig.ros.sync import ExactTimeSynchronizer


def message(input_index: int, stamp: Any) -> SimpleNamespace:
    return SimpleNamespace(header=SimpleNamespace(stamp=stamp), source=input_index)


def reference_sets(arrivals: list[tuple[int, Any]], count: int, queue_size: int) -> list[tuple[Any, ...]]:
    """What message_filters.TimeSynchronizer emits for the arrivals (it reads the clock: wall time, no node)."""
    rospy.rostime.set_rostime_initialized(True)
    inputs = [message_filters.SimpleFilter() for _ in range(count)]
    sync = message_filters.TimeSynchronizer(inputs, queue_size)
    out: list[tuple[Any, ...]] = []
    sync.registerCallback(lambda *msgs: out.append(msgs))
    for index, stamp in arrivals:
        inputs[index].signalMessage(message(index, stamp))
    return [tuple((m.source, m.header.stamp) for m in msgs) for msgs in out]


def our_sets(arrivals: list[tuple[int, Any]], count: int, queue_size: int) -> list[tuple[Any, ...]]:
    out: list[tuple[Any, ...]] = []
    sync = ExactTimeSynchronizer(count, queue_size, lambda *msgs: out.append(msgs))
    callbacks = [sync.input(i) for i in range(count)]
    for index, stamp in arrivals:
        callbacks[index](message(index, stamp))
    return [tuple((m.source, m.header.stamp) for m in msgs) for msgs in out]


@pytest.mark.parametrize("seed", range(20))
def test_same_sets_as_message_filters(seed: int) -> None:
    rng = random.Random(seed)
    count, queue_size = rng.choice([2, 3]), rng.choice([1, 2, 5])
    # Stamps arriving out of order, some inputs missing some stamps, some stamps repeated on one input.
    arrivals = [(i, rospy.Time(1000 + s, 500)) for s in range(30) for i in range(count) if rng.random() < 0.85]
    for _ in range(len(arrivals) // 3):  # local shuffles: late and early messages, as over separate connections
        a = rng.randrange(len(arrivals) - 1)
        b = min(len(arrivals) - 1, a + rng.randrange(1, 8))
        arrivals[a], arrivals[b] = arrivals[b], arrivals[a]
    arrivals += [arrivals[k] for k in rng.sample(range(len(arrivals)), 3)]
    expected = reference_sets(arrivals, count, queue_size)
    assert len(expected) > 3  # the orders are not so scrambled that nothing matches
    assert our_sets(arrivals, count, queue_size) == expected


def test_oldest_stamp_is_dropped_beyond_queue_size() -> None:
    out: list[tuple[Any, ...]] = []
    sync = ExactTimeSynchronizer(2, 2, lambda *msgs: out.append(msgs))
    for s in (1, 2, 3):
        sync.add(0, message(0, rospy.Time(s)))
    sync.add(1, message(1, rospy.Time(1)))  # stamp 1 fell out of input 0's queue
    sync.add(1, message(1, rospy.Time(3)))
    assert [m.header.stamp for m in out[0]] == [rospy.Time(3)] * 2 and len(out) == 1


def test_callbacks_run_one_at_a_time() -> None:
    running, overlaps = [0], [0]
    lock = threading.Lock()

    def callback(*msgs: Any) -> None:
        with lock:
            running[0] += 1
            overlaps[0] += running[0] > 1
        threading.Event().wait(0.001)
        with lock:
            running[0] -= 1

    sync = ExactTimeSynchronizer(2, 50, callback)
    threads = [
        threading.Thread(target=lambda i=i: [sync.add(i, message(i, rospy.Time(s))) for s in range(200)])
        for i in (0, 1)
    ]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert overlaps[0] == 0


def test_bad_arguments_are_typed_errors() -> None:
    with pytest.raises(ValueError, match="queue_size"):
        ExactTimeSynchronizer(2, 0, print)
    with pytest.raises(ValueError, match="count"):
        ExactTimeSynchronizer(0, 5, print)
    with pytest.raises(IndexError, match="index"):
        ExactTimeSynchronizer(2, 5, print).input(2)
