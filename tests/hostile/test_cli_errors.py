"""Every command-line failure is one line: `stereorig: error: ...` (or argparse's one-line usage error), exit 1 or
2, naming the option or the file at fault; never a traceback. Out-of-range numbers, impossible combinations,
missing, unreadable and non-UTF-8 paths, outputs that cannot be written, inputs with nothing usable in them.

The cases run `stereorig.cli.main.main(argv)` one after another in isolated children (isolated.py).
"""

from __future__ import annotations

from functools import lru_cache

import pytest

from isolated import Outcome, run_table

# One worker runs the whole table (its child interpreter once): make test passes --dist loadgroup.
pytestmark = pytest.mark.xdist_group("test_cli_errors")

SETUP = r"""
import contextlib, io, os, tempfile
import numpy as np
import stereorig
from stereorig.cli.main import main

DATA = "/usr/share/doc/opencv-doc/examples/data/"
L, R = DATA + "left01.jpg", DATA + "right01.jpg"
TMP = tempfile.mkdtemp(prefix="stereorig-cli-")
BLACK = os.path.join(TMP, "black.png")
stereorig.imwrite(BLACK, np.zeros((48, 64), np.uint8))
SMALL = os.path.join(TMP, "small.png")
stereorig.imwrite(SMALL, np.zeros((40, 64), np.uint8))
EMPTY = os.path.join(TMP, "empty.yaml")
open(EMPTY, "w").close()
DIR = os.path.join(TMP, "folder")
os.mkdir(DIR)
CAM = DATA + "left_intrinsics.yml"
OUT = os.path.join(TMP, "out")
NON_UTF8 = os.path.join(TMP, "caf\udce9.jpg")  # a byte 0xE9 that is not UTF-8, as os.fsdecode gives it


def run(*argv):
    err, out = io.StringIO(), io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
        try:
            status = main([str(a) for a in argv])
        except SystemExit as e:
            status = e.code
    text = err.getvalue()
    assert "Traceback" not in text, text
    lines = [ln for ln in text.splitlines() if not ln.startswith(("stereorig: note:", "stereorig: warning:"))]
    assert status in (1, 2), (status, text, out.getvalue()[-500:])
    assert len(lines) == 1, text
    assert "error:" in lines[0], text
    return lines[0]
"""

BOARD = "'--size', '9x6', '--square', '0.025'"
CAL = f"'calibrate', {BOARD}, '-o', OUT + '.yaml'"
DISP = "'disparity', L, R, '-o', OUT + '.pfm'"
ERR = "'depth-error', '--focal', '580', '--baseline', '0.075'"

