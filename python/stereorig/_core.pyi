"""
stereorig C++ core
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import typing
__all__: list[str] = ['Calibration', 'CalibrationError', 'CameraModel', 'DeviceError', 'Error', 'FormatError', 'InvalidArgumentError', 'Rigid3', 'StereoRectification', 'Undistorter', 'detect_calibration_format', 'euler_to_matrix', 'imread', 'imwrite', 'load_calibration', 'load_camera', 'matrix_to_euler', 'matrix_to_rodrigues', 'pixel_ray', 'rodrigues_to_matrix', 'rotation_x', 'rotation_y', 'rotation_z', 'save_calibration', 'save_camera']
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
        Pixels (N, 2) of camera-frame points (N, 3). Points with z <= 0 give NaN. Input is copied to float64 when it is not C-contiguous float64 already.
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
def detect_calibration_format(path: str) -> str:
    ...
def euler_to_matrix(psi: typing.SupportsFloat | typing.SupportsIndex, phi: typing.SupportsFloat | typing.SupportsIndex, theta: typing.SupportsFloat | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
    """
    R = Rx(psi) Ry(phi) Rz(theta) (the lecture's convention).
    """
def imread(path: str, mode: str = 'unchanged') -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
    """
    Image as numpy: (H, W) grey or (H, W, 3) RGB, uint8 or uint16 as stored. mode: 'unchanged', 'gray', 'color'.
    """
def imwrite(path: str, image: typing.Any) -> None:
    """
    Writes a grey, RGB or RGBA uint8/uint16 image; format from the extension.
    """
def load_calibration(path: str) -> Calibration:
    ...
def load_camera(path: str, index: typing.SupportsInt | typing.SupportsIndex = 0) -> CameraModel:
    ...
def matrix_to_euler(R: typing.Any) -> tuple[float, float, float]:
    """
    (psi, phi, theta) with R = Rx(psi) Ry(phi) Rz(theta); theta = 0 at gimbal lock.
    """
def matrix_to_rodrigues(R: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
    """
    Angle-axis vector (3,) of a rotation matrix, angle in [0, pi]; exact near 0 and pi.
    """
def pixel_ray(camera: CameraModel, cam_from_world: Rigid3, pixel: typing.Any) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]:
    """
    (origin, unit direction) in the world frame: every point origin + s * direction, s > 0, images to pixel.
    """
def rodrigues_to_matrix(rvec: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
    """
    3x3 rotation matrix of an angle-axis vector (angle = norm, radians).
    """
def rotation_x(angle: typing.SupportsFloat | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
    ...
def rotation_y(angle: typing.SupportsFloat | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
    ...
def rotation_z(angle: typing.SupportsFloat | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
    ...
def save_calibration(calibration: Calibration, path: str, format: str = 'auto') -> None:
    ...
def save_camera(camera: CameraModel, path: str, format: str = 'auto') -> None:
    ...
__version__: str = '0.1.0'
