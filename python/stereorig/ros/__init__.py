"""ROS integration: CameraInfo/Image conversions and the ``stereorig-ros-undistort`` node.

Import it only where ROS is installed; nothing else in stereorig imports this subpackage. The conversions
read plain message fields and take the message class to build, so ROS 2 code can reuse them
(see ``stereorig.ros.conversions``); the node is ROS 1 (rospy).
"""

from __future__ import annotations

from stereorig.ros.conversions import (
    ENCODINGS,
    camera_info_fields,
    camera_info_to_camera_model,
    camera_model_to_camera_info,
    image_fields,
    image_to_numpy,
    numpy_to_image,
)

__all__ = [
    "ENCODINGS",
    "camera_info_fields",
    "camera_info_to_camera_model",
    "camera_model_to_camera_info",
    "image_fields",
    "image_to_numpy",
    "numpy_to_image",
]
