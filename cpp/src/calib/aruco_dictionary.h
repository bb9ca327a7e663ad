#pragma once
// Internal: OpenCV aruco dictionary names <-> ids, kept out of public headers (contrib types stay private).
#include <string>

namespace stereorig::calib_internal {

// The cv::aruco::PREDEFINED_DICTIONARY_NAME value of a name like "DICT_4X4_50", or -1 when unknown.
int ArucoDictionaryId(const std::string& name);
// How many markers the named dictionary holds (0 when unknown).
int ArucoDictionarySize(const std::string& name);
// All accepted names, comma separated, for error messages.
std::string ArucoDictionaryNames();

}  // namespace stereorig::calib_internal