# id -> (arguments as Python source, a text the error line must hold)
CASES: dict[str, tuple[str, str]] = {
    "no command": ("", "COMMAND"),
    "unknown command": ("'calibrat'", "calibrat"),
    # calibrate: numbers
    "calibrate --square 0": ("'calibrate', '--size', '9x6', '--square', '0', '-o', OUT, L", "--square"),
    "calibrate --square -1": ("'calibrate', '--size', '9x6', '--square', '-1', '-o', OUT, L", "--square"),
    "calibrate --square nan": ("'calibrate', '--size', '9x6', '--square', 'nan', '-o', OUT, L", "--square"),
    "calibrate --square inf": ("'calibrate', '--size', '9x6', '--square', 'inf', '-o', OUT, L", "--square"),
    "calibrate --square abc": ("'calibrate', '--size', '9x6', '--square', 'abc', '-o', OUT, L", "--square"),
    "calibrate no --square": ("'calibrate', '--size', '9x6', '-o', OUT, L", "--square"),
    "calibrate --size 9x": ("'calibrate', '--size', '9x', '--square', '0.025', '-o', OUT, L", "--size"),
    "calibrate --size -9x6": ("'calibrate', '--size', '-9x6', '--square', '0.025', '-o', OUT, L", "--size"),
    "calibrate --threads -1": (f"{CAL}, '--threads', '-1', L", "--threads"),
    "calibrate --threads abc": (f"{CAL}, '--threads', 'abc', L", "--threads"),
    "calibrate --threads 1e9": (f"{CAL}, '--threads', '1e9', L", "--threads"),
    "calibrate --radial 9": (f"{CAL}, '--radial', '9', L", "--radial"),
    "calibrate --reject-outliers 0": (f"{CAL}, '--reject-outliers', '0', L", "--reject-outliers"),
    "calibrate --reject-outliers x": (f"{CAL}, '--reject-outliers', 'x', L", "--reject-outliers"),
    "calibrate --robust foo": (f"{CAL}, '--robust', 'foo', L", "--robust"),
    "calibrate --robust huber:-1": (f"{CAL}, '--robust', 'huber:-1', L", "--robust"),
    "calibrate --robust huber:x": (f"{CAL}, '--robust', 'huber:x', L", "--robust"),
    "calibrate --every 0": (f"{CAL}, '--every', '0', L", "--every"),
    "calibrate --min-motion -1": (f"{CAL}, '--min-motion', '-1', L", "--min-motion"),
    "calibrate --min-motion nan": (f"{CAL}, '--min-motion', 'nan', L", "--min-motion"),
    "calibrate --model nope": (f"{CAL}, '--model', 'nope', L", "--model"),
    "calibrate --fix zz": (f"{CAL}, '--fix', 'zz', L", "zz"),
    "calibrate --format xml": (f"{CAL}, '--format', 'xml', L", "--format"),
    "calibrate charuco marker too big": (
        "'calibrate', '--size', '5x7', '--square', '0.02', '--pattern', 'charuco', '--marker', '0.03', "
        "'-o', OUT, L", "marker",
    ),
    "calibrate charuco dictionary": (
        "'calibrate', '--size', '5x7', '--square', '0.02', '--pattern', 'charuco', '--dictionary', 'DICT_NOPE', "
        "'-o', OUT, L", "DICT_NOPE",
    ),
    # calibrate: files
    "calibrate missing image": (f"{CAL}, os.path.join(TMP, 'nosuch.jpg')", "nosuch.jpg"),
    "calibrate folder as image": (f"{CAL}, DIR", "folder"),
    "calibrate non-UTF-8 path": (f"{CAL}, NON_UTF8", "caf"),
    "calibrate no board anywhere": (f"{CAL}, BLACK, BLACK", "board"),
    "calibrate no images": (f"{CAL}", "IMAGE"),
    "calibrate -o through a file": (f"'calibrate', {BOARD}, '-o', BLACK + '/c.yaml', L", "black.png"),
    "calibrate -o a folder": (f"'calibrate', {BOARD}, '-o', DIR, L", "folder"),
    "calibrate --report missing folder": (f"{CAL}, '--report', '/nonexistent/r.json', L", "/nonexistent"),
    # stereo-calibrate
    "stereo-calibrate unequal sides": (
        f"'stereo-calibrate', {BOARD}, '--left', L, L, '--right', R, '-o', OUT", "--right",
    ),
    "stereo-calibrate --alpha 2": (
        f"'stereo-calibrate', {BOARD}, '--left', L, '--right', R, '--alpha', '2', '-o', OUT", "--alpha",
    ),
    "stereo-calibrate --alpha nan": (
        f"'stereo-calibrate', {BOARD}, '--left', L, '--right', R, '--alpha', 'nan', '-o', OUT", "--alpha",
    ),
    "stereo-calibrate --recording missing": (
        f"'stereo-calibrate', {BOARD}, '--recording', os.path.join(TMP, 'norec'), '-o', OUT", "norec",
    ),
    "stereo-calibrate --max-skew -1": (
        f"'stereo-calibrate', {BOARD}, '--bag', 'x.bag', '--left-topic', 'a', '--right-topic', 'b', "
        "'--max-skew', '-1', '-o', OUT", "--max-skew",
    ),
    "stereo-calibrate nothing": (f"'stereo-calibrate', {BOARD}, '-o', OUT", "--left"),
    # disparity
    "disparity --num-disparities 1e20": (f"{DISP}, '--num-disparities', '1e20'", "--num-disparities"),
    "disparity --num-disparities 0": (f"{DISP}, '--num-disparities', '0'", "--num-disparities"),
    "disparity --num-disparities -16": (f"{DISP}, '--num-disparities', '-16'", "--num-disparities"),
    "disparity --num-disparities abc": (f"{DISP}, '--num-disparities', 'abc'", "--num-disparities"),
    "disparity --num-disparities 99999999999": (f"{DISP}, '--num-disparities', '99999999999'", "--num-disparities"),
    "disparity --min-disparity 1e9": (f"{DISP}, '--min-disparity', '1000000000'", "--min-disparity"),
    "disparity --paths 3": (f"{DISP}, '--paths', '3'", "--paths"),
    "disparity -o jpg": ("'disparity', L, R, '-o', OUT + '.jpg'", "-o"),
    "disparity --png missing folder": (f"{DISP}, '--png', '/nonexistent/d.png'", "/nonexistent"),
    "disparity sizes differ": ("'disparity', BLACK, SMALL, '-o', OUT + '.pfm'", "small.png"),
    "disparity missing right": ("'disparity', L, os.path.join(TMP, 'nor.png'), '-o', OUT + '.pfm'", "nor.png"),
    "disparity --calib missing": (f"{DISP}, '--calib', os.path.join(TMP, 'nocal.yaml')", "nocal.yaml"),
    "disparity --cloud without --calib": (f"{DISP}, '--cloud', OUT + '.ply'", "--calib"),
    "disparity calibration as image": ("'disparity', CAM, R, '-o', OUT + '.pfm'", "left_intrinsics.yml"),
    # rectify, undistort, convert, info
    "rectify --calib missing": ("'rectify', '--calib', os.path.join(TMP, 'nocal'), '-o', OUT, L, R", "nocal"),
    "rectify --alpha nan": ("'rectify', '--calib', CAM, '--alpha', 'nan', '-o', OUT, L, R", "--alpha"),
    "rectify --alpha 0.5 of 2": ("'rectify', '--calib', CAM, '--alpha', '2', '-o', OUT, L, R", "--alpha"),
    "rectify mono calibration": ("'rectify', '--calib', CAM, '-o', OUT, L, R", "left_intrinsics.yml"),
    "undistort --camera missing": ("'undistort', '--camera', os.path.join(TMP, 'no.yaml'), '-o', OUT, L", "no.yaml"),
    "undistort --index 99": ("'undistort', '--camera', CAM, '--index', '99', '-o', OUT, L", "99"),
    "undistort --index -1": ("'undistort', '--camera', CAM, '--index', '-1', '-o', OUT, L", "--index"),
    "undistort --alpha x": ("'undistort', '--camera', CAM, '--alpha', 'x', '-o', OUT, L", "--alpha"),
    "undistort empty camera file": ("'undistort', '--camera', EMPTY, '-o', OUT, L", "empty"),
    "convert missing input": ("'convert', '--format', 'ros', os.path.join(TMP, 'in.yml'), OUT + '.yaml'", "in.yml"),
    "convert --format xml": ("'convert', '--format', 'xml', CAM, OUT + '.yaml'", "--format"),
    "convert into missing folder": ("'convert', '--format', 'ros', CAM, '/nonexistent/o.yaml'", "/nonexistent"),
    "info folder": ("'info', DIR", "folder"),
    "info image": ("'info', L", "left01.jpg"),
    "info empty file": ("'info', EMPTY", "empty"),
    "info non-UTF-8 path": ("'info', NON_UTF8", "caf"),
    # depth-error
    "depth-error --focal 0": ("'depth-error', '--focal', '0', '--baseline', '0.075'", "--focal"),
    "depth-error --focal nan": ("'depth-error', '--focal', 'nan', '--baseline', '0.075'", "--focal"),
    "depth-error --baseline -1": ("'depth-error', '--focal', '580', '--baseline', '-1'", "--baseline"),
    "depth-error --range 5:1": (f"{ERR}, '--range', '5:1'", "--range"),
    "depth-error --range a:b": (f"{ERR}, '--range', 'a:b'", "--range"),
    "depth-error --sigma-d -1": (f"{ERR}, '--sigma-d', '-1'", "--sigma-d"),
    "depth-error --step -1": (f"{ERR}, '--step', '-1'", "--step"),
    "depth-error --rig mono": (f"{ERR}, '--rig', CAM", "--rig"),
    # devices
    "snapshot unknown scheme": ("'snapshot', 'nosuch://0', '-o', OUT", "nosuch"),
    "snapshot --timeout -1": ("'snapshot', 'openni2://Dummy', '--timeout', '-1', '-o', OUT", "--timeout"),
    "snapshot --timeout 1e400": ("'snapshot', 'openni2://Dummy', '--timeout', '1e400', '-o', OUT", "--timeout"),
    "record --frames 0": ("'record', 'openni2://Dummy', '--frames', '0', '-o', OUT", "--frames"),
    "record --frames 1e20": ("'record', 'openni2://Dummy', '--frames', '1e20', '-o', OUT", "--frames"),
    "record --seconds nan": ("'record', 'openni2://Dummy', '--seconds', 'nan', '-o', OUT", "--seconds"),
    "record --timeout -1": ("'record', 'openni2://Dummy', '--timeout', '-1', '-o', OUT", "--timeout"),
    "record missing playback": ("'record', 'playback://' + os.path.join(TMP, 'norec'), '-o', OUT", "norec"),
    "record --streams bogus": ("'record', 'openni2://Dummy', '--streams', 'bogus', '-o', OUT", "bogus"),
}  # fmt: skip


@lru_cache(maxsize=None)
def outcomes() -> dict[str, Outcome]:
    code = {k: f"line = run({args})\nassert {expect!r} in line, line" for k, (args, expect) in CASES.items()}
    return run_table(SETUP, code, time_limit=60)


@pytest.mark.parametrize("case", sorted(CASES))
def test_a_command_line_error_is_one_line(case: str) -> None:
    outcome = outcomes()[case]
    assert outcome.kind == "returned", f"{case}: {outcome}"
