"""Boustrophedon sweep on the footprint grid: the baseline for Henrich & Graf (lecture 2.4).

Not a lecture algorithm: the classic back-and-forth ("ox-turning") sweep on the
same grid and move rule as :mod:`.henrich_graf`, to compare against.

1. Runs: in each column the maximal vertical runs of FREE cells reachable from the start.
2. Sweep blocks: runs of neighbouring columns whose y-ranges overlap are joined
   while the overlap is one-to-one (a run meets exactly one run in the next
   column and that one exactly one back), as in a boustrophedon cell
   decomposition; where an obstacle splits or merges runs a new block begins.
3. Order: from the current cell, the block whose corner entry (first or last
   column, bottom or top end) is nearest by wavefront steps is swept next; a
   shortest 8-neighbour path ("connect") leads there. A block is swept column by
   column, each run from the end nearer to the robot, alternating up and down;
   consecutive runs are joined by one step if adjacent, else by a shortest path.
"""
from __future__ import annotations

from typing import Sequence

import numpy as np

from rki_mobile.core.coverage.grid import DIRS, Cell, CoverageGrid, bfs_distances, bfs_path, move_allowed, reachable
from rki_mobile.core.coverage.henrich_graf import CoveragePlan, Escape

__all__ = ["column_runs", "sweep_blocks", "plan"]

Run = tuple[int, int, int]  # (ix, iy_low, iy_high), inclusive


def column_runs(mask: np.ndarray) -> list[Run]:
    """Maximal vertical runs of True cells per column.

    Args:
        mask: Shape (ny, nx).

    Returns:
        Runs (ix, iy_low, iy_high) with inclusive ends, by column then height.
    """
    ny, nx = mask.shape
    runs: list[Run] = []
    for ix in range(nx):
        iy = 0
        while iy < ny:
            if mask[iy, ix]:
                j = iy
                while j + 1 < ny and mask[j + 1, ix]:
                    j += 1
                runs.append((ix, iy, j))
                iy = j + 1
            else:
                iy += 1
    return runs


def sweep_blocks(mask: np.ndarray) -> list[list[Run]]:
    """Group the column runs into sweep blocks (one run per column, consecutive columns).

    Args:
        mask: Cells to cover, shape (ny, nx).

    Returns:
        Blocks, each a list of runs in increasing column order.
    """
    runs = column_runs(mask)
    by_col: dict[int, list[int]] = {}
    for k, (ix, _, _) in enumerate(runs):
        by_col.setdefault(ix, []).append(k)

    def overlaps(a: Run, b: Run) -> bool:
        return a[1] <= b[2] and b[1] <= a[2]

    nxt: dict[int, int] = {}
    for k, a in enumerate(runs):
        right = [j for j in by_col.get(a[0] + 1, []) if overlaps(a, runs[j])]
        if len(right) == 1:
            back = [i for i in by_col.get(a[0], []) if overlaps(runs[i], runs[right[0]])]
            if len(back) == 1:
                nxt[k] = right[0]
    has_prev = set(nxt.values())
    blocks = []
    for k in range(len(runs)):
        if k in has_prev:
            continue
        chain = [runs[k]]
        while k in nxt:
            k = nxt[k]
            chain.append(runs[k])
        blocks.append(chain)
    return blocks


def plan(grid: CoverageGrid, start: Sequence[float]) -> CoveragePlan:
    """Sweep every reachable FREE cell block by block (the baseline, see the module docstring).

    Args:
        grid: The footprint grid (fully known).
        start: Start point (x, y) [m].

    Returns:
        The plan; moves are "sweep" or "connect"; each connection between blocks is
        listed in ``escapes`` (method "connect"); unreachable FREE cells in ``unreachable``.

    Raises:
        StartCellBlocked: The start lies in a BLOCKED or OUTSIDE cell.
    """
    cur = grid.start_cell(start)
    passable = grid.free
    reach = reachable(grid, cur)
    blocks = sweep_blocks(reach)
    done = [False] * len(blocks)
    covered = np.zeros(grid.shape, dtype=bool)
    covered[cur] = True
    cells: list[Cell] = [cur]
    moves: list[str] = []
    links: list[Escape] = []

    def walk(path: list[Cell], kind: str) -> None:
        for c in path[1:]:
            cells.append(c)
            moves.append(kind)
            covered[c] = True

    def goto(target: Cell, kind: str) -> None:
        c0 = cells[-1]
        if c0 == target:
            return
        dy, dx = target[0] - c0[0], target[1] - c0[1]
        if max(abs(dy), abs(dx)) == 1 and move_allowed(passable, c0, DIRS.index((dy, dx))):
            walk([c0, target], kind)
            return
        goal = np.zeros(grid.shape, dtype=bool)
        goal[target] = True
        path = bfs_path(passable, c0, goal)
        assert path is not None, "a cell of a reachable block is reachable"
        walk(path, kind)

    while not all(done):
        dist = bfs_distances(passable, [cells[-1]])
        best = None
        for b, blk in enumerate(blocks):
            if done[b]:
                continue
            for end in (0, -1):
                ix, lo, hi = blk[end]
                for iy in (lo, hi):
                    key = (int(dist[iy, ix]), b, end, iy)
                    if best is None or key < best:
                        best = key
        assert best is not None
        _, b, end, iy = best
        blk = blocks[b] if end == 0 else blocks[b][::-1]
        begin = len(cells) - 1
        entry = (iy, blk[0][0])
        if entry != cells[-1]:
            goto(entry, "connect")
            links.append(Escape(begin, len(cells) - 1, entry, "connect", 0))
        for ix, lo, hi in blk:
            here = cells[-1]
            up = abs(here[0] - lo) <= abs(here[0] - hi)
            first, last = ((lo, ix), (hi, ix)) if up else ((hi, ix), (lo, ix))
            goto(first, "connect")
            step = 1 if up else -1
            walk([(y, ix) for y in range(first[0], last[0] + step, step)], "sweep")
        done[b] = True
    arr = np.array(cells, dtype=np.int64).reshape(-1, 2)
    unreached = np.argwhere(grid.free & ~reach)
    return CoveragePlan(grid=grid, cells=arr, points=grid.centres(arr), moves=tuple(moves), escapes=tuple(links),
                        covered=covered, memory_blocked=~grid.free, unreachable=unreached, discovered=0,
                        mode="boustrophedon", stats={"blocks": len(blocks)})
