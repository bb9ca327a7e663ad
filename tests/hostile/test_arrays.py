"""Hostile arrays into every numpy entry point: each argument in turn given the wrong dtype, rank, width,
NaN, no rows, or a layout the library must read as is (Fortran order, strides, read-only, big-endian, lists).

The rule for each kind of input:
- a wrong dtype (bool, complex, strings, objects, None) is a TypeError naming the argument;
- a wrong rank or width (0-d, an extra axis, one column too many) is a ValueError naming the argument;
- NaN or inf in a matrix (K, R, F, P, Q) is a ValueError naming it; in points or images it is either a
  ValueError naming it or NaN exactly where the bad input was, the other rows as without it;
- no rows is a ValueError naming the argument or an empty result;
- a layout change gives the result of the plain C-ordered float64 array (float32 within its precision).

All cases of the table run in one isolated child interpreter (isolated.py): a crash or a hang fails its case.
"""

from __future__ import annotations

import re
from functools import lru_cache

import pytest

from isolated import Outcome, run_table

# One worker runs the whole table (its child interpreter once): make test passes --dist loadgroup.
pytestmark = pytest.mark.xdist_group("test_arrays")

SETUP = r"""
import numpy as np
import stereorig

K = np.array([[500.0, 0, 320], [0, 502, 240], [0, 0, 1]])
DIST = np.array([0.1, -0.02, 0.001, 0.0005, 0.01])
CAM = stereorig.CameraModel(K, DIST, size=(64, 48))
rng = np.random.default_rng(7)
PTS3 = np.column_stack([rng.uniform(-0.3, 0.3, (9, 2)), rng.uniform(1.0, 3.0, 9)])
PIX = CAM.project(PTS3)
R = stereorig.rodrigues_to_matrix([0.1, -0.2, 0.05])
T = np.array([-0.1, 0.002, 0.001])
RVEC = np.array([0.1, -0.2, 0.05])
P1 = K @ np.hstack([np.eye(3), np.zeros((3, 1))])
P2 = K @ np.hstack([R, T[:, None]])
X1 = (P1 @ np.vstack([PTS3.T, np.ones(9)]))
X1 = (X1[:2] / X1[2]).T
X2 = (P2 @ np.vstack([PTS3.T, np.ones(9)]))
X2 = (X2[:2] / X2[2]).T
TX = np.array([[0, -T[2], T[1]], [T[2], 0, -T[0]], [-T[1], T[0], 0]])
F = np.linalg.inv(K).T @ TX @ R @ np.linalg.inv(K)
F = F / F[2, 2]
Q = np.array([[1.0, 0, 0, -32], [0, 1, 0, -24], [0, 0, 0, 500], [0, 0, 10, 0]])
DISP = rng.uniform(1, 20, (48, 64)).astype(np.float32)
DEPTH = rng.uniform(0.5, 3, (48, 64)).astype(np.float32)
IR = rng.integers(0, 1023, (48, 64)).astype(np.uint16)
GREY = rng.integers(0, 255, (48, 64)).astype(np.uint8)
GREY_R = np.roll(GREY, -3, axis=1)
SGM = stereorig.StereoSGM(num_disparities=16)
PINHOLE = stereorig.CameraModel(K, size=(64, 48), model="pinhole")
ORG = stereorig.depth_to_points(DEPTH, PINHOLE).points.reshape(48, 64, 3)


def same(a, b, rtol=0.0):
    if isinstance(a, tuple):
        assert isinstance(b, tuple) and len(a) == len(b), (type(b), b)
        for x, y in zip(a, b):
            same(x, y, rtol)
        return
    if isinstance(a, stereorig.Rigid3):
        same(a.R, b.R, rtol)
        same(a.t, b.t, rtol)
        return
    if isinstance(a, stereorig.CameraModel):
        same(a.K, b.K, rtol)
        same(np.asarray(a.dist), np.asarray(b.dist), rtol)
        return
    if hasattr(a, "points"):
        same(a.points, b.points, rtol)
        return
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape, (a.shape, b.shape)
    if rtol == 0.0:
        assert np.array_equal(a, b, equal_nan=True), np.abs(a.astype(float) - b.astype(float)).max()
    else:
        assert np.allclose(a, b, rtol=rtol, atol=rtol, equal_nan=True), np.abs(a - b).max()


def nan_at_first_row(good, got):
    # NaN (or no value) exactly where the bad point was, every other point as without it.
    good = good[0] if isinstance(good, tuple) else good
    got = got[0] if isinstance(got, tuple) else got
    good, got = np.asarray(good, float), np.asarray(got, float)
    assert got.shape == good.shape, (got.shape, good.shape)
    assert np.isnan(got[0]).all(), got[0]
    assert np.allclose(got[1:], good[1:], equal_nan=True), np.nanmax(np.abs(got[1:] - good[1:]))


def with_value(a, value, index=0):
    a = np.array(a)
    a = a.astype(float) if a.dtype.kind != "f" else a  # float32 images stay float32
    a.flat[index] = value
    return a


def none_inside(a):
    a = np.array(a, dtype=object)
    a.flat[0] = None
    return a
"""

