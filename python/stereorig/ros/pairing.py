"""Left/right frames of a stereo rig paired by header stamp, with the skew of the pairs and what stayed unpaired.

Two frames pair when each is the other's nearest in time and they are at most ``max_skew`` apart: mutual
nearest neighbours, so every frame is in at most one pair and a dropped frame on one side does not shift the
pairing of the frames after it (as a greedy "next right frame" would).
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass, field
from typing import List, Sequence, Tuple

import numpy as np


@dataclass
class Pairing:
    """``pairs`` (left stamp, right stamp) in time order; ``unpaired_left``/``unpaired_right`` stamps."""

    pairs: List[Tuple[int, int]] = field(default_factory=list)
    unpaired_left: List[int] = field(default_factory=list)
    unpaired_right: List[int] = field(default_factory=list)

    @property
    def skews(self) -> np.ndarray:
        """|right - left| of every pair, seconds."""
        return np.array([abs(r - left) for left, r in self.pairs], dtype=np.float64) * 1e-9

    def summary(self) -> str:
        """ "12 pairs, skew median 3.000 ms, max 3.000 ms; unpaired: 1 left, 0 right"."""
        skews = self.skews
        timing = (
            f"skew median {1e3 * float(np.median(skews)):.3f} ms, max {1e3 * float(skews.max()):.3f} ms"
            if skews.size
            else "no skew to report"
        )
        return (
            f"{len(self.pairs)} pairs, {timing}; unpaired: {len(self.unpaired_left)} left, "
            f"{len(self.unpaired_right)} right"
        )


def _nearest(sorted_stamps: Sequence[int], stamp: int) -> int:
    """Index of the stamp nearest ``stamp`` in a non-empty sorted list (the earlier one on a tie)."""
    i = bisect.bisect_left(sorted_stamps, stamp)
    if i == 0:
        return 0
    if i == len(sorted_stamps):
        return i - 1
    return i - 1 if stamp - sorted_stamps[i - 1] <= sorted_stamps[i] - stamp else i


def pair_by_stamp(left: Sequence[int], right: Sequence[int], max_skew: float) -> Pairing:
    """Pairs left and right stamps (ns; repeats ignored) at most ``max_skew`` seconds apart (see the module)."""
    if not max_skew >= 0:
        raise ValueError(f"max_skew: expected a non-negative number of seconds, got {max_skew!r}")
    tolerance = round(max_skew * 1e9)
    lefts, rights = sorted(set(left)), sorted(set(right))
    result = Pairing()
    if not lefts or not rights:
        return Pairing([], lefts, rights)
    paired_right = set()
    for stamp in lefts:
        j = _nearest(rights, stamp)
        partner = rights[j]
        if abs(partner - stamp) <= tolerance and lefts[_nearest(lefts, partner)] == stamp:
            result.pairs.append((stamp, partner))
            paired_right.add(partner)
        else:
            result.unpaired_left.append(stamp)
    result.unpaired_right = [s for s in rights if s not in paired_right]
    return result
