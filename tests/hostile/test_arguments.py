"""Hostile scalars into every numeric, flag and name argument: one error naming the argument and what it takes.

For each integer argument: 2**40 (over a C int) and 2**70 (over 64 bits) are ValueErrors naming it, 2.5, "3" and
None TypeErrors; numpy integers (int64, int32, uint16) give the result of the Python int. For each float
argument: "1" and None are TypeErrors, 10**400 a ValueError, numpy float32/float64/int64 the Python float's
result. Flags refuse strings and take numpy.bool_; names refuse numbers. Never pybind11's overload dump.

All cases run in isolated child interpreters (isolated.py).
"""

from __future__ import annotations

import re
from functools import lru_cache

import pytest

from isolated import Outcome, run_table

# One worker runs the whole table (its child interpreter once): make test passes --dist loadgroup.
pytestmark = pytest.mark.xdist_group("test_arguments")

SETUP = r"""
import re

import numpy as np
import stereorig

K = np.array([[500.0, 0, 320], [0, 502, 240], [0, 0, 1]])
CAM = stereorig.CameraModel(K, [0.1, -0.02, 0, 0, 0], size=(64, 48))
rng = np.random.default_rng(3)
X1 = rng.uniform(0, 60, (20, 2))
X2 = X1 + rng.uniform(-1, 1, (20, 2)) + [3, 0]
F = np.array([[0, 0, 0], [0, 0, -1.0], [0, 1, 0]])
GREY = rng.integers(0, 255, (24, 48)).astype(np.uint8)
IR = rng.integers(0, 1023, (24, 48)).astype(np.uint16)
BOARD = stereorig.Chessboard(9, 6, 0.025)
DATA = "/usr/share/doc/opencv-doc/examples/data/"
ORG = np.dstack([*np.meshgrid(np.linspace(-1, 1, 8), np.linspace(-1, 1, 6)), np.full((6, 8), 2.0)])
ZM = np.linspace(0.5, 3, 30)
ZT = 1.01 * ZM + 0.02 * ZM**2


def key(result):
    # What two calls must agree on: arrays by value, objects by their repr (every bound class prints its state).
    if isinstance(result, tuple):
        return tuple(key(r) for r in result)
    if isinstance(result, np.ndarray):
        return ("array", result.shape, result.tobytes())
    if hasattr(result, "correction"):
        return key(result.correction)
    if hasattr(result, "F"):
        return key(result.F)
    if hasattr(result, "corners"):
        return key(np.asarray(result.corners))
    return repr(result)


NUMBER = re.compile(r"-?\d+\.?\d*(?:e[-+]?\d+)?")


def close(a, b):
    # float32 arguments differ from the float64 value in their last bits: compare the numbers to 1e-6
    if isinstance(a, tuple):
        for x, y in zip(a, b, strict=True):
            close(x, y)
        return
    if isinstance(a, np.ndarray):
        assert np.allclose(np.asarray(a, float), np.asarray(b, float), rtol=1e-6, atol=1e-9), (a, b)
        return
    na, nb = NUMBER.findall(repr(a)), NUMBER.findall(repr(b))
    assert NUMBER.sub("#", repr(a)) == NUMBER.sub("#", repr(b)) and len(na) == len(nb), (a, b)
    assert np.allclose([float(x) for x in na], [float(x) for x in nb], rtol=1e-6, atol=1e-9), (a, b)
"""