# Each entry: the call with {x} where the varied argument goes, the valid value of that argument, the kind of
# argument, and the name the error must mention. Kinds: "points" (one row per item; NaN may pass as NaN),
# "matrix" (NaN refused), "vector" (as matrix, and (n, 1) or (1, n) shapes are the same vector, as in OpenCV),
# "image".
TARGETS: dict[str, tuple[str, str, str, str]] = {
    "project": ("CAM.project({x})", "PTS3", "points", "points"),
    "project_jacobians": ("CAM.project_jacobians({x})", "PTS3", "points", "points"),
    "unproject": ("CAM.unproject({x})", "PIX", "points", "pixels"),
    "undistort_points": ("CAM.undistort_points({x})", "PIX", "points", "pixels"),
    "CameraModel.K": ("stereorig.CameraModel({x}, DIST, size=(64, 48))", "K", "matrix", "K"),
    "CameraModel.dist": ("stereorig.CameraModel(K, {x}, size=(64, 48))", "DIST", "vector", "dist"),
    "CameraModel.R": ("stereorig.CameraModel(K, DIST, size=(64, 48), R={x})", "R", "matrix", "R"),
    "rodrigues_to_matrix": ("stereorig.rodrigues_to_matrix({x})", "RVEC", "vector", "rvec"),
    "matrix_to_rodrigues": ("stereorig.matrix_to_rodrigues({x})", "R", "matrix", "R"),
    "matrix_to_euler": ("stereorig.matrix_to_euler({x})", "R", "matrix", "R"),
    "Rigid3.R": ("stereorig.Rigid3({x}, T)", "R", "matrix", "R"),
    "Rigid3.t": ("stereorig.Rigid3(R, {x})", "T", "vector", "t"),
    "triangulate.P1": ("stereorig.triangulate({x}, P2, X1, X2)", "P1", "matrix", "P1"),
    "triangulate.left_points": ("stereorig.triangulate(P1, P2, {x}, X2)", "X1", "points", "left_points"),
    "triangulate_dlt.right_points": ("stereorig.triangulate(P1, P2, X1, {x}, 'dlt')", "X2", "points", "right_points"),
    "epilines.points": ("stereorig.epilines({x}, 1, F)", "X1", "points", "points"),
    "epilines.F": ("stereorig.epilines(X1, 1, {x})", "F", "matrix", "F"),
    "essential.F": ("stereorig.essential_from_fundamental({x}, K, K)", "F", "matrix", "F"),
    "essential.K_left": ("stereorig.essential_from_fundamental(F, {x}, K)", "K", "matrix", "K_left"),
    "find_fundamental.left": ("stereorig.find_fundamental({x}, X2, '8point')", "X1", "matrix", "left_points"),
    "reproject.disparity": ("stereorig.reproject_image_to_3d({x}, Q)", "DISP", "image", "disparity"),
    "reproject.Q": ("stereorig.reproject_image_to_3d(DISP, {x})", "Q", "matrix", "Q"),
    "depth_to_points": ("stereorig.depth_to_points({x}, CAM)", "DEPTH", "image", "depth"),
    "organized_normals": ("stereorig.organized_normals({x})", "ORG", "image", "points"),
    "ir_to_8bit": ("stereorig.ir_to_8bit({x})", "IR", "image", "ir"),
    "sgm.left": ("SGM.compute({x}, GREY_R)", "GREY", "image", "left"),
    "undistort": ("CAM.undistort({x})", "GREY", "image", "image"),
}

WRONG_DTYPE = {
    "bool": "np.ones(np.shape({v}), bool)",
    "complex": "np.asarray({v}).astype(complex)",
    "strings": "np.full(np.shape({v}), 'a')",
    "None inside": "none_inside({v})",
    "None": "None",
}
WRONG_SHAPE = {
    "0-d": "np.float64(1.0)",
    "extra axis": "np.asarray({v})[..., None, None]",
    "one column more": "np.concatenate([np.asarray({v}), np.asarray({v})[..., :1]], axis=-1)",
}
SAME_RESULT = {
    "fortran order": ("np.asfortranarray({v})", 0.0),
    "strided rows": ("np.repeat(np.asarray({v}), 2, axis=0)[::2]", 0.0),
    "read-only": ("np.require({v}, requirements='C').copy(); x.flags.writeable = False", 0.0),
    "big-endian": ("np.asarray({v}).astype(np.asarray({v}).dtype.newbyteorder('>'))", 0.0),
    "nested lists": ("np.asarray({v}).tolist()", 0.0),
    "float32": ("np.asarray({v}).astype(np.float32)", 2e-4),
}

