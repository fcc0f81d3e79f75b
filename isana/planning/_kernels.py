"""The compiled kernels of :mod:`isana.planning.astar`: the binary heap, A* (``_search``), jump
point search (``_jps``), path tracing and the landmark helpers.

They work on the padded flat grid of :class:`~isana.planning.astar.GridSearch` (one blocked
border cell on each side, index ``row * width + col``). Each is compiled with numba when it is
installed and runs as plain Python otherwise (``.py_func`` is the plain function either way).
They stay in one module on purpose: numba's on-disk cache is keyed on the defining file, and the
kernels call each other, so keeping them together means a change to any of them recompiles all.
"""

from __future__ import annotations

import numpy as np

from isana.planning._jit import jit as _jit


@_jit
def _less(heap_f, heap_g, i, j):  # pragma: no cover - compiled
    fi = heap_f[i]
    fj = heap_f[j]
    if fi < fj - 1e-9:
        return True
    if fi > fj + 1e-9:
        return False
    return heap_g[i] > heap_g[j]  # equal f: prefer the deeper node (fewer re-expansions of ties)


@_jit
def _swap(heap_n, heap_f, heap_g, pos, i, j):  # noqa: PLR0917  # pragma: no cover - compiled
    ni = heap_n[i]
    nj = heap_n[j]
    heap_n[i] = nj
    heap_n[j] = ni
    t = heap_f[i]
    heap_f[i] = heap_f[j]
    heap_f[j] = t
    t = heap_g[i]
    heap_g[i] = heap_g[j]
    heap_g[j] = t
    pos[nj] = i
    pos[ni] = j


@_jit
def _pop(heap_n, heap_f, heap_g, pos, size):  # pragma: no cover - compiled
    """Take the best open node (the heap's top) off the heap and close it; returns
    (node, its g, the heap's new size)."""
    u = heap_n[0]
    gu = heap_g[0]
    size -= 1
    if size > 0:
        heap_n[0] = heap_n[size]
        heap_f[0] = heap_f[size]
        heap_g[0] = heap_g[size]
        pos[heap_n[0]] = 0
        _sift_down(heap_n, heap_f, heap_g, pos, size, 0)
    pos[u] = -2
    return u, gu, size


@_jit
def _relax(heap_n, heap_f, heap_g, pos, seen, g, parent,  # noqa: PLR0917  # pragma: no cover - compiled
           v, u, gv, hv, known, stamp, size):
    """Give ``v`` the cost ``gv`` through ``u``: first seen this search, or a better path; it
    enters the open heap (or moves up in it) at f = gv + hv. Returns the heap's new size."""
    if not known:
        seen[v] = stamp
        pos[v] = -1
    g[v] = gv
    parent[v] = u
    i = pos[v]
    if i < 0:
        i = size
        size += 1
        heap_n[i] = v
        pos[v] = i
    heap_f[i] = gv + hv
    heap_g[i] = gv
    _sift_up(heap_n, heap_f, heap_g, pos, i)
    return size


@_jit
def _sift_up(heap_n, heap_f, heap_g, pos, i):  # pragma: no cover - compiled
    while i > 0:
        p = (i - 1) >> 1
        if _less(heap_f, heap_g, i, p):
            _swap(heap_n, heap_f, heap_g, pos, i, p)
            i = p
        else:
            break


@_jit
def _sift_down(heap_n, heap_f, heap_g, pos, size, i):  # noqa: PLR0917  # pragma: no cover - compiled
    while True:
        left = 2 * i + 1
        if left >= size:
            break
        best = left
        right = left + 1
        if right < size and _less(heap_f, heap_g, right, left):
            best = right
        if _less(heap_f, heap_g, best, i):
            _swap(heap_n, heap_f, heap_g, pos, i, best)
            i = best
        else:
            break


