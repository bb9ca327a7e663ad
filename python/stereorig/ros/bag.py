"""Image topics of a ROS 1 bag as 8-bit grey numpy frames with their header stamps, for calibration.

rosbag is imported only when a bag is opened. Debian ships it (python3-rosbag) in /usr/lib/python3/dist-packages,
which a virtual environment does not see: that folder is then appended to sys.path, *after* the venv's own
packages, so that the venv's NumPy stays the one in use (cv_bridge is not used at all: Debian's breaks with
NumPy 2; frames are decoded by stereorig.ros.conversions).

Stamps are the messages' header stamps (the exposure time the driver assigned), in integer nanoseconds; a
frame whose header stamp is zero (some drivers leave it unset) takes the time it was recorded instead.
Frames become grey as image_proc's debayer step makes them (stereorig.ros.debayer): 16-bit mono frames are
shifted by the bits they use beyond 8. sensor_msgs/CompressedImage topics are not read.
"""

from __future__ import annotations

import importlib
import os
import sys
from dataclasses import dataclass
from typing import Any, Callable, Iterator, List, Optional

import numpy as np
import numpy.typing as npt

from stereorig.ros.conversions import ENCODINGS, image_to_numpy
from stereorig.ros.debayer import GRAY_SOURCES, MONO16, to_gray8

DEBIAN_ROS_PYTHON = "/usr/lib/python3/dist-packages"
IMAGE_TYPE = "sensor_msgs/Image"
READABLE = tuple(e for e in ENCODINGS if e in GRAY_SOURCES or e in MONO16)


class BagError(ValueError):
    """A bag that cannot give the frames asked for (missing topic, wrong message type, bad encoding)."""


@dataclass(frozen=True)
class Frame:
    """One image of a topic: ``stamp`` (ns), ``image`` (H, W) uint8 grey, ``label`` "topic@secs.nanosecs"."""

    stamp: int
    image: npt.NDArray[np.uint8]
    label: str


def import_rosbag() -> Any:
    """The rosbag module; ImportError naming what to install when neither the venv nor Debian's ROS has it."""
    try:
        return importlib.import_module("rosbag")
    except ImportError:
        if os.path.isdir(DEBIAN_ROS_PYTHON) and DEBIAN_ROS_PYTHON not in sys.path:
            sys.path.append(DEBIAN_ROS_PYTHON)  # after the venv's packages: its NumPy wins
            try:
                return importlib.import_module("rosbag")
            except ImportError:
                pass
        raise ImportError(
            "reading ROS bags needs ROS 1's rosbag Python package: on Debian 12 "
            "`apt install python3-rosbag python3-sensor-msgs` (or run inside a sourced ROS 1 "
            "environment)"
        ) from None


def stamp_label(topic: str, stamp: int) -> str:
    return f"{topic}@{stamp // 1_000_000_000}.{stamp % 1_000_000_000:09d}"


class Bag:
    """An open bag (a context manager). ``topics``: topic -> (message type, message count)."""

    def __init__(self, path: str) -> None:
        if not os.path.isfile(path):
            raise BagError(f"{path}: no such file")
        rosbag = import_rosbag()
        self.path = path
        try:
            self._bag = rosbag.Bag(path, "r")
        except rosbag.ROSBagUnindexedException:
            raise BagError(
                f"{path}: not a readable ROS 1 bag (its index is missing: a recording that was cut off; "
                f"`rosbag reindex {path}` recovers what it holds)"
            ) from None
        except Exception as error:  # ROSBagException, OSError, and struct/decode errors of a damaged header
            raise BagError(f"{path}: not a readable ROS 1 bag ({type(error).__name__}: {error})") from None
        info = self._bag.get_type_and_topic_info().topics
        self.topics = {name: (str(t.msg_type), int(t.message_count)) for name, t in info.items()}

    def __enter__(self) -> "Bag":
        return self

    def __exit__(self, *exc: object) -> None:
        self._bag.close()

    def describe_topics(self) -> str:
        """ "/a (sensor_msgs/Image, 40 messages), ..." with the image topics first."""
        ordered = sorted(self.topics.items(), key=lambda item: (item[1][0] != IMAGE_TYPE, item[0]))
        return ", ".join(f"{name} ({kind}, {count} messages)" for name, (kind, count) in ordered) or "none"

    def check_image_topic(self, topic: str) -> None:
        """BagError naming the bag's topics when ``topic`` is missing or holds no sensor_msgs/Image."""
        if topic not in self.topics:
            raise BagError(f"{self.path}: no topic {topic!r}; its topics: {self.describe_topics()}")
        kind = self.topics[topic][0]
        if kind != IMAGE_TYPE:
            raise BagError(
                f"{self.path}: topic {topic!r} holds {kind}, expected {IMAGE_TYPE}; its topics: "
                f"{self.describe_topics()}"
            )

    def _messages(self, topics: List[str]) -> Iterator[tuple[str, int, Any]]:
        """(topic, stamp ns, message) in recording order. A bag cut or damaged after its header fails here, as
        a BagError naming the file, the topic and the last frame read."""
        last = "before its first frame"
        messages = self._bag.read_messages(topics=topics)
        while True:
            try:
                item = next(messages)
            except StopIteration:
                return
            except Exception as error:  # rosbag's own exceptions, struct and decode errors of damaged chunks
                raise BagError(
                    f"{self.path}: topic {', '.join(topics)}: cannot read on {last} "
                    f"({type(error).__name__}: {error}); `rosbag reindex` may recover a cut bag"
                ) from None
            topic, msg, recorded = item
            stamp = msg.header.stamp.to_nsec() or recorded.to_nsec()
            last = f"after frame {stamp_label(topic, int(stamp))}"
            yield topic, int(stamp), msg

    def stamps(self, topic: str) -> List[int]:
        """The stamps (ns) of ``topic``'s frames, in recording order; the images are not decoded."""
        self.check_image_topic(topic)
        return [stamp for _, stamp, _ in self._messages([topic])]

    def frames(self, topic: str, keep: Optional[Callable[[int], bool]] = None) -> List[Frame]:
        """``topic``'s frames (those whose stamp ``keep`` accepts) as 8-bit grey, in recording order; a frame
        whose stamp repeats an earlier one of the topic is left out (a duplicated message, not a new view)."""
        self.check_image_topic(topic)
        out: List[Frame] = []
        seen: set[int] = set()
        for _, stamp, msg in self._messages([topic]):
            if stamp in seen or (keep is not None and not keep(stamp)):
                continue
            seen.add(stamp)
            out.append(Frame(stamp, self._grey(topic, msg, stamp), stamp_label(topic, stamp)))
        return out

    def _grey(self, topic: str, msg: Any, stamp: int) -> npt.NDArray[np.uint8]:
        where = f"{self.path}: topic {topic}: frame {stamp_label(topic, stamp)}"
        encoding = str(msg.encoding)
        if encoding not in READABLE:
            raise BagError(f"{where} has encoding {encoding!r}, expected one of {READABLE}")
        try:
            image = image_to_numpy(msg)
        except ValueError as error:  # a message whose size, step or data disagree
            raise BagError(f"{where}: {error}") from None
        return np.array(to_gray8(image, encoding))  # a copy: the message's bytes can go
