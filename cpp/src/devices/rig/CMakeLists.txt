# stereo:// — two devices as one stereo rig, frames paired by timestamp. Always built (no driver of its own).
target_sources(stereorig PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/stereo_rig.cpp)
target_compile_definitions(stereorig PRIVATE STEREORIG_HAVE_RIG)