@_jit
def _search(free, width, start, goal, mode, field, n_lm, g, parent, seen, pos, stamp,  # noqa: PLR0917
            heap_n, heap_f, heap_g):  # pragma: no cover - compiled
    """Search the padded flat grid ``free`` from ``start``; returns (cost to goal, expansions).

    ``goal`` < 0 (with mode none) searches the whole component (a cost-to-go field in ``g``).
    Mode 3 reads ``field`` as ``n_lm`` landmark distances per cell (ALT heuristic).
    ``seen[u] == stamp`` marks ``g``, ``parent`` and ``pos`` of ``u`` as valid for this search;
    ``pos[u] == -2`` marks ``u`` closed.
    """
    sqrt2 = 1.4142135623730951
    gr = 0
    gc = 0
    if goal >= 0:
        gr = goal // width
        gc = goal - gr * width
    size = 0
    seen[start] = stamp
    g[start] = 0.0
    parent[start] = -1
    h0 = 0.0
    lm_goal = goal * n_lm
    if mode == 1:
        h0 = field[start]
    elif mode == 3:
        h0 = _alt(field, n_lm, start * n_lm, lm_goal)
    elif mode == 0:
        sr = start // width
        a = abs(sr - gr)
        b = abs(start - sr * width - gc)
        h0 = (a + b) + (sqrt2 - 2.0) * min(a, b)
    heap_n[0] = start
    heap_f[0] = h0
    heap_g[0] = 0.0
    pos[start] = 0
    size = 1
    expanded = 0
    while size > 0:
        u, gu, size = _pop(heap_n, heap_f, heap_g, pos, size)
        expanded += 1
        if u == goal:
            return gu, expanded
        n_ = u - width
        s_ = u + width
        free_n = free[n_] != 0
        free_s = free[s_] != 0
        free_w = free[u - 1] != 0
        free_e = free[u + 1] != 0
        for k in range(8):
            if k == 0:
                if not free_n:
                    continue
                v = n_
                cost = 1.0
            elif k == 1:
                if not free_s:
                    continue
                v = s_
                cost = 1.0
            elif k == 2:
                if not free_w:
                    continue
                v = u - 1
                cost = 1.0
            elif k == 3:
                if not free_e:
                    continue
                v = u + 1
                cost = 1.0
            elif k == 4:
                if not (free_n and free_w):
                    continue
                v = n_ - 1
                cost = sqrt2
            elif k == 5:
                if not (free_n and free_e):
                    continue
                v = n_ + 1
                cost = sqrt2
            elif k == 6:
                if not (free_s and free_w):
                    continue
                v = s_ - 1
                cost = sqrt2
            else:
                if not (free_s and free_e):
                    continue
                v = s_ + 1
                cost = sqrt2
            if free[v] == 0:
                continue
            gv = gu + cost
            known = seen[v] == stamp
            if known and (pos[v] == -2 or gv >= g[v] - 1e-12):
                continue
            if mode == 1:
                hv = field[v]
                if hv == np.inf:
                    continue
            elif mode == 3:
                hv = _alt(field, n_lm, v * n_lm, lm_goal)
                if hv == np.inf:
                    continue
                vr = v // width
                a = abs(vr - gr)
                b = abs(v - vr * width - gc)
                hv = max(hv, (a + b) + (sqrt2 - 2.0) * min(a, b))
            elif mode == 0:
                vr = v // width
                a = abs(vr - gr)
                b = abs(v - vr * width - gc)
                hv = (a + b) + (sqrt2 - 2.0) * min(a, b)
            else:
                hv = 0.0
            size = _relax(heap_n, heap_f, heap_g, pos, seen, g, parent, v, u, gv, hv, known, stamp, size)
    return np.inf, expanded


