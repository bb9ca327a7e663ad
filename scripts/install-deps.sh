#!/usr/bin/env bash
# Installs the Debian 12 packages stereorig builds and tests against; a no-op when all are present.
#   scripts/install-deps.sh core   what the library, its Python package and `make demo` need
#   scripts/install-deps.sh [all]  core plus what the test suites add (`make deps`, `make test`)
set -euo pipefail
set_name=${1:-all}
core=(
  g++ make git pkg-config ccache
  python3 python3-venv python3-dev
  libeigen3-dev libopencv-dev libceres-dev libyaml-cpp-dev
  libopenni2-dev libusb-1.0-0-dev
  libfreenect-dev  # Kinect v1 backend; ships fakenect, the replay library the tests drive
  libopencv-contrib-dev  # aruco (ChArUco targets)
  libhwy-dev  # Google Highway: portable SIMD with run-time dispatch (SGM kernels)
  opencv-doc  # real data: OpenCV's chessboards and Middlebury Aloe (the demo, the tests, the README's examples)
)
tests=(
  libgtest-dev  # the C++ unit tests
  qemu-system-x86  # `make test-v4l2`: boots Debian's kernel with the vivid V4L2 test driver (TCG, no KVM needed)
  busybox-static  # `make test-v4l2`: the VM's initramfs userland (init, insmod, mount, chroot)
  kmod  # `make test-v4l2`: depmod -b, to order vivid's dependent modules from modules.dep
  # `make test-ros`: Debian's ROS 1 (rospy, messages, a master) and image_proc, the reference our undistort
  # node is compared with (Debian ships no package.xml for nodelet: tests/ros/conftest.py supplies one).
  python3-rospy python3-rosmaster python3-sensor-msgs python3-stereo-msgs python3-message-filters python3-rosbag
  ros-image-proc ros-stereo-image-proc rosout python3-roslaunch libimage-proc-dev libstereo-image-proc-dev
)
case "$set_name" in
  core) packages=("${core[@]}") ;;
  all) packages=("${core[@]}" "${tests[@]}") ;;
  *) echo "usage: $0 [core|all]" >&2; exit 2 ;;
esac
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "deps ($set_name): all ${#packages[@]} Debian packages present"
  exit 0
fi
echo "deps ($set_name): installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}"