# name -> (call with {x} for the argument, its valid value, kind "int" | "float" | "bool" | "str", argument name,
#          compare numerically (float32 inputs) or exactly)
TARGETS: dict[str, tuple[str, str, str, str]] = {
    "StereoSGM.num_disparities": ("stereorig.StereoSGM(num_disparities={x})", "32", "int", "num_disparities"),
    "StereoSGM.p1": ("stereorig.StereoSGM(p1={x})", "7", "int", "p1"),
    "StereoSGM.speckle_size": ("stereorig.StereoSGM(speckle_size={x})", "100", "int", "speckle_size"),
    "StereoSGM.num_threads": ("stereorig.StereoSGM(num_threads={x})", "1", "int", "num_threads"),
    "StereoSGM.uniqueness": ("stereorig.StereoSGM(uniqueness={x})", "0.05", "float", "uniqueness"),
    "StereoSGM.lr_check": ("stereorig.StereoSGM(lr_check={x})", "1.0", "float", "lr_check"),
    "StereoSGM.subpixel": ("stereorig.StereoSGM(subpixel={x})", "True", "bool", "subpixel"),
    "StereoSGM.simd": ("stereorig.StereoSGM(simd={x})", "'auto'", "str", "simd"),
    "StereoSGM.compute.return_confidence": (
        "stereorig.StereoSGM(num_disparities=16).compute(GREY, np.roll(GREY, -2, 1), return_confidence={x})",
        "True", "bool", "return_confidence",
    ),
    "StereoBlockMatcher.block_size": ("stereorig.StereoBlockMatcher(block_size={x})", "9", "int", "block_size"),
    "StereoBlockMatcher.num_disparities": (
        "stereorig.StereoBlockMatcher(num_disparities={x})", "32", "int", "num_disparities",
    ),
    "load_camera.index": ("stereorig.load_camera(DATA + 'left_intrinsics.yml', {x})", "0", "int", "index"),
    "epilines.which_image": ("stereorig.epilines(X1, {x}, F)", "1", "int", "which_image"),
    "find_fundamental.max_iterations": (
        "stereorig.find_fundamental(X1, X2, max_iterations={x})", "200", "int", "max_iterations",
    ),
    "find_fundamental.threshold": ("stereorig.find_fundamental(X1, X2, threshold={x})", "1.0", "float", "threshold"),
    "find_fundamental.method": ("stereorig.find_fundamental(X1, X2, method={x})", "'8point'", "str", "method"),
    "triangulate.method": (
        "stereorig.triangulate(K @ np.eye(3, 4), K @ np.eye(3, 4) + [[0, 0, 0, -50]] * 3, X1, X2, method={x})",
        "'dlt'", "str", "method",
    ),
    "rotation_x.angle": ("stereorig.rotation_x({x})", "0.5", "float", "angle"),
    "euler_to_matrix.psi": ("stereorig.euler_to_matrix({x}, 0.2, 0.3)", "0.1", "float", "psi"),
    "optimal_new_K.alpha": ("CAM.optimal_new_K({x})", "0.5", "float", "alpha"),
    "depth_resolution.depth": ("stereorig.depth_resolution({x}, 500.0, 0.1)", "2.0", "float", "depth"),
    "depth_resolution.focal_px": ("stereorig.depth_resolution(2.0, {x}, 0.1)", "500.0", "float", "focal_px"),
    "ir_to_8bit.low_percent": ("stereorig.ir_to_8bit(IR, low_percent={x})", "0.5", "float", "low_percent"),
    "organized_normals.max_relative_jump": (
        "stereorig.organized_normals(ORG, max_relative_jump={x})", "0.05", "float", "max_relative_jump",
    ),
    "DepthErrorModel.focal_px": ("stereorig.DepthErrorModel(focal_px={x})", "580.0", "float", "focal_px"),
    "DepthCorrection.b": ("stereorig.DepthCorrection(b={x})", "1.0", "float", "b"),
    "fit_depth_correction.degree": ("stereorig.fit_depth_correction(ZM, ZT, degree={x})", "2", "int", "degree"),
    "fit_depth_correction.reject_sigma": (
        "stereorig.fit_depth_correction(ZM, ZT, reject_sigma={x})", "3.0", "float", "reject_sigma",
    ),
    "detect.max_search_side": (
        "stereorig.detect(GREY, BOARD, max_search_side={x})", "1280", "int", "max_search_side",
    ),
    "detect.refine": ("stereorig.detect(GREY, BOARD, refine={x})", "True", "bool", "refine"),
    "detect.window_fraction": ("stereorig.detect(GREY, BOARD, window_fraction={x})", "0.7", "float", "window_fraction"),
    "VideoMode.width": ("stereorig.VideoMode({x}, 480, 30.0, 'gray8')", "640", "int", "width"),
    "VideoMode.fps": ("stereorig.VideoMode(640, 480, {x}, 'gray8')", "30.0", "float", "fps"),
    "SpeckleProjector.seed": ("stereorig.SpeckleProjector(seed={x})", "1", "uint64", "seed"),
    "find_fundamental.seed": ("stereorig.find_fundamental(X1, X2, seed={x})", "5", "uint64", "seed"),
    "Chessboard.square": ("stereorig.Chessboard(9, 6, {x})", "0.025", "float", "square"),
}  # fmt: skip