@_jit
def _alt(lm, n_lm, base_v, base_goal):  # pragma: no cover - compiled
    """The landmark (ALT) lower bound max_L |d(L, goal) - d(L, v)|; inf when provably cut off."""
    best = 0.0
    for k in range(n_lm):
        dv = lm[base_v + k]
        dg = lm[base_goal + k]
        if np.inf in (dv, dg):
            if dv != dg:
                return np.inf  # one is in the landmark's component and the other is not
            continue
        d = dv - dg if dv > dg else dg - dv
        best = max(best, d)
    return best


@_jit
def _jump_straight(free, width, u, dx, dy, goal):  # noqa: PLR0917  # pragma: no cover - compiled
    """Jump from ``u`` along a straight direction: the first jump point (forced neighbour or
    goal), or -1 at a blocked cell."""
    step = dy * width + dx
    v = u
    while True:
        v += step
        if free[v] == 0:
            return -1
        if v == goal:
            return v
        if dx != 0:
            if (free[v - width] != 0 and free[v - dx - width] == 0) or (
                    free[v + width] != 0 and free[v - dx + width] == 0):
                return v
        else:
            back = dy * width
            if (free[v - 1] != 0 and free[v - 1 - back] == 0) or (
                    free[v + 1] != 0 and free[v + 1 - back] == 0):
                return v


@_jit
def _jump_diag(free, width, u, dx, dy, goal):  # noqa: PLR0917  # pragma: no cover - compiled
    """Jump diagonally from ``u`` (never between two blocked corners): the first cell from which a
    straight jump finds a jump point, the goal, or -1."""
    v = u
    while True:
        if free[v + dx] == 0 or free[v + dy * width] == 0:
            return -1
        v += dy * width + dx
        if free[v] == 0:
            return -1
        if v == goal:
            return v
        if _jump_straight(free, width, v, dx, 0, goal) >= 0 or \
                _jump_straight(free, width, v, 0, dy, goal) >= 0:
            return v


