"""Unknown-map mode of Henrich & Graf (lecture 2.4): readings per cell, revised marks, final check."""
import numpy as np
import pytest

from rki_mobile.core.coverage import henrich_graf as hg
from rki_mobile.core.coverage.grid import DIRS, FREE, build_grid, reachable
from rki_mobile.core.coverage.metrics import evaluate
from rki_mobile.core.errors import InvalidInput
from rki_mobile.core.planning.polygon_map import PolygonMap

R, S = 0.25, 0.5


def rect(w, h):
    return [(0, 0), (w, 0), (w, h), (0, h)]


def grid_of(w, h, obstacles=(), margin=0.0):
    return build_grid(PolygonMap.create((0, 0, w, h), obstacles), rect(w, h), S, R, margin=margin)


def truthful(truth, cell):
    """(blocked, free) neighbours of ``cell`` on the true grid."""
    blocked, free = [], []
    for dy, dx in DIRS:
        t = (cell[0] + dy, cell[1] + dx)
        if truth.inside(t):
            (blocked if truth.state[t] != FREE else free).append(t)
    return blocked, free


def lying_once(truth, liar_cell, readings=True):
    """A sensor that reports ``liar_cell`` blocked in the first reading that sees it, then tells the truth."""
    told = {"lied": False}

    def sense(cell, heading):
        blocked, free = truthful(truth, cell)
        if not told["lied"] and liar_cell in free:
            told["lied"] = True
            free.remove(liar_cell)
            blocked.append(liar_cell)
        return hg.SensorReading(tuple(blocked), tuple(free)) if readings else blocked
    return sense


def test_a_free_cell_first_read_blocked_is_revised_and_covered():
    """One false blocked reading is outvoted by later free readings; the cell is covered in the end."""
    truth = grid_of(3.0, 2.5)
    x = (0, 1)  # the first cell to the right of the start: read blocked from the start cell
    p = hg.plan(truth, (0.25, 0.25), sensor=lying_once(truth, x))
    assert p.covered[x] and not p.memory_blocked[x]
    assert p.stats["revised_free"] >= 1
    assert evaluate(p, reachable(truth, (0, 0))).coverage == 1.0


def test_a_plain_list_sensor_keeps_its_false_mark():
    """The original contract (a list of blocked cells) is final: the same lie loses the cell."""
    truth = grid_of(3.0, 2.5)
    x = (0, 1)
    p = hg.plan(truth, (0.25, 0.25), sensor=lying_once(truth, x, readings=False))
    assert not p.covered[x] and p.memory_blocked[x]
    assert p.stats["revised_free"] == 0


def test_final_check_revisits_a_cell_that_gave_no_verdict():
    """A cell read blocked once and never judged again is looked at from another neighbour at the end."""
    truth = grid_of(2.0, 2.0)
    x = (0, 3)
    state = {"lied": False, "seen": set()}

    def sense(cell, heading):
        blocked, free = truthful(truth, cell)
        again = cell in state["seen"]
        state["seen"].add(cell)
        if x in free:
            free.remove(x)
            if not state["lied"]:
                state["lied"] = True
                blocked.append(x)
            elif again:
                free.append(x)   # only a second look from a cell judges x (e.g. a narrow field of view)
        return hg.SensorReading(tuple(blocked), tuple(free))
    p = hg.plan(truth, (0.25, 0.25), sensor=sense)
    assert p.covered[x]
    assert p.stats["verify_trips"] >= 1 and "verify" in p.moves
    state.update(lied=False, seen=set())
    q = hg.plan(truth, (0.25, 0.25), sensor=sense, verify=False)
    assert not q.covered[x] and q.stats["verify_trips"] == 0


def test_robot_never_enters_a_cell_its_current_reading_calls_blocked():
    """A reading from the current cell vetoes entering a cell even when older readings outvote it."""
    truth = grid_of(2.5, 1.5)  # 3 x 5 cells; the spiral covers the middle row last
    y, x = (1, 1), (1, 2)

    def sense(lie):
        def f(cell, heading):
            blocked, free = truthful(truth, cell)
            if lie and cell == y:       # only the cell right before x calls it blocked
                free.remove(x)
                blocked.append(x)
            return hg.SensorReading(tuple(blocked), tuple(free))
        return f
    honest = [tuple(c) for c in hg.plan(truth, (0.25, 0.25), heading=0, sensor=sense(False)).cells]
    assert any(a == y and b == x for a, b in zip(honest[:-1], honest[1:]))  # without the lie: y -> x
    p = hg.plan(truth, (0.25, 0.25), heading=0, sensor=sense(True))
    cells = [tuple(c) for c in p.cells]
    assert not any(a == y and b == x for a, b in zip(cells[:-1], cells[1:]))
    assert p.covered[x] and not p.memory_blocked[x]  # x was free by majority and is entered from elsewhere


