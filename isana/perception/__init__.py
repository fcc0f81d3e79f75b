"""Depth to obstacles: points, de-skew, voxels, time-stamped maps, components, VFH (pure)."""