@_jit
def _jps(free, width, start, goal, g, parent, seen, pos, stamp,  # noqa: PLR0917
         heap_n, heap_f, heap_g):  # pragma: no cover - compiled
    """Jump point search (Harabor and Grastien 2011), the variant without corner cutting.

    Same arrays and result as :func:`_search` with the octile heuristic
    ``parent`` links
    jump points, joined by straight or diagonal runs.
    """
    sqrt2 = 1.4142135623730951
    gr = goal // width
    gc = goal - gr * width
    seen[start] = stamp
    g[start] = 0.0
    parent[start] = -1
    sr = start // width
    a = abs(sr - gr)
    b = abs(start - sr * width - gc)
    heap_n[0] = start
    heap_f[0] = (a + b) + (sqrt2 - 2.0) * min(a, b)
    heap_g[0] = 0.0
    pos[start] = 0
    size = 1
    expanded = 0
    dirs_x = np.empty(8, np.int64)
    dirs_y = np.empty(8, np.int64)
    while size > 0:
        u, gu, size = _pop(heap_n, heap_f, heap_g, pos, size)
        expanded += 1
        if u == goal:
            return gu, expanded
        ur = u // width
        uc = u - ur * width
        nd = 0
        p = parent[u]
        if p < 0:
            for ddy in range(-1, 2):
                for ddx in range(-1, 2):
                    if ddx == 0 and ddy == 0:
                        continue
                    dirs_x[nd] = ddx
                    dirs_y[nd] = ddy
                    nd += 1
        else:
            pr = p // width
            pc = p - pr * width
            dx = 0 if uc == pc else (1 if uc > pc else -1)
            dy = 0 if ur == pr else (1 if ur > pr else -1)
            if dx != 0 and dy != 0:
                fx = free[u + dx] != 0
                fy = free[u + dy * width] != 0
                if fy:
                    dirs_x[nd] = 0
                    dirs_y[nd] = dy
                    nd += 1
                if fx:
                    dirs_x[nd] = dx
                    dirs_y[nd] = 0
                    nd += 1
                if fx and fy:
                    dirs_x[nd] = dx
                    dirs_y[nd] = dy
                    nd += 1
            elif dx != 0:
                nxt = free[u + dx] != 0
                top = free[u - width] != 0
                bot = free[u + width] != 0
                if nxt:
                    dirs_x[nd] = dx
                    dirs_y[nd] = 0
                    nd += 1
                    if top:
                        dirs_x[nd] = dx
                        dirs_y[nd] = -1
                        nd += 1
                    if bot:
                        dirs_x[nd] = dx
                        dirs_y[nd] = 1
                        nd += 1
                if top:
                    dirs_x[nd] = 0
                    dirs_y[nd] = -1
                    nd += 1
                if bot:
                    dirs_x[nd] = 0
                    dirs_y[nd] = 1
                    nd += 1
            else:
                nxt = free[u + dy * width] != 0
                lft = free[u - 1] != 0
                rgt = free[u + 1] != 0
                if nxt:
                    dirs_x[nd] = 0
                    dirs_y[nd] = dy
                    nd += 1
                    if lft:
                        dirs_x[nd] = -1
                        dirs_y[nd] = dy
                        nd += 1
                    if rgt:
                        dirs_x[nd] = 1
                        dirs_y[nd] = dy
                        nd += 1
                if lft:
                    dirs_x[nd] = -1
                    dirs_y[nd] = 0
                    nd += 1
                if rgt:
                    dirs_x[nd] = 1
                    dirs_y[nd] = 0
                    nd += 1
        for k in range(nd):
            ddx = dirs_x[k]
            ddy = dirs_y[k]
            if ddx != 0 and ddy != 0:
                v = _jump_diag(free, width, u, ddx, ddy, goal)
            else:
                v = _jump_straight(free, width, u, ddx, ddy, goal)
            if v < 0:
                continue
            vr = v // width
            vc = v - vr * width
            a = abs(vr - ur)
            b = abs(vc - uc)
            gv = gu + (a + b) + (sqrt2 - 2.0) * min(a, b)
            known = seen[v] == stamp
            if known and (pos[v] == -2 or gv >= g[v] - 1e-12):
                continue
            a = abs(vr - gr)
            b = abs(vc - gc)
            hv = (a + b) + (sqrt2 - 2.0) * min(a, b)
            size = _relax(heap_n, heap_f, heap_g, pos, seen, g, parent, v, u, gv, hv, known, stamp, size)
    return np.inf, expanded


@_jit
def _trace(parent, goal, out):  # pragma: no cover - compiled
    """Write the path ending at ``goal`` into ``out`` backwards; returns its first index."""
    i = out.shape[0]
    u = goal
    while u >= 0:
        i -= 1
        out[i] = u
        u = parent[u]
    return i


@_jit
def _trace_jumps(parent, goal, width, out):  # pragma: no cover - compiled
    """Like :func:`_trace`, filling the straight or diagonal runs between jump points."""
    i = out.shape[0]
    u = goal
    i -= 1
    out[i] = u
    while parent[u] >= 0:
        p = parent[u]
        ur = u // width
        pr = p // width
        dr = 0 if ur == pr else (1 if pr > ur else -1)
        dc = 0 if u - ur * width == p - pr * width else (1 if p - pr * width > u - ur * width else -1)
        step = dr * width + dc
        v = u
        while v != p:
            v += step
            i -= 1
            out[i] = v
        u = p
    return i


@_jit
def _field_from(g, seen, stamp, out):  # pragma: no cover - compiled
    for u in range(g.shape[0]):
        out[u] = g[u] if seen[u] == stamp else np.inf


@_jit
def _store_landmark(g, seen, stamp, lm, n_lm, k, nearest):  # noqa: PLR0917  # pragma: no cover
    """Copy a Dijkstra result into landmark column ``k``; keep ``nearest`` = min over landmarks."""
    for u in range(g.shape[0]):
        d = g[u] if seen[u] == stamp else np.inf
        lm[u * n_lm + k] = d
        nearest[u] = min(nearest[u], d)
