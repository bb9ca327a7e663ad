"""``--bag FILE`` for ``calibrate`` and ``stereo-calibrate``: the views of a ROS 1 bag's image topics.

Frames are read as 8-bit grey (stereorig.ros.bag; mono8, mono16, rgb8, bgr8 and bayer_* images), thinned by
``--every N`` (every N-th frame or pair, before anything is decoded), then kept only where the board shows a new
view: ``--min-motion PX`` (stereorig.ros.views; 0 keeps every frame with a board). A rig's left and right
frames are paired by header stamp within ``--max-skew`` (stereorig.ros.pairing). ROS is imported only here,
and only when --bag is given, so the rest of the command line works without it.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from typing import Any, List

import numpy as np
import numpy.typing as npt

from stereorig.cli.errors import CliError

MIN_MOTION = 10.0  # px: far above a still board's detection noise (~0.1 px), below a hand-moved board's step
MAX_SKEW = 0.010  # s: a hand-held board moving 0.5 m/s shifts 5 mm in that time; synced rigs are far closer


def non_negative(text: str) -> float:
    """argparse type: a number >= 0."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number >= 0, got '{text}'") from None
    if not value >= 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"expected a number >= 0, got '{text}'")
    return value


def add_bag_arguments(p: argparse.ArgumentParser, stereo: bool) -> None:
    """--bag, its topic option(s), --min-motion and (stereo) --max-skew."""
    p.add_argument("--bag", metavar="FILE", help="read the views from a ROS 1 bag (needs rosbag: python3-rosbag)")
    if stereo:
        p.add_argument("--left-topic", metavar="T", help="with --bag: the left camera's sensor_msgs/Image topic")
        p.add_argument("--right-topic", metavar="T", help="with --bag: the right camera's sensor_msgs/Image topic")
        p.add_argument(
            "--max-skew",
            type=non_negative,
            default=MAX_SKEW,
            metavar="S",
            help=f"with --bag: pair left and right frames whose header stamps are at most S seconds "
            f"apart (default {MAX_SKEW:g})",
        )
    else:
        p.add_argument("--topic", metavar="T", help="with --bag: the camera's sensor_msgs/Image topic")
    p.add_argument(
        "--min-motion",
        type=non_negative,
        default=MIN_MOTION,
        metavar="PX",
        help=f"with --bag: keep a frame only when its board corners moved PX pixels on average from every "
        f"view kept so far (default {MIN_MOTION:g}; 0 keeps every frame with the board)",
    )


@dataclass
class BagViews:
    """The chosen views: one image list per camera and their labels ("topic@secs.nanosecs")."""

    images: List[List[npt.NDArray[np.uint8]]]
    labels: List[List[str]]


def _open(path: str) -> Any:
    from stereorig.ros.bag import Bag, BagError

    try:
        return Bag(path)
    except ImportError as error:
        raise CliError(f"--bag: {error}") from None
    except BagError as error:
        raise CliError(f"--bag: {error}") from None


def _stamps(bag: Any, topic: str, option: str) -> List[int]:
    from stereorig.ros.bag import BagError

    try:
        return list(bag.stamps(topic))
    except BagError as error:
        raise CliError(f"{option}: {error}") from None


def _frames(bag: Any, topic: str, option: str, wanted: List[int]) -> List[Any]:
    """Frames of ``wanted`` stamps, in the order of ``wanted``."""
    from stereorig.ros.bag import BagError

    chosen = set(wanted)
    try:
        by_stamp = {f.stamp: f for f in bag.frames(topic, keep=chosen.__contains__)}
    except BagError as error:
        raise CliError(f"{option}: {error}") from None
    return [by_stamp[s] for s in wanted]


def _select(frames: List[List[Any]], target: Any, args: argparse.Namespace) -> BagViews:
    from stereorig.ros.views import select_views

    selection = select_views(
        [[f.image for f in side] for side in frames], target, args.min_motion, getattr(args, "threads", 0)
    )
    print(f"bag {args.bag}: {selection.summary(len(frames[0]), args.min_motion)}")
    if not selection.kept:
        raise CliError(f"--bag: none of the {len(frames[0])} frames read shows the board: check --size and the topic")
    return BagViews(
        [[side[i].image for i in selection.kept] for side in frames],
        [[side[i].label for i in selection.kept] for side in frames],
    )


def mono_views(args: argparse.Namespace, target: Any) -> BagViews:
    """The views of ``args.topic`` in ``args.bag``."""
    if not args.topic:
        raise CliError("--topic: give the image topic to calibrate from with --bag", 2)
    bag = _open(args.bag)
    with bag:
        stamps = sorted(set(_stamps(bag, args.topic, "--topic")))
        if not stamps:
            raise CliError(f"--topic: {args.topic!r} has no messages in {args.bag}")
        frames = _frames(bag, args.topic, "--topic", stamps[:: args.every])
    return _select([frames], target, args)


def stereo_views(args: argparse.Namespace, target: Any) -> BagViews:
    """The views of ``args.left_topic`` and ``args.right_topic`` in ``args.bag``, paired by stamp."""
    from stereorig.ros.pairing import pair_by_stamp

    for option, topic in (("--left-topic", args.left_topic), ("--right-topic", args.right_topic)):
        if not topic:
            raise CliError(f"{option}: give the image topic of that camera with --bag", 2)
    bag = _open(args.bag)
    with bag:
        left = _stamps(bag, args.left_topic, "--left-topic")
        right = _stamps(bag, args.right_topic, "--right-topic")
        pairing = pair_by_stamp(left, right, args.max_skew)
        print(f"bag {args.bag}: {pairing.summary()} (max skew {1e3 * args.max_skew:g} ms)")
        if not pairing.pairs:
            raise CliError(
                f"--max-skew: no frame of {args.left_topic} ({len(set(left))}) has one of "
                f"{args.right_topic} ({len(set(right))}) within {1e3 * args.max_skew:g} ms"
                f"{closest(left, right)}"
            )
        pairs = pairing.pairs[:: args.every]
        frames = [
            _frames(bag, args.left_topic, "--left-topic", [a for a, _ in pairs]),
            _frames(bag, args.right_topic, "--right-topic", [b for _, b in pairs]),
        ]
    return _select(frames, target, args)


def closest(left: List[int], right: List[int]) -> str:
    """ ", the closest are 40.000 ms apart" (or nothing when a side is empty)."""
    if not left or not right:
        return ""
    ordered = np.sort(np.asarray(right, dtype=np.int64))
    stamps = np.asarray(left, dtype=np.int64)
    i = np.clip(np.searchsorted(ordered, stamps), 1, len(ordered) - 1) if len(ordered) > 1 else np.zeros_like(stamps)
    gaps = np.minimum(np.abs(ordered[i] - stamps), np.abs(ordered[np.maximum(i - 1, 0)] - stamps))
    return f", the closest are {1e-6 * float(gaps.min()):.3f} ms apart"
