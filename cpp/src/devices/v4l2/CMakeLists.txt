# V4L2 backend: filled in by its owner.
