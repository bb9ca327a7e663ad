"""
stereorig C++ core
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import typing
__all__: list[str] = ['BackendInfo', 'Calibration', 'CalibrationError', 'CameraCalibrationResult', 'CameraModel', 'ControlInfo', 'DepthCameraCalibration', 'DepthColorRegistration', 'DepthCorrection', 'DepthCorrectionFit', 'DepthErrorModel', 'DepthRayTable', 'Detection', 'Device', 'DeviceError', 'DeviceInfo', 'DeviceStats', 'DeviceTimeout', 'DirectoryRecorder', 'Error', 'FormatError', 'Frame', 'FrameSet', 'InvalidArgumentError', 'KINECT_RAW_C0', 'KINECT_RAW_C1', 'Rigid3', 'Scene', 'SpeckleDecoder', 'SpeckleProjector', 'StereoBlockMatcher', 'StereoCalibrationResult', 'StereoRectification', 'StereoRectifier', 'StereoRectifyResult', 'StereoSGM', 'StreamInfo', 'Target', 'TargetKind', 'Undistorter', 'VideoMode', 'apply_depth_correction', 'calibrate_camera', 'check_calibrate_options', 'check_writable_path', 'decompose_essential', 'depth_quantization_step', 'depth_resolution', 'depth_to_kinect_raw_image', 'depth_to_kinect_raw_scalar', 'depth_to_points', 'depth_uncertainty', 'detect', 'detect_calibration_format', 'detect_many', 'device_backends', 'epilines', 'essential_from_fundamental', 'euler_to_matrix', 'find_fundamental', 'fit_depth_correction', 'fit_depth_correction_from_planes', 'fundamental_seven_point', 'imread', 'imwrite', 'ir_to_8bit', 'kinect_raw_to_depth_image', 'kinect_raw_to_depth_scalar', 'load_calibration', 'load_camera', 'load_depth_calibration', 'matrix_to_euler', 'matrix_to_rodrigues', 'organized_normals', 'parameter_names', 'pixel_ray', 'projection_uncertainty', 'read_recording_index', 'recover_pose', 'refine_in_board_plane', 'reproject_image_to_3d', 'rodrigues_to_matrix', 'ros_rectified_cameras', 'rotation_x', 'rotation_y', 'rotation_z', 'sampson_distances', 'save_calibration', 'save_camera', 'save_depth_calibration', 'simulate_speckle', 'speckle_reference', 'stereo_calibrate', 'stereo_calibrate_depth_color', 'stereo_rectify', 'stereo_rectify_uncalibrated', 'stereo_simd_targets', 'triangulate', 'write_file_atomically', 'write_pcd', 'write_ply']
class Error(Exception):
    ...
class InvalidArgumentError(ValueError, Error):
    ...
class FormatError(InvalidArgumentError):
    ...
class CalibrationError(InvalidArgumentError):
    ...
class DeviceError(OSError, Error):
    ...
class DeviceTimeout(DeviceError, TimeoutError):
    ...
class CameraModel:
    """
    A calibrated camera: model, image size and parameters.
    
    Models: ``pinhole`` (no distortion), ``plumb_bob`` (k1 k2 p1 p2 k3, OpenCV/ROS order),
    ``rational_polynomial`` (k1 k2 p1 p2 k3 k4 k5 k6) and ``equidistant`` (fisheye k1..k4, as
    ``cv::fisheye``; alias ``fisheye``). Pixel centres are at integer coordinates (OpenCV's convention).
    ``R`` and ``P`` are ROS camera_info's rectification and projection matrices (identity and [K|0] unless set).
    """
    __hash__: typing.ClassVar[None]  # type: ignore[assignment]
    name: str
    def __eq__(self, other: typing.Any) -> typing.Any:
        ...
    def __getstate__(self) -> tuple[str, int, int, list[float], numpy.typing.NDArray[numpy.float64], typing.Any, str]:
        ...
    def __init__(self, K: typing.Any, dist: typing.Any = (), *, size: typing.Any, model: str = 'plumb_bob', R: typing.Any = None, P: typing.Any = None, name: str = '') -> None:
        """
        K: 3x3 camera matrix (zero skew). dist: distortion coefficients in OpenCV order (plumb_bob takes 0, 4 or 5). size: (width, height) in pixels.
        """
    def __ne__(self, other: typing.Any) -> typing.Any:
        ...
    def __reduce__(self) -> tuple[typing.Any, tuple[type, typing.Any]]:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: tuple[typing.Any, ...]) -> None:
        ...
    def optimal_new_K(self, alpha: typing.SupportsFloat | typing.SupportsIndex, new_size: typing.Any = None) -> tuple[numpy.typing.NDArray[numpy.float64], tuple[int, int, int, int]]:
        """
        (new_K, (x, y, w, h) valid ROI) like cv2.getOptimalNewCameraMatrix: alpha = 0 keeps only valid pixels, 1 keeps all source pixels.
        """
    def project(self, points: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        Pixels (N, 2) of camera-frame points (N, 3). Points with z <= 0 or a NaN or infinite coordinate give NaN. Input is copied to float64 when it is not C-contiguous float64 already.
        """
    def project_jacobians(self, points: typing.Any) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]:
        """
        (pixels (N, 2), d_pixels/d_point (N, 2, 3), d_pixels/d_params (N, 2, len(params))) by automatic differentiation of the model. NaN for points with z <= 0.
        """
    def undistort(self, image: typing.Any, new_K: typing.Any = None) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        """
        Undistorted image (bilinear, black outside), same dtype and channels. image: (H, W) or (H, W, C) uint8/uint16/float32, read without copying when rows are contiguous.
        """
    def undistort_points(self, pixels: typing.Any, R: typing.Any = None, P: typing.Any = None) -> numpy.typing.NDArray[numpy.float64]:
        """
        Like cv2.undistortPoints: pixels (N, 2) to normalized coordinates, or with R (3x3) and P (3x3 or 3x4, left 3x3 used) to rectified pixels. NaN where the distortion does not invert.
        """
    def undistort_rectify_map(self, R: typing.Any = None, new_K: typing.Any = None, size: typing.Any = None) -> tuple[numpy.ndarray[typing.Any, numpy.dtype[typing.Any]], numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]]:
        """
        (map_x, map_y) float32 maps like cv2.initUndistortRectifyMap(K, dist, R, new_K, size, CV_32FC1). new_K may be a 3x4 P (left 3x3 used). Defaults: R = I, new_K = K, size = the camera's.
        """
    def unproject(self, pixels: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        Rays (N, 3) with z = 1 of pixels (N, 2): the distortion is inverted by Newton's method with a convergence test. Pixels where it does not converge (or converges past a fold of the distortion) give NaN rows rather than a wrong ray.
        """
    @property
    def K(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        3x3 camera matrix (a copy).
        """
    @property
    def P(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        ROS 3x4 projection matrix ([K | 0] unless set).
        """
    @property
    def R(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        ROS rectification matrix (identity unless set).
        """
    @property
    def dist(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Distortion coefficients in OpenCV/ROS order (a copy).
        """
    @property
    def height(self) -> int:
        ...
    @property
    def model(self) -> str:
        ...
    @property
    def params(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        fx fy cx cy followed by the distortion coefficients (the order of project_jacobians).
        """
    @property
    def size(self) -> tuple[int, int]:
        """
        (width, height) in pixels.
        """
    @property
    def width(self) -> int:
        ...
class Undistorter:
    """
    Undistortion (and rectification) maps built once and applied to every frame: keep one per camera in a
    pipeline instead of calling ``CameraModel.undistort`` per frame (which rebuilds the maps each time).
    
    ``Undistorter(camera, new_K=None, R=None, size=None)``: new_K defaults to K (a 3x4 P's left 3x3 fits), R to
    identity, size to the camera's. Calling it on an image returns the undistorted image (bilinear, black
    outside), same dtype and channels, with the GIL released.
    """
    def __call__(self, image: typing.Any) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        ...
    def __init__(self, camera: CameraModel, new_K: typing.Any = None, R: typing.Any = None, size: typing.Any = None) -> None:
        ...
    @property
    def camera(self) -> CameraModel:
        ...
    @property
    def map_x(self) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        """
        float32 x map, as cv2.initUndistortRectifyMap's (shares memory, read-only use).
        """
    @property
    def map_y(self) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        ...
    @property
    def new_K(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def size(self) -> tuple[int, int]:
        ...
class Rigid3:
    """
    Rigid transform b_from_a: p_b = R p_a + t. Name variables by the frames (``cam_from_world``) and compose
    as the names read: ``c_from_a = c_from_b @ b_from_a``.
    """
    @staticmethod
    def from_rvec(rvec: typing.Any, t: typing.Any) -> Rigid3:
        """
        From OpenCV's (rvec, tvec).
        """
    def __init__(self, R: typing.Any = None, t: typing.Any = None) -> None:
        ...
    def __matmul__(self, arg0: Rigid3) -> Rigid3:
        ...
    def __repr__(self) -> str:
        ...
    def apply(self, points: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        Points (N, 3) of frame a mapped to frame b.
        """
    def inverse(self) -> Rigid3:
        """
        a_from_b of this b_from_a.
        """
    @property
    def R(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def matrix(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        4x4 homogeneous matrix.
        """
    @property
    def rvec(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def t(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
class StereoRectification:
    """
    R1 R2 P1 P2 Q of a rectified stereo pair.
    """
    def __init__(self) -> None:
        ...
    @property
    def P1(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 4]"]:
        ...
    @P1.setter
    def P1(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 4]"]) -> None:
        ...
    @property
    def P2(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 4]"]:
        ...
    @P2.setter
    def P2(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 4]"]) -> None:
        ...
    @property
    def Q(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        ...
    @Q.setter
    def Q(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 4]"]) -> None:
        ...
    @property
    def R1(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
        ...
    @R1.setter
    def R1(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"]) -> None:
        ...
    @property
    def R2(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
        ...
    @R2.setter
    def R2(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"]) -> None:
        ...
class Calibration:
    """
    Everything a calibration file holds: cameras, the chain of poses between consecutive cameras
    (cam_from_prev[k] maps camera k to camera k+1: for a stereo pair, right_from_left = OpenCV's R, T),
    and an optional stereo rectification.
    """
    rectification: StereoRectification | None
    def __init__(self) -> None:
        ...
    @property
    def cam_from_prev(self) -> list[Rigid3]:
        ...
    @cam_from_prev.setter
    def cam_from_prev(self, arg0: collections.abc.Sequence[Rigid3]) -> None:
        ...
    @property
    def cameras(self) -> list[CameraModel]:
        ...
    @cameras.setter
    def cameras(self, arg0: collections.abc.Sequence[CameraModel]) -> None:
        ...
    @property
    def format(self) -> str:
        ...
class TargetKind:
    """
    Members:
    
      chessboard
    
      charuco
    """
    __members__: typing.ClassVar[dict[str, TargetKind]]
    charuco: typing.ClassVar[TargetKind]
    chessboard: typing.ClassVar[TargetKind]
    @typing.overload
    def __eq__(self, other: TargetKind) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: TargetKind) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __reduce__(self) -> tuple[typing.Any, tuple[type, typing.Any]]:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class Target:
    """
    Board geometry; build it with stereorig.Chessboard / stereorig.Charuco.
    """
    @staticmethod
    def charuco(squares_x: typing.SupportsInt | typing.SupportsIndex, squares_y: typing.SupportsInt | typing.SupportsIndex, square: typing.SupportsFloat | typing.SupportsIndex, marker: typing.SupportsFloat | typing.SupportsIndex, dictionary: str = 'DICT_4X4_50') -> Target:
        ...
    @staticmethod
    def chessboard(cols: typing.SupportsInt | typing.SupportsIndex, rows: typing.SupportsInt | typing.SupportsIndex, square: typing.SupportsFloat | typing.SupportsIndex) -> Target:
        ...
    def __repr__(self) -> str:
        ...
    def object_points_of(self, ids: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex]) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def cols(self) -> int:
        ...
    @property
    def dictionary(self) -> str:
        ...
    @property
    def grid_size(self) -> tuple[int, int]:
        ...
    @property
    def kind(self) -> TargetKind:
        ...
    @property
    def marker(self) -> float:
        ...
    @property
    def object_points(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def rows(self) -> int:
        ...
    @property
    def square(self) -> float:
        ...
    @property
    def squares_x(self) -> int:
        ...
    @property
    def squares_y(self) -> int:
        ...
class Detection:
    """
    Corners of one image: .points (N, 2) px, .ids into the target's object points.
    """
    def __repr__(self) -> str:
        ...
    @property
    def found(self) -> bool:
        ...
    @property
    def grid_residual(self) -> float:
        ...
    @property
    def ids(self) -> numpy.typing.NDArray[numpy.int32]:
        ...
    @property
    def message(self) -> str:
        ...
    @property
    def method(self) -> str:
        ...
    @property
    def points(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def sigma(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
class CameraCalibrationResult:
    """
    Raw result of stereorig._core.calibrate_camera; use stereorig.CameraCalibration.
    """
    @property
    def cam_from_board(self) -> list[Rigid3]:
        ...
    @property
    def camera(self) -> CameraModel:
        ...
    @property
    def covariance(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def free(self) -> list[bool]:
        ...
    @property
    def inliers(self) -> list[numpy.typing.NDArray[numpy.bool]]:
        ...
    @property
    def iterations(self) -> int:
        ...
    @property
    def param_names(self) -> list[str]:
        ...
    @property
    def per_view_rms(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def pose_std(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def principal_point_assumed(self) -> bool:
        ...
    @property
    def rejected(self) -> list[tuple[int, int, float]]:
        ...
    @property
    def residuals(self) -> list[numpy.typing.NDArray[numpy.float64]]:
        ...
    @property
    def rms(self) -> float:
        ...
    @property
    def rvecs(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def sigma(self) -> float:
        ...
    @property
    def std(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def tvecs(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
class StereoCalibrationResult:
    """
    Raw result of stereorig._core.stereo_calibrate; see stereorig.stereo_calibrate.
    """
    @property
    def E(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def F(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def R(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def T(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def baseline_std(self) -> float:
        ...
    @property
    def covariance(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def dropped(self) -> list[tuple[int, str]]:
        ...
    @property
    def iterations(self) -> int:
        ...
    @property
    def left(self) -> CameraModel:
        ...
    @property
    def left_from_board(self) -> list[Rigid3]:
        ...
    @property
    def pairs(self) -> list[int]:
        ...
    @property
    def param_names(self) -> list[str]:
        ...
    @property
    def per_pair_epipolar_rms(self) -> list[float]:
        ...
    @property
    def per_pair_rms(self) -> list[float]:
        ...
    @property
    def right(self) -> CameraModel:
        ...
    @property
    def right_from_left(self) -> Rigid3:
        ...
    @property
    def rms(self) -> float:
        ...
    @property
    def rms_left(self) -> float:
        ...
    @property
    def rms_right(self) -> float:
        ...
    @property
    def rotation_std(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def sigma(self) -> float:
        ...
    @property
    def std(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def translation_std(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
class StereoSGM:
    """
    Semi-global matcher for rectified pairs: census cost (census=(width, height), 9x7 or 5x5 typical; an optional
    intensity term intensity_weight/16 * min(|IL - IR|, intensity_truncation)), aggregation over paths=4, 5 or 8
    with penalties p1 and p2 (p2 / (1 + |dI| / p2_gradient) along intensity edges; p2_gradient=0: constant),
    winner-take-all, uniqueness ratio, left-right check (lr_check px; < 0 off), sub-pixel refinement, speckle
    filter (regions under speckle_size px within speckle_range px) and, with fill=True, hole filling from the
    background side. Disparities d in [min_disparity, min_disparity + num_disparities): left x matches right x - d.
    Results are identical for every num_threads (0 = all cores) and simd level (stereo_simd_targets()).
    """
    def __init__(self, min_disparity: typing.SupportsInt | typing.SupportsIndex = 0, num_disparities: typing.SupportsInt | typing.SupportsIndex = 64, paths: typing.SupportsInt | typing.SupportsIndex = 8, census: typing.Any = (9, 7), p1: typing.SupportsInt | typing.SupportsIndex = 7, p2: typing.SupportsInt | typing.SupportsIndex = 100, p2_gradient: typing.SupportsInt | typing.SupportsIndex = 10, intensity_weight: typing.SupportsInt | typing.SupportsIndex = 0, intensity_truncation: typing.SupportsInt | typing.SupportsIndex = 16, uniqueness: typing.SupportsFloat | typing.SupportsIndex = 0.05, lr_check: typing.SupportsFloat | typing.SupportsIndex = 1.0, subpixel: bool = True, speckle_size: typing.SupportsInt | typing.SupportsIndex = 100, speckle_range: typing.SupportsFloat | typing.SupportsIndex = 1.0, fill: bool = True, num_threads: typing.SupportsInt | typing.SupportsIndex = 0, simd: str = 'auto') -> None:
        ...
    def __repr__(self) -> str:
        ...
    def compute(self, left: typing.Any, right: typing.Any, return_confidence: bool = False) -> typing.Any:
        """
        Disparity of a rectified pair: float32 (H, W), NaN where there is no value (with fill=True only where no pixel of the row or image has one). left/right: grey (H, W) or RGB (H, W, 3) uint8/uint16 of equal shape and dtype, read without copying when rows are contiguous. With return_confidence=True returns (disparity, confidence), confidence in [0, 1] (1 - best / second best cost; 0 where invalid or filled). The GIL is released while matching.
        """
    @property
    def census(self) -> tuple[int, int]:
        ...
    @property
    def fill(self) -> bool:
        ...
    @property
    def intensity_truncation(self) -> int:
        ...
    @property
    def intensity_weight(self) -> int:
        ...
    @property
    def lr_check(self) -> float:
        ...
    @property
    def min_disparity(self) -> int:
        ...
    @property
    def num_disparities(self) -> int:
        ...
    @property
    def num_threads(self) -> int:
        ...
    @property
    def p1(self) -> int:
        ...
    @property
    def p2(self) -> int:
        ...
    @property
    def p2_gradient(self) -> int:
        ...
    @property
    def paths(self) -> int:
        ...
    @property
    def simd(self) -> str:
        ...
    @property
    def speckle_range(self) -> float:
        ...
    @property
    def speckle_size(self) -> int:
        ...
    @property
    def subpixel(self) -> bool:
        ...
    @property
    def uniqueness(self) -> float:
        ...
class StereoBlockMatcher:
    """
    Block matcher for rectified pairs: sum of absolute differences over block_size x block_size (odd, 3..15),
    then the same winner-take-all and post-processing as StereoSGM (uniqueness, lr_check, sub-pixel, speckles,
    fill). A baseline and a matcher for very small CPUs.
    """
    def __init__(self, min_disparity: typing.SupportsInt | typing.SupportsIndex = 0, num_disparities: typing.SupportsInt | typing.SupportsIndex = 64, block_size: typing.SupportsInt | typing.SupportsIndex = 9, uniqueness: typing.SupportsFloat | typing.SupportsIndex = 0.05, lr_check: typing.SupportsFloat | typing.SupportsIndex = 1.0, subpixel: bool = True, speckle_size: typing.SupportsInt | typing.SupportsIndex = 100, speckle_range: typing.SupportsFloat | typing.SupportsIndex = 1.0, fill: bool = True, num_threads: typing.SupportsInt | typing.SupportsIndex = 0, simd: str = 'auto') -> None:
        ...
    def __repr__(self) -> str:
        ...
    def compute(self, left: typing.Any, right: typing.Any, return_confidence: bool = False) -> typing.Any:
        """
        Disparity of a rectified pair: float32 (H, W), NaN where there is no value (with fill=True only where no pixel of the row or image has one). left/right: grey (H, W) or RGB (H, W, 3) uint8/uint16 of equal shape and dtype, read without copying when rows are contiguous. With return_confidence=True returns (disparity, confidence), confidence in [0, 1] (1 - best / second best cost; 0 where invalid or filled). The GIL is released while matching.
        """
    @property
    def block_size(self) -> int:
        ...
    @property
    def fill(self) -> bool:
        ...
    @property
    def lr_check(self) -> float:
        ...
    @property
    def min_disparity(self) -> int:
        ...
    @property
    def num_disparities(self) -> int:
        ...
    @property
    def num_threads(self) -> int:
        ...
    @property
    def simd(self) -> str:
        ...
    @property
    def speckle_range(self) -> float:
        ...
    @property
    def speckle_size(self) -> int:
        ...
    @property
    def subpixel(self) -> bool:
        ...
    @property
    def uniqueness(self) -> float:
        ...
class StereoRectifyResult:
    """
    R1 R2 P1 P2 Q and valid ROIs of a rectified pair.
    """
    @property
    def P1(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def P2(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def Q(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def R1(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def R2(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def baseline(self) -> float:
        ...
    @property
    def rectification(self) -> StereoRectification:
        ...
    @property
    def roi1(self) -> tuple[int, int, int, int]:
        ...
    @property
    def roi2(self) -> tuple[int, int, int, int]:
        ...
    @property
    def size(self) -> tuple[int, int]:
        ...
    @property
    def vertical(self) -> bool:
        ...
class StereoRectifier:
    """
    Rectification maps of both cameras, built once; call it on pairs.
    """
    def __call__(self, left: typing.Any, right: typing.Any) -> tuple[numpy.ndarray[typing.Any, numpy.dtype[typing.Any]], numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]]:
        ...
    def __init__(self, left: CameraModel, right: CameraModel, rectification: StereoRectifyResult) -> None:
        ...
    @property
    def rectification(self) -> StereoRectifyResult:
        ...
class VideoMode:
    """
    A stream mode: size, frame rate and pixel format.
    """
    def __eq__(self, other: typing.Any) -> typing.Any:
        ...
    def __hash__(self) -> int:
        ...
    def __init__(self, width: typing.SupportsInt | typing.SupportsIndex, height: typing.SupportsInt | typing.SupportsIndex, fps: typing.SupportsFloat | typing.SupportsIndex, format: str) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def format(self) -> str:
        ...
    @property
    def fps(self) -> float:
        ...
    @property
    def height(self) -> int:
        ...
    @property
    def size(self) -> tuple[int, int]:
        ...
    @property
    def width(self) -> int:
        ...
class StreamInfo:
    """
    One stream of a device and the modes it offers.
    """
    def __repr__(self) -> str:
        ...
    @property
    def default_mode(self) -> VideoMode:
        ...
    @property
    def modes(self) -> list[VideoMode]:
        ...
    @property
    def type(self) -> str:
        ...
class DeviceInfo:
    """
    A device as list_devices() finds it.
    """
    def __repr__(self) -> str:
        ...
    @property
    def backend(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def serial(self) -> str:
        ...
    @property
    def streams(self) -> dict[str, StreamInfo]:
        """
        {'depth': StreamInfo, 'color': ..., 'ir': ...} for the streams the device has.
        """
    @property
    def uri(self) -> str:
        ...
    @property
    def vendor(self) -> str:
        ...
    @property
    def warnings(self) -> list[str]:
        """
        What opening found and worked around (a recording cut short, ...); stereorig.open warns.
        """
class Frame:
    """
    One image of one stream, with the device's and the host's timestamps.
    """
    def __repr__(self) -> str:
        ...
    @property
    def data(self) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        """
        The pixels as a read-only numpy array over the driver's buffer (no copy; the array keeps the buffer alive). depth: uint16 (H, W) in mm (format depth_1mm) or 100 um; color: uint8 (H, W, 3) RGB; ir: uint16 or uint8 (H, W). Use .copy() to modify.
        """
    @property
    def depth_scale(self) -> typing.Any:
        """
        Metres per depth unit (0.001 or 0.0001); None for non-metric frames.
        """
    @property
    def format(self) -> str:
        ...
    @property
    def height(self) -> int:
        ...
    @property
    def host_time(self) -> float:
        """
        Host monotonic clock (time.monotonic()) in seconds when the frame arrived.
        """
    @property
    def index(self) -> int:
        """
        The driver's frame number.
        """
    @property
    def sensor(self) -> int:
        """
        Which camera of a multi-camera device (stereo rig: 0 left, 1 right).
        """
    @property
    def stream(self) -> str:
        ...
    @property
    def timestamp(self) -> float:
        """
        Device clock in seconds.
        """
    @property
    def width(self) -> int:
        ...
class FrameSet:
    """
    The frames of one instant, one per started stream.
    """
    def __contains__(self, arg0: str) -> bool:
        ...
    def __getitem__(self, arg0: str) -> Frame:
        ...
    def __iter__(self) -> collections.abc.Iterator[Frame]:
        ...
    def __len__(self) -> int:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def color(self) -> typing.Any:
        ...
    @property
    def depth(self) -> typing.Any:
        ...
    @property
    def frames(self) -> list[Frame]:
        ...
    @property
    def index(self) -> int:
        """
        Counts frame sets since start(); a gap means sets were dropped.
        """
    @property
    def ir(self) -> typing.Any:
        ...
    @property
    def left(self) -> typing.Any:
        """
        Stereo rig: the left camera's image (colour, else IR); None for other devices' sets without one.
        """
    @property
    def right(self) -> typing.Any:
        """
        Stereo rig: the right camera's image (colour, else IR); None unless the set comes from a rig.
        """
    @property
    def skew(self) -> float:
        """
        Stereo rig: right minus left timestamp of the pair, seconds.
        """
class ControlInfo:
    """
    A device setting with its range.
    """
    def __repr__(self) -> str:
        ...
    @property
    def default(self) -> float:
        ...
    @property
    def description(self) -> str:
        ...
    @property
    def maximum(self) -> float:
        ...
    @property
    def minimum(self) -> float:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def read_only(self) -> bool:
        ...
    @property
    def step(self) -> float:
        ...
class DeviceStats:
    """
    Frame-set counters since start().
    """
    def __repr__(self) -> str:
        ...
    @property
    def dropped(self) -> int:
        """
        Sets lost because the read queue was full.
        """
    @property
    def frame_sets(self) -> int:
        ...
    @property
    def skipped(self) -> int:
        """
        Sets discarded on purpose by latest mode.
        """
    @property
    def unpaired(self) -> int:
        """
        Frames replaced by a newer frame of their stream before the other streams caught up.
        """
class BackendInfo:
    """
    A device backend and whether this build has it.
    """
    def __repr__(self) -> str:
        ...
    @property
    def available(self) -> bool:
        ...
    @property
    def detail(self) -> str:
        ...
    @property
    def scheme(self) -> str:
        ...
class Device:
    """
    An open camera. Use as a context manager; iterate for frame sets.
    """
    def __enter__(self) -> typing.Any:
        ...
    def __exit__(self, exc_type: typing.Any, exc: typing.Any, traceback: typing.Any) -> None:
        ...
    def __iter__(self) -> typing.Any:
        ...
    def __next__(self) -> FrameSet:
        ...
    def __repr__(self) -> str:
        ...
    def close(self) -> None:
        ...
    def controls(self) -> list[ControlInfo]:
        ...
    def get_control(self, name: str) -> float:
        ...
    def intrinsics(self, stream: str) -> CameraModel:
        """
        The stream's CameraModel in its active (or default) mode: the device's calibration if it has one, else a pinhole from the sensor's fields of view.
        """
    def read(self, timeout: typing.Any = 1.0) -> typing.Any:
        """
        The next frame set (waits without the GIL). Raises DeviceError after `timeout` seconds or if the device failed; returns None at the end of a recording that does not loop.
        """
    def set_control(self, name: str, value: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    def start(self, streams: typing.Any = None, *, modes: typing.Any = None, registration: bool = False, sync: bool = False, mirror: bool = False, latest: bool = False, queue_size: typing.Any = 16) -> None:
        """
        Starts streaming. streams: names (default: every stream of the device); modes: {name: VideoMode | (width, height[, fps[, format]]) | dict}; registration: depth warped to colour; sync: hardware frame sync; mirror: flip left-right; latest: read() returns the newest set and discards older ones; queue_size: sets kept in queue mode before the oldest is dropped (counted in stats).
        """
    def start_recording(self, path: str) -> None:
        """
        Native recording of the started streams (OpenNI2: an .oni file).
        """
    def stop(self) -> None:
        ...
    def stop_recording(self) -> None:
        ...
    @property
    def active_modes(self) -> dict[str, VideoMode]:
        ...
    @property
    def info(self) -> DeviceInfo:
        ...
    @property
    def is_streaming(self) -> bool:
        ...
    @property
    def stats(self) -> DeviceStats:
        ...
    @property
    def streams(self) -> dict[str, StreamInfo]:
        """
        {'depth': StreamInfo, ...}: each stream with its modes.
        """
    @property
    def uri(self) -> str:
        ...
class DirectoryRecorder:
    """
    Writes frame sets as 16-bit / RGB PNGs plus frames.csv (the portable format).
    """
    def __enter__(self) -> typing.Any:
        ...
    def __exit__(self, exc_type: typing.Any, exc: typing.Any, traceback: typing.Any) -> None:
        ...
    def __init__(self, directory: str, overwrite: bool = False, max_pending: typing.SupportsInt | typing.SupportsIndex = 64) -> None:
        ...
    def close(self) -> None:
        ...
    def set_intrinsics(self, stream: str, camera: CameraModel) -> None:
        ...
    def write(self, frames: FrameSet) -> None:
        """
        Queues a frame set; PNG encoding runs on a background thread (no pixel copy).
        """
    @property
    def directory(self) -> str:
        ...
    @property
    def sets_written(self) -> int:
        ...
class DepthRayTable:
    """
    The ray (x, y, 1) of every pixel centre of a camera, unprojected once through its model (distortion exact):
    depth frames then become points with one multiply per coordinate. Pixels where the model does not invert
    have NaN rays (and so NaN points).
    """
    def __init__(self, camera: CameraModel) -> None:
        ...
    @property
    def camera(self) -> CameraModel:
        ...
    @property
    def num_invalid(self) -> int:
        ...
    @property
    def rays(self) -> numpy.typing.NDArray[numpy.float32]:
        """
        (H, W, 2) float32 (x, y) of each pixel's ray with z = 1 (a copy).
        """
    @property
    def size(self) -> tuple[int, int]:
        ...
class DepthColorRegistration:
    """
    Software registration of a depth camera with a colour camera from their models and the pose color_from_depth
    (p_color = R p_depth + t). Tables are built once; each call is one pass over the depth image.
    depth_to_color: depth resampled into the colour camera, z-buffered (foreground wins), no interpolation across
    depth edges, holes stay NaN. color_to_depth: the colour of each depth pixel where the colour camera sees that
    surface (bilinear at 1/16 pixel over the colour pixels showing it), else none.
    """
    def __init__(self, depth_camera: CameraModel, color_camera: CameraModel, color_from_depth: Rigid3, *, occlusion_tolerance: typing.SupportsFloat | typing.SupportsIndex = 0.02, splat_margin: typing.SupportsFloat | typing.SupportsIndex = 0.05) -> None:
        ...
    def color_to_depth(self, depth: typing.Any, color: typing.Any, depth_scale: typing.SupportsFloat | typing.SupportsIndex = 0.001) -> tuple[numpy.typing.NDArray[numpy.uint8], numpy.typing.NDArray[numpy.bool]]:
        """
        (colour of each depth pixel (H, W[, C]) uint8, 0 where none; valid (H, W) bool). color: the colour camera's size, uint8 with 1, 3 or 4 channels.
        """
    def depth_to_color(self, depth: typing.Any, depth_scale: typing.SupportsFloat | typing.SupportsIndex = 0.001) -> numpy.typing.NDArray[numpy.float32]:
        """
        Depth (H_color, W_color) float32 metres in the colour camera (Z along its axis), NaN = no value. depth: (H, W) uint16 (depth_scale metres per unit) or float32 metres, the depth camera's size.
        """
    @property
    def color_camera(self) -> CameraModel:
        ...
    @property
    def color_from_depth(self) -> Rigid3:
        ...
    @property
    def depth_camera(self) -> CameraModel:
        ...
    @property
    def occlusion_tolerance(self) -> float:
        ...
    @property
    def splat_margin(self) -> float:
        ...
class DepthErrorModel:
    """
    Error model of a triangulating depth sensor: focal length f (px), baseline b (m), disparity noise sigma_d (px)
    and disparity quantization step (px, 0 = none). Defaults: Kinect v1 (f 580 px, b 7.5 cm, 1/8 px steps,
    sigma_d 0.07 px, i.e. about 4 cm at 5 m, the maximum random error Khoshelham & Oude Elberink 2012 report).
    """
    def __init__(self, focal_px: typing.SupportsFloat | typing.SupportsIndex = 580.0, baseline: typing.SupportsFloat | typing.SupportsIndex = 0.075, sigma_d: typing.SupportsFloat | typing.SupportsIndex = 0.07, disparity_step: typing.SupportsFloat | typing.SupportsIndex = 0.125) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def quantization_step(self, z: typing.Any) -> typing.Any:
        """
        Depth level spacing (m) at z; 0 without quantization.
        """
    def sigma(self, z: typing.Any) -> typing.Any:
        """
        sigma_Z (m) at depth z (m): float or array.
        """
    def total_sigma(self, z: typing.Any) -> typing.Any:
        """
        sqrt(sigma^2 + step^2 / 12): noise plus uniform quantization noise (sigma_d >~ step / 2).
        """
    def uncertainty_map(self, depth: typing.Any, depth_scale: typing.SupportsFloat | typing.SupportsIndex = 0.001) -> tuple[numpy.typing.NDArray[numpy.float32], numpy.typing.NDArray[numpy.float32]]:
        """
        (sigma_Z, quantization step) per pixel, (H, W) float32 metres, NaN where the depth has no value.
        """
    @property
    def baseline(self) -> float:
        ...
    @property
    def disparity_step(self) -> float:
        ...
    @property
    def focal_px(self) -> float:
        ...
    @property
    def sigma_d(self) -> float:
        ...
class Scene:
    """
    A scene of planes and boxes (metres, world frame) with a ray caster: ground truth for the speckle simulator.
    add_plane(normal, offset): the plane normal . X = offset. add_box(size, center | pose): a solid box with full
    edge lengths `size`, axis-aligned at `center` or placed by `pose` (world_from_box, a Rigid3).
    """
    def __init__(self) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def add_box(self, size: typing.Any, center: typing.Any = None, pose: typing.Any = None, albedo: typing.SupportsFloat | typing.SupportsIndex = 1.0) -> Scene:
        ...
    def add_plane(self, normal: typing.Any, offset: typing.SupportsFloat | typing.SupportsIndex, albedo: typing.SupportsFloat | typing.SupportsIndex = 1.0) -> Scene:
        ...
    def render_depth(self, camera: CameraModel, cam_from_world: typing.Any = None) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        """
        Depth along the optical axis (float32 (H, W) metres, NaN where nothing is hit) through each pixel centre of any CameraModel placed by cam_from_world (a Rigid3; None = identity). The GIL is released.
        """
    @property
    def num_boxes(self) -> int:
        ...
    @property
    def num_planes(self) -> int:
        ...
class SpeckleProjector:
    """
    A Kinect-like speckle projector beside an IR camera: a pinhole projector `baseline` m along the IR camera's +x
    (negative: -x) with the camera's focal length and rows, wide enough to cover the IR image for depths >= z_min,
    projecting grey Gaussian dots (dot_density per projector pixel, radius dot_sigma px, peaks uniform in
    [min_brightness, 1]) drawn from `seed`. camera: the IR CameraModel (default: 640x480 pinhole, f = 580 px).
    """
    def __init__(self, camera: typing.Any = None, baseline: typing.SupportsFloat | typing.SupportsIndex = 0.075, z_min: typing.SupportsFloat | typing.SupportsIndex = 0.4, seed: typing.SupportsInt | typing.SupportsIndex = 1, dot_density: typing.SupportsFloat | typing.SupportsIndex = 0.12, dot_sigma: typing.SupportsFloat | typing.SupportsIndex = 0.55, min_brightness: typing.SupportsFloat | typing.SupportsIndex = 0.4, oversampling: typing.SupportsInt | typing.SupportsIndex = 4) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def baseline(self) -> float:
        """
        The projector centre's x in the IR frame, metres.
        """
    @property
    def camera(self) -> CameraModel:
        """
        The IR camera.
        """
    @property
    def focal(self) -> float:
        ...
    @property
    def num_dots(self) -> int:
        ...
    @property
    def pattern(self) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        """
        The oversampled float32 dot raster (a copy).
        """
    @property
    def projector(self) -> CameraModel:
        """
        The projector's pinhole intrinsics.
        """
    @property
    def projector_from_ir(self) -> Rigid3:
        ...
    @property
    def seed(self) -> int:
        ...
class SpeckleDecoder:
    """
    Speckle decoder: matches an IR image against the reference image along rows (IR = left, reference = right) with
    StereoBlockMatcher (method="block", the fast path) or StereoSGM (method="sgm") over the disparities of depths
    [z_min, z_max], then 1/Z = 1/Z0 + d/(f b) (d = x_ir - x_ref > 0 nearer than z0; b > 0: projector on the IR
    camera's +x side). Both images are first contrast-normalized, (I - mean) / (std + normalize_eps) over
    normalize_window px (0 = off), so albedo, falloff and ambient light do not bias the match. Build once per
    stream: the matcher's buffers are reused.
    """
    def __init__(self, f: typing.SupportsFloat | typing.SupportsIndex = 580.0, b: typing.SupportsFloat | typing.SupportsIndex = 0.075, z0: typing.SupportsFloat | typing.SupportsIndex = 1.0, method: str = 'block', z_min: typing.SupportsFloat | typing.SupportsIndex = 0.5, z_max: typing.SupportsFloat | typing.SupportsIndex = 5.0, block_size: typing.SupportsInt | typing.SupportsIndex = 9, census: typing.Any = (9, 7), paths: typing.SupportsInt | typing.SupportsIndex = 4, p1: typing.SupportsInt | typing.SupportsIndex = 7, p2: typing.SupportsInt | typing.SupportsIndex = 100, uniqueness: typing.SupportsFloat | typing.SupportsIndex = 0.05, lr_check: typing.SupportsFloat | typing.SupportsIndex = 1.0, subpixel: bool = True, speckle_size: typing.SupportsInt | typing.SupportsIndex = 60, speckle_range: typing.SupportsFloat | typing.SupportsIndex = 1.0, normalize_window: typing.SupportsInt | typing.SupportsIndex = 15, normalize_eps: typing.SupportsFloat | typing.SupportsIndex = 2.0, num_threads: typing.SupportsInt | typing.SupportsIndex = 0) -> None:
        ...
    def decode(self, ir: typing.Any, reference: typing.Any, return_disparity: bool = False) -> typing.Any:
        """
        Depth float32 (H, W) metres, NaN where the pattern is not matched; with return_disparity=True (depth, disparity px). ir, reference: (H, W) uint8/uint16 of one shape, read without copying when rows are contiguous. The GIL is released.
        """
    @property
    def b(self) -> float:
        ...
    @property
    def f(self) -> float:
        ...
    @property
    def method(self) -> str:
        ...
    @property
    def min_disparity(self) -> int:
        ...
    @property
    def num_disparities(self) -> int:
        ...
    @property
    def z0(self) -> float:
        ...
    @property
    def z_max(self) -> float:
        ...
    @property
    def z_min(self) -> float:
        ...
class DepthCorrection:
    """
    z_true = a + b z + c z^2 (metres), applied to measured depth z. DepthCorrection() is the identity.
    """
    __hash__: typing.ClassVar[None]  # type: ignore[assignment]
    def __call__(self, z: typing.SupportsFloat | typing.SupportsIndex) -> float:
        ...
    def __eq__(self, other: typing.Any) -> typing.Any:
        ...
    def __init__(self, a: typing.SupportsFloat | typing.SupportsIndex = 0.0, b: typing.SupportsFloat | typing.SupportsIndex = 1.0, c: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def a(self) -> float:
        ...
    @a.setter
    def a(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def b(self) -> float:
        ...
    @b.setter
    def b(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def c(self) -> float:
        ...
    @c.setter
    def c(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def is_identity(self) -> bool:
        ...
class DepthCorrectionFit:
    """
    Raw result of the depth-correction fit.
    """
    @property
    def correction(self) -> DepthCorrection:
        ...
    @property
    def covariance(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def degree(self) -> int:
        ...
    @property
    def rejected(self) -> int:
        ...
    @property
    def rms_after(self) -> float:
        ...
    @property
    def rms_before(self) -> float:
        ...
    @property
    def samples(self) -> int:
        ...
    @property
    def view_bias_after(self) -> list[float]:
        ...
    @property
    def view_bias_before(self) -> list[float]:
        ...
    @property
    def view_distance(self) -> list[float]:
        ...
    @property
    def view_rms_after(self) -> list[float]:
        ...
    @property
    def view_samples(self) -> list[int]:
        ...
    @property
    def z_max(self) -> float:
        ...
    @property
    def z_min(self) -> float:
        ...
class DepthCameraCalibration:
    """
    A depth camera's calibration: the IR camera (whose frame is the depth frame), the colour camera, color_from_depth,
    depth_offset (dx, dy) px (the depth image is the IR image shifted by it; Kinect v1 about (-4.8, -3.9)), and the
    depth correction. depth_model() is the IR model with the principal point moved by depth_offset.
    """
    __hash__: typing.ClassVar[None]  # type: ignore[assignment]
    color: CameraModel
    color_from_depth: Rigid3
    correction: DepthCorrection
    ir: CameraModel
    def __eq__(self, other: typing.Any) -> typing.Any:
        ...
    def __init__(self) -> None:
        ...
    def depth_model(self) -> CameraModel:
        ...
    @property
    def depth_offset(self) -> tuple[float, float]:
        ...
    @depth_offset.setter
    def depth_offset(self, arg1: typing.Any) -> None:
        ...
def _demosaic(raw: typing.Any, pattern: str) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
    ...
def _list_devices() -> list[DeviceInfo]:
    """
    Every device of every compiled backend that is present now.
    """
def _open_device(uri: str, options: collections.abc.Mapping[str, str]) -> Device:
    """
    OpenDevice with string options (stereorig.open converts them).
    """
def _reconstruct(cls: typing.Any, state: typing.Any) -> typing.Any:
    """
    Unpickles a stereorig object (its __reduce__ names this function).
    """
def _rgb_to_gray(rgb: typing.Any) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
    ...
def _rgb_to_hsv(rgb: typing.Any) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
    ...
def apply_depth_correction(depth: typing.Any, correction: DepthCorrection) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
    ...
def calibrate_camera(object_points: typing.Any, image_points: typing.Any, image_size: typing.Any, model: str = 'plumb_bob', fix_principal_point: bool = False, fix_aspect_ratio: bool = False, zero_tangent_dist: bool = False, num_radial: typing.SupportsInt | typing.SupportsIndex = -1, fixed: collections.abc.Sequence[str] = [], initial: CameraModel | None = None, loss: str = '', loss_scale: typing.SupportsFloat | typing.SupportsIndex = 1.0, reject_outliers: typing.SupportsFloat | typing.SupportsIndex = 0.0, max_iterations: typing.SupportsInt | typing.SupportsIndex = 200) -> CameraCalibrationResult:
    """
    Raw calibration (points are copied into C++); stereorig.calibrate_camera is the documented entry point.
    """
def check_calibrate_options(model: str = 'plumb_bob', fix_principal_point: bool = False, fix_aspect_ratio: bool = False, zero_tangent_dist: bool = False, num_radial: typing.SupportsInt | typing.SupportsIndex = -1, fixed: collections.abc.Sequence[str] = []) -> None:
    """
    Raises what calibrate_camera would for these options, before any image is read.
    """
def check_writable_path(path: str, argument: str = 'path') -> None:
    """
    Raises unless ``path`` can be created or replaced (not a directory or device, folder exists and is writable).
    """
def decompose_essential(E: typing.Any) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]:
    ...
def depth_quantization_step(z: typing.Any, focal_px: typing.SupportsFloat | typing.SupportsIndex, baseline: typing.SupportsFloat | typing.SupportsIndex, disparity_step: typing.SupportsFloat | typing.SupportsIndex = 0.125) -> typing.Any:
    """
    Spacing of the depth levels Z^2 q / (f b) of a sensor whose disparities are multiples of q px (Kinect: 1/8).
    """
def depth_resolution(depth: typing.SupportsFloat | typing.SupportsIndex, focal_px: typing.SupportsFloat | typing.SupportsIndex, baseline: typing.SupportsFloat | typing.SupportsIndex, disparity_step: typing.SupportsFloat | typing.SupportsIndex = 1.0) -> float:
    """
    Depth change of one disparity step at depth Z: Z^2 * step / (f B): stereo is precise only near the rig.
    """
def depth_to_kinect_raw_image(depth: typing.Any) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
    """
    float32 (H, W) metres (NaN or 0 = none) -> uint16 raw 11-bit Kinect disparity (2047 = none).
    """
def depth_to_kinect_raw_scalar(z: typing.SupportsFloat | typing.SupportsIndex) -> int:
    ...
def depth_to_points(rays: DepthRayTable, depth: typing.Any, depth_scale: typing.SupportsFloat | typing.SupportsIndex = 0.001, min_depth: typing.SupportsFloat | typing.SupportsIndex = 0.0, max_depth: typing.SupportsFloat | typing.SupportsIndex = ..., color: typing.Any = None, organized: bool = False, normals: bool = False, max_relative_jump: typing.SupportsFloat | typing.SupportsIndex = 0.05) -> tuple[typing.Any, typing.Any, typing.Any, typing.Any]:
    """
    (points, colors or None, normals or None, pixel indices or None). See stereorig.depth_to_points.
    """
def depth_uncertainty(z: typing.Any, focal_px: typing.SupportsFloat | typing.SupportsIndex, baseline: typing.SupportsFloat | typing.SupportsIndex, sigma_d: typing.SupportsFloat | typing.SupportsIndex, disparity_scale: typing.SupportsFloat | typing.SupportsIndex = 1.0) -> typing.Any:
    """
    sigma_Z = Z^2 m sigma_d / (f b) (m: disparity_scale, Khoshelham & Oude Elberink 2012's d = m d' + n; 1 when sigma_d is in pixels). z: metres, a float or an array (NaN stays NaN).
    """
def detect(image: typing.Any, target: Target, refine: bool = True, window_fraction: typing.SupportsFloat | typing.SupportsIndex = 0.7, max_search_side: typing.SupportsInt | typing.SupportsIndex = 1280) -> Detection:
    ...
def detect_calibration_format(path: str) -> str:
    ...
def detect_many(images: typing.Any, target: Target, refine: bool = True, window_fraction: typing.SupportsFloat | typing.SupportsIndex = 0.7, threads: typing.SupportsInt | typing.SupportsIndex = 0) -> list[Detection]:
    ...
def device_backends() -> list[BackendInfo]:
    """
    The device backends this build knows and whether each is available.
    """
def epilines(points: typing.Any, which_image: typing.SupportsInt | typing.SupportsIndex, F: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
    ...
def essential_from_fundamental(F: typing.Any, K_left: typing.Any, K_right: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
    ...
def euler_to_matrix(psi: typing.SupportsFloat | typing.SupportsIndex, phi: typing.SupportsFloat | typing.SupportsIndex, theta: typing.SupportsFloat | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
    """
    R = Rx(psi) Ry(phi) Rz(theta) (the lecture's convention).
    """
def find_fundamental(left_points: typing.Any, right_points: typing.Any, method: str = 'ransac', threshold: typing.SupportsFloat | typing.SupportsIndex = 1.0, confidence: typing.SupportsFloat | typing.SupportsIndex = 0.999, max_iterations: typing.SupportsInt | typing.SupportsIndex = 10000, seed: typing.SupportsInt | typing.SupportsIndex = 0) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.bool]]:
    ...
def fit_depth_correction(z_measured: typing.Any, z_true: typing.Any, degree: typing.SupportsInt | typing.SupportsIndex = 2, reject_sigma: typing.SupportsFloat | typing.SupportsIndex = 3.0) -> DepthCorrectionFit:
    ...
def fit_depth_correction_from_planes(depth_images: typing.Any, ir_from_board: typing.Any, regions: typing.Any, ir: CameraModel, depth_offset: typing.Any = [0.0, 0.0], degree: typing.SupportsInt | typing.SupportsIndex = 2, reject_sigma: typing.SupportsFloat | typing.SupportsIndex = 3.0) -> DepthCorrectionFit:
    """
    Depth images are read in place (uint16 mm / float32 m).
    """
def fundamental_seven_point(left_points: typing.Any, right_points: typing.Any) -> list[numpy.typing.NDArray[numpy.float64]]:
    ...
def imread(path: str, mode: str = 'unchanged') -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
    """
    Image as numpy: (H, W) grey or (H, W, 3) RGB, uint8 or uint16 as stored. mode: 'unchanged', 'gray', 'color'.
    """
def imwrite(path: str, image: typing.Any) -> None:
    """
    Writes a grey, RGB or RGBA uint8/uint16 image; format from the extension.
    """
def ir_to_8bit(ir: typing.Any, low_percent: typing.SupportsFloat | typing.SupportsIndex = 0.5, high_percent: typing.SupportsFloat | typing.SupportsIndex = 99.5) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
    """
    Percentile stretch of a one-channel uint8/uint16/float32 IR image to uint8 (read in place, new output).
    """
def kinect_raw_to_depth_image(raw: typing.Any) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
    """
    uint16 (H, W) raw 11-bit Kinect disparity -> float32 metres (NaN = none).
    """
def kinect_raw_to_depth_scalar(raw: typing.SupportsFloat | typing.SupportsIndex) -> float:
    ...
def load_calibration(path: str) -> Calibration:
    ...
def load_camera(path: str, index: typing.SupportsInt | typing.SupportsIndex = 0) -> CameraModel:
    ...
def load_depth_calibration(path: str) -> DepthCameraCalibration:
    ...
def matrix_to_euler(R: typing.Any) -> tuple[float, float, float]:
    """
    (psi, phi, theta) with R = Rx(psi) Ry(phi) Rz(theta); theta = 0 at gimbal lock.
    """
def matrix_to_rodrigues(R: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
    """
    Angle-axis vector (3,) of a rotation matrix, angle in [0, pi]; exact near 0 and pi.
    """
def organized_normals(points: typing.Any, max_relative_jump: typing.SupportsFloat | typing.SupportsIndex = 0.05) -> numpy.typing.NDArray[numpy.float32]:
    """
    Unit normals (H, W, 3) float32 of an organized cloud from its 4-neighbours, towards the camera; NaN where there is no tangent (no neighbour, or only across a depth jump > max_relative_jump * Z).
    """
def parameter_names(model: str) -> list[str]:
    """
    Names of a model's parameters in CameraModel.params order.
    """
def pixel_ray(camera: CameraModel, cam_from_world: Rigid3, pixel: typing.Any) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]:
    """
    (origin, unit direction) in the world frame: every point origin + s * direction, s > 0, images to pixel.
    """
def projection_uncertainty(result: CameraCalibrationResult, pixels: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
    ...
def read_recording_index(directory: str) -> tuple[list[tuple[int, str, int, float, float, str]], str]:
    """
    A recording's frames.csv, checked as playback checks it: ([(set, stream, index, timestamp, host_time, file)], warning). file is directory joined with the recorded path; warning is non-empty when a cut last line was dropped.
    """
def recover_pose(E: typing.Any, left_points: typing.Any, right_points: typing.Any, K_left: typing.Any, K_right: typing.Any, max_depth: typing.SupportsFloat | typing.SupportsIndex = 50.0) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.bool]]:
    ...
def refine_in_board_plane(image: typing.Any, camera: CameraModel, cam_from_board: Rigid3, target: Target, ids: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], points: typing.Any, window_fraction: typing.SupportsFloat | typing.SupportsIndex = 0.7) -> numpy.typing.NDArray[numpy.float64]:
    """
    Corners re-localized in a fronto-parallel, undistorted resampling of the board (Datta et al. 2009).
    """
def reproject_image_to_3d(disparity: typing.Any, Q: typing.Any) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
    """
    (H, W, 3) float32 points (X, Y, Z) = (Q @ [x, y, d, 1]) dehomogenised, like cv2.reprojectImageTo3D; NaN where the disparity is NaN or W is 0. disparity: (H, W) float32. Q: the 4x4 reprojection matrix of the rectified pair.
    """
def rodrigues_to_matrix(rvec: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
    """
    3x3 rotation matrix of an angle-axis vector (angle = norm, radians).
    """
def ros_rectified_cameras(left: CameraModel, right: CameraModel, rectification: StereoRectifyResult) -> tuple[CameraModel, CameraModel]:
    """
    Left and right cameras carrying ROS camera_info's R and P (the right P with Tx = -fx' B).
    """
def rotation_x(angle: typing.SupportsFloat | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
    ...
def rotation_y(angle: typing.SupportsFloat | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
    ...
def rotation_z(angle: typing.SupportsFloat | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
    ...
def sampson_distances(F: typing.Any, left_points: typing.Any, right_points: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
    ...
def save_calibration(calibration: Calibration, path: str, format: str = 'auto') -> None:
    ...
def save_camera(camera: CameraModel, path: str, format: str = 'auto') -> None:
    ...
def save_depth_calibration(calibration: DepthCameraCalibration, dir: str) -> None:
    ...
def simulate_speckle(scene: Scene, projector: SpeckleProjector, ir_from_world: typing.Any = None, supersampling: typing.SupportsInt | typing.SupportsIndex = 3, pattern_level: typing.SupportsFloat | typing.SupportsIndex = 160.0, ambient: typing.SupportsFloat | typing.SupportsIndex = 12.0, blur_sigma: typing.SupportsFloat | typing.SupportsIndex = 0.5, falloff: bool = False, falloff_distance: typing.SupportsFloat | typing.SupportsIndex = 1.0, electrons_per_dn: typing.SupportsFloat | typing.SupportsIndex = 8.0, read_noise: typing.SupportsFloat | typing.SupportsIndex = 0.0, noise_seed: typing.SupportsInt | typing.SupportsIndex = 1, num_threads: typing.SupportsInt | typing.SupportsIndex = 0) -> tuple[numpy.ndarray[typing.Any, numpy.dtype[typing.Any]], numpy.ndarray[typing.Any, numpy.dtype[typing.Any]], numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]]:
    """
    (ir uint8 (H, W), depth float32 (H, W) metres NaN = no surface, lit uint8 (H, W) 255 where the pattern reaches the pixel's scene point) of `scene` seen by projector.camera at ir_from_world (None = identity).
    Render options: supersampling (s x s rays per pixel, 1..8), pattern_level (DN of a full dot on a white
    surface), ambient (DN), blur_sigma (Gaussian optics blur, px; 0 = off), falloff (irradiance times cos(incidence)
    (falloff_distance / range)^2), electrons_per_dn (shot noise Poisson(DN * gain) / gain; 0 = off), read_noise (DN),
    noise_seed, num_threads (0 = all). Deterministic for a seed, any thread count. The GIL is released.
    """
def speckle_reference(projector: SpeckleProjector, z0: typing.SupportsFloat | typing.SupportsIndex = 1.0, noise: bool = False, supersampling: typing.SupportsInt | typing.SupportsIndex = 3, pattern_level: typing.SupportsFloat | typing.SupportsIndex = 160.0, ambient: typing.SupportsFloat | typing.SupportsIndex = 12.0, blur_sigma: typing.SupportsFloat | typing.SupportsIndex = 0.5, falloff: bool = False, falloff_distance: typing.SupportsFloat | typing.SupportsIndex = 1.0, electrons_per_dn: typing.SupportsFloat | typing.SupportsIndex = 8.0, read_noise: typing.SupportsFloat | typing.SupportsIndex = 0.0, noise_seed: typing.SupportsInt | typing.SupportsIndex = 1, num_threads: typing.SupportsInt | typing.SupportsIndex = 0) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
    """
    The reference image (uint8 (H, W)): the pattern on a white fronto-parallel plane at z0 metres, rendered by the same camera; noise-free unless noise=True.
    Render options: supersampling (s x s rays per pixel, 1..8), pattern_level (DN of a full dot on a white
    surface), ambient (DN), blur_sigma (Gaussian optics blur, px; 0 = off), falloff (irradiance times cos(incidence)
    (falloff_distance / range)^2), electrons_per_dn (shot noise Poisson(DN * gain) / gain; 0 = off), read_noise (DN),
    noise_seed, num_threads (0 = all). Deterministic for a seed, any thread count. The GIL is released.
    """
def stereo_calibrate(object_points: typing.Any, left_points: typing.Any, right_points: typing.Any, left: CameraModel, right: CameraModel, fix_intrinsics: bool = False, fix_principal_point: bool = False, fix_aspect_ratio: bool = False, zero_tangent_dist: bool = False, num_radial: typing.SupportsInt | typing.SupportsIndex = -1, max_pair_rotation_deg: typing.SupportsFloat | typing.SupportsIndex = 5.0) -> StereoCalibrationResult:
    ...
def stereo_calibrate_depth_color(object_points: typing.Any, ir_points: typing.Any, color_points: typing.Any, ir: CameraModel, color: CameraModel, fix_intrinsics: bool = False, max_pair_rotation_deg: typing.SupportsFloat | typing.SupportsIndex = 5.0) -> StereoCalibrationResult:
    """
    stereo_calibrate with the IR camera as left and the colour camera as right; the sizes may differ.
    """
def stereo_rectify(left: CameraModel, right: CameraModel, R: typing.Any, T: typing.Any, alpha: typing.SupportsFloat | typing.SupportsIndex = -1.0, zero_disparity: bool = True, new_size: typing.Any = None) -> StereoRectifyResult:
    ...
def stereo_rectify_uncalibrated(left_points: typing.Any, right_points: typing.Any, F: typing.Any, image_size: typing.Any, threshold: typing.SupportsFloat | typing.SupportsIndex = 5.0) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.bool]]:
    ...
def stereo_simd_targets() -> list[str]:
    """
    SIMD code paths of the stereo matchers this CPU runs, best first; the last is the portable one.
    """
def triangulate(P1: typing.Any, P2: typing.Any, left_points: typing.Any, right_points: typing.Any, method: str = 'optimal') -> numpy.typing.NDArray[numpy.float64]:
    ...
def write_file_atomically(path: str, data: bytes) -> None:
    """
    Writes ``data`` to ``path`` in full or not at all: a temporary beside it, fsync, rename. OSError (stereorig.DeviceError) naming the file and the reason on any failure; the old file is then untouched.
    """
def write_pcd(path: str, points: typing.Any, colors: typing.Any = None, normals: typing.Any = None, binary: bool = True, organized: bool = True) -> int:
    """
    PCD v0.7 (binary or ASCII). An (H, W, 3) cloud with organized=True keeps its grid and NaN points (PCL's organized cloud); otherwise only the finite points are written (HEIGHT 1). rgb is packed 0x00RRGGBB (U 4).
    """
def write_ply(path: str, points: typing.Any, colors: typing.Any = None, normals: typing.Any = None, binary: bool = True) -> int:
    """
    PLY (binary little-endian, or ASCII) of points (N, 3) / (H, W, 3), optional uint8 RGB colors and normals of the same shape; non-finite points are skipped. Returns the number written. Inputs are copied to float32 when they are not C-contiguous float32.
    """
KINECT_RAW_C0: float = 3.3309495161
KINECT_RAW_C1: float = -0.0030711016
__version__: str = '0.1.0'
