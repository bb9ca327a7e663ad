"""Out of memory is a MemoryError, and the process goes on: each case runs in a child whose address space is
capped (RLIMIT_AS) far below what the call asks for, so nothing is really allocated."""

from __future__ import annotations

import subprocess
import sys

import pytest

CALLS = {
    "Undistorter maps (OpenCV's allocator)": "stereorig.Undistorter(CAM, size=(32000, 32000))",
    "undistort_rectify_map": "CAM.undistort_rectify_map(None, None, (32000, 32000))",
    "SGM cost volume (std::bad_alloc)": "stereorig.StereoSGM(num_disparities=4096, num_threads=1).compute(BIG, BIG)",
    "ray table": "stereorig.DepthRayTable(stereorig.CameraModel(K, size=(32000, 32000), model='pinhole'))",
}

CHILD = """
import resource
import numpy as np
import stereorig
K = [[500.0, 0, 320], [0, 500, 240], [0, 0, 1]]
CAM = stereorig.CameraModel(K, [0.1, 0, 0, 0, 0], size=(640, 480))
BIG = np.zeros((4000, 8000), np.uint8)
resource.setrlimit(resource.RLIMIT_AS, (3 << 30, 3 << 30))
try:
    {call}
except MemoryError as e:
    assert "out of memory" in str(e), e
    print("MemoryError")
print(float(np.ones(1000).sum()))  # still usable
"""


@pytest.mark.parametrize("name", sorted(CALLS))
def test_out_of_memory_is_a_memory_error(name: str) -> None:
    r = subprocess.run([sys.executable, "-c", CHILD.format(call=CALLS[name])], capture_output=True, text=True,
                       timeout=60)  # fmt: skip
    assert r.returncode == 0, r.stderr[-2000:]
    assert r.stdout.split() == ["MemoryError", "1000.0"], r
