"""stereorig: calibrated, rectified, metric depth from cameras, for robots.

numpy in, numpy out. Units: metres, radians, pixels (pixel centres at integer coordinates, as in OpenCV).
Poses are named by frames: ``b_from_a`` maps points of frame a into frame b (``cam_from_world``).
"""

from __future__ import annotations

# First, before any name is taken from _core: wraps its functions for one-line argument errors.
from stereorig import _arguments  # noqa: F401
from stereorig._core import (
    CalibrationError,
    CameraModel,
    DeviceError,
    DeviceTimeout,
    Error,
    FormatError,
    InvalidArgumentError,
    Rigid3,
    StereoBlockMatcher,
    StereoSGM,
    Undistorter,
    euler_to_matrix,
    matrix_to_euler,
    matrix_to_rodrigues,
    pixel_ray,
    reproject_image_to_3d,
    rodrigues_to_matrix,
    rotation_x,
    rotation_y,
    rotation_z,
    stereo_simd_targets,
)
from stereorig._core import __version__
from stereorig.files import (
    Calibration,
    StereoRectification,
    detect_calibration_format,
    load_calibration,
    load_camera,
    save_calibration,
    save_camera,
    write_file_atomically,
)
from stereorig.calibration import CameraCalibration, calibrate, calibrate_camera
from stereorig.images import imread, imwrite
from stereorig.geometry import (
    depth_resolution,
    epilines,
    essential_from_fundamental,
    find_fundamental,
    recover_pose,
    triangulate,
)
from stereorig.rectification import Rectification, stereo_rectify, stereo_rectify_uncalibrated
from stereorig.stereo_calibration import StereoCalibration, calibrate_stereo, stereo_calibrate
from stereorig.pointcloud import write_ply
from stereorig.depth import (
    DepthColorRegistration,
    DepthErrorModel,
    DepthRayTable,
    PointCloud,
    depth_quantization_step,
    depth_to_points,
    depth_uncertainty,
    organized_normals,
    rig_error_model,
    write_pcd,
)
from stereorig.depth_calibration import (
    DepthCameraCalibration,
    DepthCorrection,
    apply_depth_correction,
    calibrate_depth_camera,
    calibrate_ir,
    fit_depth_correction,
    fit_depth_correction_from_planes,
    ir_to_8bit,
    load_depth_calibration,
    save_depth_calibration,
)
from stereorig.structured_light import (
    SpeckleDecoder,
    SpeckleProjector,
    decode_speckle,
    depth_to_kinect_raw,
    kinect_raw_to_depth,
    reference_image,
    simulate_ir,
)
from stereorig import structured_light
from stereorig.targets import Charuco, Chessboard, Detection, Target, detect, detect_chessboard, detect_many
from stereorig.rotations import rodrigues
from stereorig import virtual_camera
from stereorig import color, colour, recordings
from stereorig.devices import (
    Device,
    DeviceInfo,
    DirectoryRecorder,
    Frame,
    FrameSet,
    VideoMode,
    colorize_depth,
    device_backends,
    list_devices,
    open,
)

__all__ = [
    "__version__",
    "CameraModel",
    "Rigid3",
    "Undistorter",
    "Calibration",
    "StereoRectification",
    "Error",
    "InvalidArgumentError",
    "FormatError",
    "CalibrationError",
    "DeviceError",
    "DeviceTimeout",
    "load_camera",
    "save_camera",
    "write_file_atomically",
    "load_calibration",
    "save_calibration",
    "detect_calibration_format",
    "CameraCalibration",
    "calibrate_camera",
    "calibrate",
    "StereoCalibration",
    "Rectification",
    "stereo_rectify",
    "stereo_rectify_uncalibrated",
    "find_fundamental",
    "epilines",
    "triangulate",
    "essential_from_fundamental",
    "recover_pose",
    "depth_resolution",
    "stereo_calibrate",
    "calibrate_stereo",
    "Target",
    "Chessboard",
    "Charuco",
    "Detection",
    "detect",
    "detect_many",
    "detect_chessboard",
    "imread",
    "imwrite",
    "rodrigues",
    "rodrigues_to_matrix",
    "matrix_to_rodrigues",
    "rotation_x",
    "rotation_y",
    "rotation_z",
    "euler_to_matrix",
    "matrix_to_euler",
    "pixel_ray",
    "StereoSGM",
    "StereoBlockMatcher",
    "stereo_simd_targets",
    "reproject_image_to_3d",
    "write_ply",
    "write_pcd",
    "PointCloud",
    "DepthRayTable",
    "depth_to_points",
    "organized_normals",
    "DepthColorRegistration",
    "DepthErrorModel",
    "depth_uncertainty",
    "depth_quantization_step",
    "rig_error_model",
    "DepthCameraCalibration",
    "DepthCorrection",
    "apply_depth_correction",
    "calibrate_depth_camera",
    "calibrate_ir",
    "fit_depth_correction",
    "fit_depth_correction_from_planes",
    "ir_to_8bit",
    "load_depth_calibration",
    "save_depth_calibration",
    "Device",
    "DeviceInfo",
    "DirectoryRecorder",
    "Frame",
    "FrameSet",
    "VideoMode",
    "colorize_depth",
    "device_backends",
    "list_devices",
    "open",
    "virtual_camera",
    "color",
    "colour",
    "recordings",
    "structured_light",
    "SpeckleDecoder",
    "SpeckleProjector",
    "decode_speckle",
    "depth_to_kinect_raw",
    "kinect_raw_to_depth",
    "reference_image",
    "simulate_ir",
    "get_cmake_dir",
    "get_include_dir",
]


def get_cmake_dir() -> str:
    """Folder holding ``stereorigConfig.cmake``: pass it as ``-Dstereorig_DIR=...`` to a C++ app's CMake."""
    import os

    return os.path.join(os.path.dirname(__file__), "lib", "cmake", "stereorig")


def get_include_dir() -> str:
    """Folder of the C++ headers (``#include <stereorig/...>``)."""
    import os

    return os.path.join(os.path.dirname(__file__), "include")
