"""A small, fully typed use of stereorig (mypy --strict checks it against the shipped stubs)."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

import stereorig


def lecture_camera() -> stereorig.CameraModel:
    K = np.array([[525.0, 0.0, 320.0], [0.0, 525.0, 240.0], [0.0, 0.0, 1.0]])
    return stereorig.CameraModel(K, size=(640, 480), model="pinhole")


def round_trip(camera: stereorig.CameraModel, pixels: npt.NDArray[np.float64]) -> float:
    rays = camera.unproject(pixels)
    back = camera.project(rays)
    return float(np.abs(back - pixels).max())


def main() -> None:
    cam = lecture_camera()
    moved = stereorig.Rigid3(np.eye(3), np.array([0.0, -0.1, 1.0]))
    pixel = cam.project(moved.apply(np.array([1.2, 4.5, 0.6])))
    print("pixel", pixel)
    print("round trip error", round_trip(cam, np.array([[10.0, 20.0], [600.0, 400.0]])))
    new_K, roi = cam.optimal_new_K(0.0)
    print("new K", new_K[0, 0], "roi", roi)


if __name__ == "__main__":
    main()
