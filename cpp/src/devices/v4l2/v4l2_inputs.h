#pragma once
// Input and analogue-standard selection (VIDIOC_S_INPUT, VIDIOC_S_STD): capture cards and USB video grabbers
// (composite / S-Video cameras on robots), and vivid's TV and S-Video inputs, whose frame rate comes from the
// standard (NTSC 30000/1001, PAL 25) rather than from VIDIOC_S_PARM. Webcams have one input and no standard.
#include <string>

namespace stereorig::devices::v4l2 {

// "0: Camera 0, 1: S-Video 1" — the node's inputs, for messages.
std::string InputList(int fd);
// Selects input `index`; DeviceError naming the inputs the node has when it cannot.
void SelectInput(int fd, int index, const std::string& uri);
// Selects an analogue standard by name: NTSC, NTSC-JP, PAL, PAL-M, PAL-N, PAL-60, SECAM (any case).
// InvalidArgument for another name; DeviceError when the input has no standards (a webcam) or refuses it.
void SelectStandard(int fd, const std::string& name, const std::string& uri);

}  // namespace stereorig::devices::v4l2
