"""No crash from Python: an object whose __init__ never ran is refused, for every class the module exports.

Each case runs in its own interpreter, so a crash fails that case with its signal instead of ending the suite.
"""

from __future__ import annotations

import pickle
import subprocess
import sys

import pytest

import stereorig
from stereorig import _core

CLASSES = sorted(
    name for name, value in vars(_core).items() if isinstance(value, type) and not issubclass(value, BaseException)
)


def run(code: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)


def test_the_module_exports_classes() -> None:
    assert {"CameraModel", "StereoSGM", "Undistorter", "Rigid3"} <= set(CLASSES)


@pytest.mark.parametrize("name", CLASSES)
def test_new_without_init_is_a_type_error(name: str) -> None:
    # The calls the hostile report crashed with, on an object made by __new__ alone.
    code = f"""
import stereorig._core as c
cls = c.{name}
try:
    obj = cls.__new__(cls)
except TypeError as e:
    assert "{name}" in str(e) and "__init__" in str(e), e
    print("refused")
else:
    repr(obj); str(obj); obj == obj
    print("made", type(obj))
"""
    r = run(code)
    assert r.returncode == 0, f"exit {r.returncode}: {r.stderr[-2000:]}"
    assert r.stdout.strip() == "refused", r.stdout


@pytest.mark.parametrize("base", ["pybind11_object", "object"])
def test_a_base_class_new_is_refused(base: str) -> None:
    # The other way to allocate without __init__: a base class's __new__ (CPython refuses it as "not safe" once
    # the class's allocation differs from its base's).
    code = f"""
import stereorig._core as c
base = c.CameraModel.__mro__[1] if {base!r} == "pybind11_object" else object
for cls in (c.CameraModel, c.StereoSGM, c.Rigid3):
    try:
        obj = base.__new__(cls)
    except TypeError as e:
        assert "not safe" in str(e), e
    else:
        repr(obj)
        raise SystemExit("made " + cls.__name__)
class Mine(c.Rigid3):
    pass
try:
    base.__new__(Mine)
except TypeError:
    print("refused")
"""
    r = run(code)
    assert r.returncode == 0 and r.stdout.strip() == "refused", (r.returncode, r.stdout, r.stderr[-2000:])


def test_subclasses_are_refused_too() -> None:
    r = run(
        "import stereorig._core as c\n"
        "class Mine(c.Rigid3): pass\n"
        "try:\n    Mine.__new__(Mine)\nexcept TypeError as e:\n    print('refused', 'Mine' in str(e))\n"
        "m = Mine()\nprint(m.R.shape)\n"
    )
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["refused", "True", "(3,"] + ["3)"]


def test_pickling_still_works_without_new() -> None:
    cam = stereorig.CameraModel([[500.0, 0, 320], [0, 500, 240], [0, 0, 1]], [0.1, -0.05, 0, 0, 0], size=(640, 480))
    cam.name = "left"
    again = pickle.loads(pickle.dumps(cam))
    assert again == cam and again.name == "left"
    import copy

    assert copy.deepcopy(cam) == cam
    enums = [v for v in vars(_core).values() if isinstance(v, type) and hasattr(v, "__members__")]
    assert enums, "the module binds enums"
    for enum in enums:
        for member in enum.__members__.values():
            assert pickle.loads(pickle.dumps(member)) == member


def test_a_bad_pickle_state_is_a_value_error() -> None:
    with pytest.raises(ValueError, match="pickle"):
        _core._reconstruct(stereorig.CameraModel, (1, 2))
    with pytest.raises(TypeError, match="pickling"):
        _core._reconstruct(int, 3)