VARIANTS = {
    "int": {
        "2**40": ("2**40", "ValueError"),
        "2**70": ("2**70", "ValueError"),
        "2.5": ("2.5", "TypeError"),
        "string": ("'3'", "TypeError"),
        "None": ("None", "TypeError"),
        "numpy int64": ("np.int64({v})", "same"),
        "numpy int32": ("np.int32({v})", "same"),
        "numpy uint16": ("np.uint16({v})", "same"),
    },
    "float": {
        "string": ("'1'", "TypeError"),
        "None": ("None", "TypeError"),
        "10**400": ("10**400", "ValueError"),
        "numpy float32": ("np.float32({v})", "close"),
        "numpy float64": ("np.float64({v})", "same"),
        "list": ("[{v}]", "TypeError"),
    },
    "uint64": {
        "2**70": ("2**70", "ValueError"),
        "-1": ("-1", "ValueError"),
        "2.5": ("2.5", "TypeError"),
        "string": ("'3'", "TypeError"),
        "numpy uint64": ("np.uint64({v})", "same"),
        "2**40": ("2**40", "returned"),
    },
    # pybind11 takes None as False for a flag (as Python's truth), so None is not a case here
    "bool": {"string": ("'yes'", "TypeError"), "numpy bool": ("np.bool_({v})", "same"), "list": ("[]", "TypeError")},
    "str": {"int": ("3", "TypeError"), "list": ("['x']", "TypeError"), "None": ("None", "TypeError")},
}


def cases() -> dict[str, tuple[str, str, str]]:
    table = {}
    for target, (call, valid, kind, name) in TARGETS.items():
        for variant, (make, expect) in VARIANTS[kind].items():
            x = make.format(v=valid)
            if expect == "same":
                code = f"assert key({call.format(x=valid)}) == key({call.format(x=x)})"
            elif expect == "close":
                code = f"close({call.format(x=valid)}, {call.format(x=x)})"
            else:
                code = call.format(x=x)
            table[f"{target}: {variant}"] = (code, expect, name)
    return table


CASES = cases()


@lru_cache(maxsize=None)
def outcomes() -> dict[str, Outcome]:
    return run_table(SETUP, {k: code for k, (code, _, _) in CASES.items()})


@pytest.mark.parametrize("case", sorted(CASES))
def test_hostile_argument(case: str) -> None:
    _, expectation, name = CASES[case]
    outcome = outcomes()[case]
    assert outcome.kind in ("returned", "raised"), f"{case}: {outcome}"
    if expectation in ("TypeError", "ValueError"):
        error = TypeError if expectation == "TypeError" else ValueError
        assert outcome.raised(error), f"{case}: expected {expectation}, {outcome}"
        assert re.match(rf"{re.escape(name)}\b", outcome.message), f"{case}: does not start with {name!r}: {outcome}"
        assert "incompatible" not in outcome.message and "\n" not in outcome.message, f"{case}: {outcome}"
    else:
        assert outcome.kind == "returned", f"{case}: {outcome}"
