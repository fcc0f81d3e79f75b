"""Stairs and elevators: symbol clusters on each level, joined into connectors across levels."""

from __future__ import annotations

import math

import numpy as np

from isana.mapping.classify import Classified
from isana.mapping.model import Connector
from isana.mapping.raster import GridFrame, dilate, draw_polylines

__all__ = ["CONNECTOR_MATCH_M", "connector_symbols", "join_connector_symbols"]

CONNECTOR_MATCH_M = 1.5


def connector_symbols(cls: Classified, frame: GridFrame) -> list[tuple[str, float, float]]:
    """Centres of stairs and elevator symbol clusters (shapes within 0.5 m of each other)."""
    import cv2

    out: list[tuple[str, float, float]] = []
    for kind, shapes in (("stairs", cls.stairs), ("elevator", cls.elevators)):
        if not shapes:
            continue
        img = frame.empty()
        draw_polylines(img, frame, ((s.points_m, s.closed) for s in shapes))
        grown = dilate(img.astype(bool), max(1, round(0.5 / frame.resolution_m)))
        n, lab, _, _ = cv2.connectedComponentsWithStats(grown.astype(np.uint8), connectivity=8)
        for i in range(1, n):
            m = (lab == i) & img.astype(bool)
            rr, cc = np.nonzero(m)
            if len(rr) == 0:
                continue
            r = (rr.min() + rr.max()) / 2
            c = (cc.min() + cc.max()) / 2
            x, y = frame.centre_of(r, c)
            out.append((kind, round(x, 3), round(y, 3)))
    return out


def join_connector_symbols(levels: list[tuple[int, list[tuple[str, float, float]]]]) -> list[Connector]:
    """Connectors from symbols drawn at the same place (within 1.5 m) on two or more levels."""
    groups: list[tuple[str, list[tuple[int, float, float]]]] = []
    for lvl, symbols in levels:
        for kind, x, y in symbols:
            for gk, members in groups:
                if (
                    gk == kind
                    and all(m[0] != lvl for m in members)
                    and any(math.hypot(x - m[1], y - m[2]) <= CONNECTOR_MATCH_M for m in members)
                ):
                    members.append((lvl, x, y))
                    break
            else:
                groups.append((kind, [(lvl, x, y)]))
    out: list[Connector] = []
    counts: dict[str, int] = {}
    joined = [(k, m) for k, m in groups if len(m) > 1]
    totals = {k: sum(1 for kk, _ in joined if kk == k) for k, _ in joined}
    for kind, members in joined:
        counts[kind] = counts.get(kind, 0) + 1
        base = "Elevator" if kind == "elevator" else "Stairs"
        name = base if totals[kind] == 1 else f"{base} {counts[kind]}"
        x = round(sum(m[1] for m in members) / len(members), 3)
        y = round(sum(m[2] for m in members) / len(members), 3)
        out.append(Connector(name, kind, x, y, tuple(sorted(m[0] for m in members))))  # type: ignore[arg-type]
    return out
