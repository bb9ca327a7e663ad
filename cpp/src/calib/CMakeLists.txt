# Sources of the calib layer, compiled into the one core library.
target_sources(stereorig PRIVATE
)
