"""/tf chains: the tree of parent→child links seen on /tf and /tf_static, and a chain of them
turned into one pose track."""

from __future__ import annotations

import math
from collections import Counter, defaultdict
from dataclasses import dataclass, field

import numpy as np

from isana.io.bags._base import _BagBase
from isana.io.bags.interpolation import (
    MAX_POSE_GAP_NS,
    MAX_TF_HOLD_NS,
    _make_track,
    _sample_track,
    _Track,
)
from isana.io.bags.messages import _TF_TYPES, _quat_multiply, _quat_rotate, _stamp_of

_TF_TOPICS = ("/tf", "tf")
_TF_STATIC_TOPICS = ("/tf_static", "tf_static")


# --------------------------------------------------------------------------- tf chains


@dataclass
class _TfTree:
    """Every parent→child link seen on /tf (dynamic) and /tf_static."""

    #: (parent, child) -> [(header stamp, record time, xyz, xyzw), ...]
    dynamic: dict[tuple[str, str], list[tuple[int, int, np.ndarray, np.ndarray]]] = field(
        default_factory=lambda: defaultdict(list)
    )
    static: dict[tuple[str, str], tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)
    first_stamp: dict[tuple[str, str], int] = field(default_factory=dict)

    def parent_of(self) -> dict[str, str]:
        """child -> parent (the most used parent when a child has several)."""
        uses: dict[str, Counter[str]] = defaultdict(Counter)
        for parent, child in self.static:
            uses[child][parent] += 1
        for (parent, child), samples in self.dynamic.items():
            uses[child][parent] += len(samples)
        return {child: counts.most_common(1)[0][0] for child, counts in uses.items()}

    def chain(self, parent: str, child: str) -> list[tuple[str, str]] | None:
        """Links from ``parent`` down to ``child``, or None when ``parent`` is not an ancestor."""
        parents = self.parent_of()
        links: list[tuple[str, str]] = []
        node = child
        seen = {node}
        while node != parent:
            if node not in parents:
                return None
            up = parents[node]
            links.append((up, node))
            if up in seen:
                return None
            seen.add(up)
            node = up
        return links[::-1]

    def candidate_chains(self) -> list[list[tuple[str, str]]]:
        """Chains from each root to each base-like frame that hold at least one dynamic link."""
        parents = self.parent_of()
        frames = set(parents) | set(parents.values())
        roots = sorted(f for f in frames if f not in parents)
        out = []
        for frame in sorted(frames):
            if "base" not in frame.lower():
                continue
            for root in roots:
                links = self.chain(root, frame)
                if links and any(link in self.dynamic for link in links):
                    out.append(links)
        # a chain that another candidate extends (odom→base_footprint inside odom→…→base_link) is no choice
        return [c for c in out if not any(len(o) > len(c) and o[: len(c)] == c for o in out)]

    def dynamic_count(self, links: list[tuple[str, str]]) -> int:
        return max((len(self.dynamic.get(link, ())) for link in links), default=0)


def _chain_text(links: list[tuple[str, str]]) -> str:
    return "→".join([links[0][0], *(child for _, child in links)])



class _TfReading(_BagBase):
    """Reads /tf into a :class:`_TfTree` and composes a chain of links into a pose track."""

    def _read_tf(self) -> _TfTree:
        tree = _TfTree()
        conns = [
            c
            for c in self._reader.connections
            if c.msgtype in _TF_TYPES and c.topic in (*_TF_TOPICS, *_TF_STATIC_TOPICS)
        ]
        if not conns:
            return tree
        bad = 0
        for conn, log_ns, raw in self._messages(conns):
            try:
                msg = self._reader.deserialize(raw, conn.msgtype)
            except Exception:  # noqa: BLE001 - a corrupt tf message is counted, not fatal
                bad += 1
                continue
            is_static = conn.topic in _TF_STATIC_TOPICS
            for tr in getattr(msg, "transforms", None) or ():
                try:
                    parent = str(tr.header.frame_id).lstrip("/")
                    child = str(tr.child_frame_id).lstrip("/")
                    t, r = tr.transform.translation, tr.transform.rotation
                    xyz = np.array([t.x, t.y, t.z], dtype=np.float64)
                    quat = np.array([r.x, r.y, r.z, r.w], dtype=np.float64)
                except (AttributeError, TypeError, ValueError):  # a definition that does not match
                    bad += 1
                    continue
                norm = math.hypot(*quat.tolist())
                if not (math.isfinite(float(xyz.sum())) and math.isfinite(norm)) or norm < 1e-6:
                    bad += 1
                    continue
                quat /= norm
                if is_static:
                    tree.static[(parent, child)] = (xyz, quat)
                else:
                    tree.dynamic[(parent, child)].append((_stamp_of(tr), log_ns, xyz, quat))
        if bad:
            self.stats.warn(f"{self.path.name}: {bad} /tf transforms could not be decoded and were ignored")
        return tree

    def _chain_track(self, tf: _TfTree, links: list[tuple[str, str]]) -> _Track:
        label = _chain_text(links)
        tracks: dict[tuple[str, str], _Track] = {}
        for link in links:
            if link in tf.dynamic:
                fixed = [((h or r) if self._use_header else r, x, q) for h, r, x, q in tf.dynamic[link]]
                tracks[link] = _make_track(fixed, self.stats, f"/tf {link[0]}→{link[1]}")
        driver = max(tracks, key=lambda link: tracks[link].size)
        stamps = tracks[driver].stamps
        ok = np.ones(stamps.size, dtype=bool)
        xyz = np.zeros((stamps.size, 3))
        quat = np.zeros((stamps.size, 4))
        quat[:, 3] = 1.0
        for link in links:
            if link in tracks:
                gap = MAX_POSE_GAP_NS if link == driver else max(MAX_POSE_GAP_NS, MAX_TF_HOLD_NS)
                l_xyz, l_quat, l_ok = _sample_track(tracks[link], stamps, gap, MAX_TF_HOLD_NS)
                ok &= l_ok
            else:
                s_xyz, s_quat = tf.static[link]
                l_xyz = np.broadcast_to(s_xyz, (stamps.size, 3))
                l_quat = np.broadcast_to(s_quat, (stamps.size, 4))
            xyz = xyz + _quat_rotate(quat, l_xyz)
            quat = _quat_multiply(quat, l_quat)
        missing = int(np.count_nonzero(~ok))
        for _ in range(missing):
            self.stats.skip(
                f"no /tf {label} transform at this time", "a slower link has no transform near it"
            )
        samples = [(int(stamps[i]), xyz[i], quat[i]) for i in np.flatnonzero(ok)]
        return _make_track(samples, None, label, links[0][0], links[-1][1])
