# Sources of the stereo layer, compiled into the one core library.
target_sources(stereorig PRIVATE
)
