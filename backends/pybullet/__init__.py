"""The PyBullet backend: the same scene through URDF, headless (DIRECT) by default."""