def _cast(m, x, y, angles):
    """Exact ranges from (x, y) to the segments of a map."""
    s = m.segments
    ux, uy = np.cos(angles)[:, None], np.sin(angles)[:, None]
    ex, ey = (s[:, 2] - s[:, 0])[None, :], (s[:, 3] - s[:, 1])[None, :]
    wx, wy = (s[:, 0] - x)[None, :], (s[:, 1] - y)[None, :]
    den = ux * ey - uy * ex
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (wx * ey - wy * ex) / den
        u = (wx * uy - wy * ux) / den
    ok = (np.abs(den) > 1e-12) & (t > 1e-9) & (u >= -1e-12) & (u <= 1 + 1e-12)
    return np.where(ok, t, np.inf).min(axis=1)


ANGLES = np.radians(np.arange(360.0))


def test_scan_reading_needs_two_beams_for_a_blocked_mark():
    """One range 5 cm short on the far face of a wall cell blocks it with min_hits=1, not with 2 (then free)."""
    m = PolygonMap.create((0, 0, 3, 1.5))
    g = build_grid(m, rect(3, 1.5), S, R)
    r = _cast(m, 0.75, 0.75, ANGLES)
    k = 190  # 190 deg: ends on the west wall, the far face of cell (1, 0)
    r[k] -= 0.05
    one = hg.scan_reading(g, (1, 1), (0.75, 0.75), ANGLES, r, min_hits=1)
    two = hg.scan_reading(g, (1, 1), (0.75, 0.75), ANGLES, r, min_hits=2)
    assert (1, 0) in one.blocked
    assert (1, 0) in two.free and (1, 0) not in two.blocked
    assert hg.blocked_cells_from_scan(g, (1, 1), (0.75, 0.75), ANGLES, r) == list(one.blocked)


def test_scan_reading_diagonal_behind_a_blocked_side_cell_gets_no_verdict():
    """An obstacle filling a side cell up to the common corner does not block the free diagonal cell."""
    box = [(0.5, 0.0), (1.0, 0.0), (1.0, 0.5), (0.5, 0.5)]  # fills cell (0, 1)
    m = PolygonMap.create((0, 0, 3, 1.5), [box])
    g = build_grid(PolygonMap.create((0, 0, 3, 1.5)), rect(3, 1.5), S, R)
    rng = np.random.default_rng(4)
    r = _cast(m, 0.75, 0.75, ANGLES) + 0.01 * rng.standard_normal(len(ANGLES))
    rd = hg.scan_reading(g, (1, 1), (0.75, 0.75), ANGLES, r)
    assert (0, 1) in rd.blocked                                 # the side cell with the box
    assert (0, 2) not in rd.blocked and (0, 2) not in rd.free   # the diagonal: hidden corner, no verdict
    assert (1, 2) in rd.free and (0, 0) not in rd.free          # (0, 0) is the other diagonal behind the box


def test_scan_reading_rejects_bad_parameters():
    g = grid_of(1.5, 1.5)
    with pytest.raises(InvalidInput, match="min_hits"):
        hg.scan_reading(g, (1, 1), (0.75, 0.75), ANGLES, np.ones(360), min_hits=0)
    with pytest.raises(InvalidInput, match="differ"):
        hg.scan_reading(g, (1, 1), (0.75, 0.75), ANGLES, np.ones(10))
    with pytest.raises(InvalidInput, match="confirm"):
        hg.plan(g, (0.25, 0.25), confirm=0)


def test_noisy_laser_covers_every_reachable_cell_and_enters_no_blocked_one():
    """With range noise the scan sensor (min_hits 2, readings weighed) covers the room around two boxes."""
    obst = [[(1.2, 1.1), (2.3, 1.1), (2.3, 1.7), (1.2, 1.7)], [(3.0, 0.0), (3.4, 0.0), (3.4, 0.9), (3.0, 0.9)]]
    m = PolygonMap.create((0, 0, 5, 3), obst)
    truth = build_grid(m, rect(5, 3), S, R, margin=0.03)
    prior = build_grid(PolygonMap.create((0, 0, 5, 3)), rect(5, 3), S, R, margin=0.03)
    rng = np.random.default_rng(7)

    def take_scan(x, y, heading):
        return ANGLES, _cast(m, x, y, ANGLES) + 0.01 * rng.standard_normal(len(ANGLES))
    p = hg.plan(prior, (0.25, 0.25), sensor=hg.scan_sensor(prior, take_scan))
    assert evaluate(p, reachable(truth, (0, 0))).coverage == 1.0
    assert not np.any(p.covered & (truth.state != FREE))
    assert p.stats["readings_blocked"].shape == prior.shape