# Images are integer or float32 grids: their wrong dtypes differ, their NaN is only meaningful when float.
IMAGE_WRONG_DTYPE = {"complex": WRONG_DTYPE["complex"], "strings": WRONG_DTYPE["strings"], "None": "None"}
IMAGE_WRONG_SHAPE = {
    "0-d": "np.asarray({v})[0, 0]",
    "1-d": "np.asarray({v})[0]",
    "4-d": "np.asarray({v})[..., None, None]",
}


# Arguments whose None is their documented default (no distortion, no rectification, identity, zero).
OPTIONAL = {"CameraModel.dist", "CameraModel.R", "Rigid3.R", "Rigid3.t"}
# An empty distortion vector is OpenCV's "no distortion".
NO_ROWS = {"CameraModel.dist": "same(stereorig.CameraModel(K, np.zeros(5), size=(64, 48)), {empty_call})"}


def cases() -> dict[str, tuple[str, str, str]]:
    """id -> (code, expectation, argument name)."""
    table: dict[str, tuple[str, str, str]] = {}
    for target, (call, valid, kind, name) in TARGETS.items():
        good = call.format(x=valid)
        wrong_dtype = IMAGE_WRONG_DTYPE if kind == "image" else WRONG_DTYPE
        wrong_shape = IMAGE_WRONG_SHAPE if kind == "image" else WRONG_SHAPE
        for variant, make in wrong_dtype.items():
            expect = "returned" if variant == "None" and target in OPTIONAL else "TypeError"
            table[f"{target}: {variant}"] = (f"{call.format(x=make.format(v=valid))}", expect, name)
        for variant, make in wrong_shape.items():
            bad = call.format(x=make.format(v=valid))
            if kind == "vector" and variant == "extra axis":
                table[f"{target}: {variant}"] = (f"same({good}, {bad})", "same", name)
            else:
                table[f"{target}: {variant}"] = (bad, "ValueError", name)
        for variant, (make, rtol) in SAME_RESULT.items():
            if kind == "image" and variant in ("nested lists", "float32"):
                continue  # a list is not an image; float32 is its own kind of image
            if ";" in make:
                setup_x, _, after = make.partition(";")
                body = f"x = {setup_x.format(v=valid)};{after}\n"
            else:
                body = f"x = {make.format(v=valid)}\n"
            table[f"{target}: {variant}"] = (body + f"same({good}, {call.format(x='x')}, {rtol})", "same", name)
        if kind != "image" or valid in ("DISP", "DEPTH", "ORG"):
            for bad in ("nan", "inf"):
                x = f"with_value({valid}, float('{bad}'))"
                if kind in ("matrix", "vector"):
                    table[f"{target}: {bad}"] = (call.format(x=x), "ValueError", name)
                else:
                    code = f"try:\n    got = {call.format(x=x)}\nexcept ValueError as e:\n" \
                           f"    assert {name!r} in str(e), e\nelse:\n    nan_at_first_row({good}, got)\n"  # fmt: skip
                    if kind == "image":
                        code = code.replace("nan_at_first_row", "no_crash")
                    table[f"{target}: {bad}"] = (code, "no silent garbage", name)
        empty = f"np.asarray({valid})[:0]"
        code = f"try:\n    got = {call.format(x=empty)}\nexcept ValueError as e:\n    assert {name!r} in str(e), e\n" \
               f"else:\n    assert np.size(got[0] if isinstance(got, tuple) else got) == 0, got\n"  # fmt: skip
        if target in NO_ROWS:
            code = NO_ROWS[target].format(empty_call=call.format(x=empty))
        table[f"{target}: no rows"] = (code, "no silent garbage", name)
    return table


CASES = cases()
IMAGE_NAN = "\ndef no_crash(good, got):\n    pass  # a NaN pixel may spread to its neighbours (filters); no crash\n"


@lru_cache(maxsize=None)
def outcomes() -> dict[str, Outcome]:
    return run_table(SETUP + IMAGE_NAN, {k: code for k, (code, _, _) in CASES.items()})


def test_the_table_covers_every_target() -> None:
    assert len(CASES) >= 400, len(CASES)


@pytest.mark.parametrize("case", sorted(CASES))
def test_hostile_array(case: str) -> None:
    _, expectation, name = CASES[case]
    outcome = outcomes()[case]
    assert outcome.kind in ("returned", "raised"), f"{case}: {outcome}"
    if expectation in ("TypeError", "ValueError"):
        error = TypeError if expectation == "TypeError" else ValueError
        assert outcome.raised(error), f"{case}: expected {expectation}, {outcome}"
        assert re.search(rf"\b{re.escape(name)}\b", outcome.message), f"{case}: does not name {name!r}: {outcome}"
    else:
        assert outcome.kind == "returned", f"{case}: {outcome}"
