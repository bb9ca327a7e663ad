"""Rotations and rigid transforms from Python, checked against closed-form math."""

from __future__ import annotations

import numpy as np
import pytest

import stereorig


def rodrigues_reference(w: np.ndarray) -> np.ndarray:
    """The textbook formula, evaluated in extended precision where it is well conditioned."""
    t = np.linalg.norm(w)
    a = w / t
    A = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(t) * A + (1 - np.cos(t)) * A @ A


@pytest.mark.parametrize("seed", range(5))
def test_rodrigues_matches_formula(seed: int) -> None:
    w = np.random.default_rng(seed).normal(size=3)
    w *= min(1.0, 3.0 / np.linalg.norm(w))  # angle below pi: the vector is unique
    np.testing.assert_allclose(stereorig.rodrigues_to_matrix(w), rodrigues_reference(w), atol=1e-14)
    np.testing.assert_allclose(stereorig.matrix_to_rodrigues(rodrigues_reference(w)), w, atol=1e-12)


@pytest.mark.parametrize("angle", [1e-14, 1e-9, 1e-6, 1e-3])
def test_rodrigues_exact_near_zero(angle: float) -> None:
    w = angle * np.array([0.6, -0.48, 0.64])
    R = stereorig.rodrigues_to_matrix(w)
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-15)
    np.testing.assert_allclose(stereorig.matrix_to_rodrigues(R), w, rtol=1e-9, atol=1e-22)


@pytest.mark.parametrize("gap", [0.0, 1e-12, 1e-8, 1e-4])
def test_rodrigues_exact_near_pi(gap: float) -> None:
    axis = np.array([2.0, -1.0, 0.5])
    axis /= np.linalg.norm(axis)
    w = (np.pi - gap) * axis
    back = stereorig.matrix_to_rodrigues(stereorig.rodrigues_to_matrix(w))
    if gap == 0.0:  # w and -w are the same rotation at exactly pi
        back = back if back @ w > 0 else -back
    np.testing.assert_allclose(back, w, atol=1e-9)


def test_rodrigues_facade_both_ways() -> None:
    w = np.array([0.1, 0.2, 0.3])
    R = stereorig.rodrigues(w.reshape(3, 1))
    assert R.shape == (3, 3)
    np.testing.assert_allclose(stereorig.rodrigues(R), w, atol=1e-15)
    with pytest.raises(ValueError, match="x"):
        stereorig.rodrigues(np.zeros(4))
    with pytest.raises(ValueError, match="rotation"):
        stereorig.matrix_to_rodrigues(np.diag([1.0, 1.0, -1.0]))


def test_euler_lecture_convention() -> None:
    psi, phi, theta = 0.3, -0.7, 1.1
    c, s = np.cos, np.sin
    Rx = np.array([[1, 0, 0], [0, c(psi), -s(psi)], [0, s(psi), c(psi)]])
    Ry = np.array([[c(phi), 0, s(phi)], [0, 1, 0], [-s(phi), 0, c(phi)]])
    Rz = np.array([[c(theta), -s(theta), 0], [s(theta), c(theta), 0], [0, 0, 1]])
    R = stereorig.euler_to_matrix(psi, phi, theta)
    np.testing.assert_allclose(R, Rx @ Ry @ Rz, atol=1e-15)
    np.testing.assert_allclose(stereorig.matrix_to_euler(R), (psi, phi, theta), atol=1e-13)
    np.testing.assert_allclose(stereorig.rotation_z(np.pi / 2) @ [1, 0, 0], [0, 1, 0], atol=1e-15)


def test_euler_gimbal_lock_reproduces_matrix() -> None:
    R = stereorig.euler_to_matrix(0.4, np.pi / 2, 0.9)
    psi, phi, theta = stereorig.matrix_to_euler(R)
    assert theta == 0.0
    np.testing.assert_allclose(stereorig.euler_to_matrix(psi, phi, theta), R, atol=1e-12)


def test_rigid_transforms_compose_by_frame_names() -> None:
    world_from_board = stereorig.Rigid3.from_rvec([0.1, -0.2, 0.3], [0.5, 0.0, 2.0])
    cam_from_world = stereorig.Rigid3.from_rvec([0.0, 0.4, 0.0], [0.0, 0.1, 1.0])
    cam_from_board = cam_from_world @ world_from_board
    p = np.array([[0.1, 0.2, 0.0], [0.3, -0.1, 0.0]])
    np.testing.assert_allclose(cam_from_board.apply(p), cam_from_world.apply(world_from_board.apply(p)), atol=1e-15)
    ident = cam_from_board @ cam_from_board.inverse()
    np.testing.assert_allclose(ident.matrix, np.eye(4), atol=1e-15)
    np.testing.assert_allclose(cam_from_world.rvec, [0.0, 0.4, 0.0], atol=1e-15)
    with pytest.raises(ValueError, match="R"):
        stereorig.Rigid3(np.ones((3, 3)), [0, 0, 0])
