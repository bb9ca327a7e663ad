# libfreenect backend: filled in by its owner.
