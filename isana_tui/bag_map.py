"""Which building a recording was made in, when the user gave no ``--map``.

A recording whose poses are in a map frame of a level ("map_level_6") was made on a building
map. When those poses lie on the floor of the app's default building (inside its rooms and
hallways, on that level), the recording was made there, and the field console opens that
building instead of running without a map. Poses in an odometry frame, or outside the building,
leave the console without a map (an alignment is needed then: ``isana align``).
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["SAMPLE_POSES", "recorded_in_default_building"]

#: poses looked at (the first ones: where the walk starts)
SAMPLE_POSES = 60
#: share of those poses that must lie on the building's floor
INSIDE_SHARE = 0.9


def _sample_poses(bag_path: str) -> list[object]:
    from isana.io.bags import open_bag_source

    source = open_bag_source(bag_path)
    poses: list[object] = []
    try:
        for frame in source:
            if frame.pose is not None:
                poses.append(frame.pose)
                if len(poses) >= SAMPLE_POSES:
                    break
    finally:
        source.close()
    return poses


def recorded_in_default_building(bag_path: str) -> Path | None:
    """The default building's map file when the recording's poses lie in it, else None."""
    from isana.session import load_map_or_demo

    poses = _sample_poses(bag_path)
    if not poses:
        return None
    smap, path = load_map_or_demo(None)
    inside = 0
    for pose in poses:
        level = getattr(pose, "level", None)
        if level not in smap.level_numbers:
            continue
        lvl = smap.level(level)
        region = lvl.region_at(pose.x_m, pose.y_m)  # type: ignore[attr-defined]
        if region is not None and region.kind in ("room", "hallway"):
            inside += 1
    return path if inside >= INSIDE_SHARE * len(poses) else None
