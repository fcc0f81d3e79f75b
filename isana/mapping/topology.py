"""The topology graph of a building: regions joined by doors, levels joined by connectors.

Nodes are ``("region", level, region_id)``, ``("door", level, door_id)`` and
``("connector", name)``; each carries ``kind``, ``label``/``name``, ``level`` and ``x_m``/``y_m``.
Edges join a door to the regions it opens into and a connector to the region holding it on
every level it serves, so the graph spans floors (the paper's semantic topology graph g).
"""

from __future__ import annotations

import math

import networkx as nx

from isana.mapping.model import SemanticMap

__all__ = ["build_topology", "region_node"]


def region_node(level: int, region_id: int) -> tuple[str, int, int]:
    """The graph node of a region."""
    return ("region", level, region_id)


def build_topology(smap: SemanticMap) -> nx.Graph:
    """The undirected topology graph; edge ``length_m`` is the straight distance between nodes."""
    g = nx.Graph()
    for lvl in smap.levels:
        for r in lvl.regions:
            g.add_node(
                region_node(lvl.level, r.region_id),
                kind=r.kind,
                label=r.label,
                level=lvl.level,
                x_m=r.centroid_x_m,
                y_m=r.centroid_y_m,
                area_m2=r.area_m2,
            )
        for d in lvl.doors:
            dn = ("door", lvl.level, d.door_id)
            g.add_node(dn, kind="door", level=lvl.level, x_m=d.x_m, y_m=d.y_m, width_m=d.width_m)
            for rid in d.region_ids:
                rn = region_node(lvl.level, rid)
                g.add_edge(dn, rn, length_m=_dist(g.nodes[dn], g.nodes[rn]))
    for c in smap.connectors:
        cn = ("connector", c.name)
        g.add_node(cn, kind=c.kind, name=c.name, levels=c.levels, x_m=c.x_m, y_m=c.y_m)
        for number in c.levels:
            try:
                lvl = smap.level(number)
            except KeyError:
                continue
            region = lvl.region_at(c.x_m, c.y_m)
            if region is not None:
                rn = region_node(number, region.region_id)
                g.add_edge(cn, rn, length_m=_dist(g.nodes[cn], g.nodes[rn]), level=number)
    return g


def _dist(a: dict[str, object], b: dict[str, object]) -> float:
    return math.hypot(float(a["x_m"]) - float(b["x_m"]), float(a["y_m"]) - float(b["y_m"]))  # type: ignore[arg-type]
