# Playback of the portable recording format: filled in by its owner.
