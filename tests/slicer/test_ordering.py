"""Nearest-neighbour order and seams."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from hypothesis import given
from hypothesis import strategies as st

from ipmcfab.slicer import ordering
from ipmcfab.slicer.ordering import order_group, order_islands, place_seam
from ipmcfab.slicer.paths import ExtrusionPath


def _line(y: float) -> ExtrusionPath:
    return ExtrusionPath(np.array([[0.0, y], [10.0, y]]), np.array([0.45]), "solid_infill")


def test_parallel_lines_come_out_as_a_zigzag() -> None:
    lines = [_line(y) for y in (3.0, 0.0, 2.0, 1.0)]
    ordered, end = order_group(lines, np.array([0.0, -1.0]), "rear")
    assert [p.start[1] for p in ordered] == [0.0, 1.0, 2.0, 3.0]
    assert [p.start[0] for p in ordered] == [0.0, 10.0, 0.0, 10.0]  # reversed every other
    assert np.allclose(end, [0.0, 3.0])


def test_rear_seam_is_the_highest_vertex_and_nearest_is_nearest() -> None:
    ring = np.array([[0, 0], [4, 0], [4, 3], [0, 3.5], [0, 0]], float)
    loop = ExtrusionPath(ring, np.full(4, 0.45), "external_perimeter", closed=True)
    rear = place_seam(loop, np.array([4.0, 0.0]), "rear")
    assert np.allclose(rear.start, [0, 3.5]) and np.allclose(rear.end, [0, 3.5])
    near = place_seam(loop, np.array([4.1, 0.1]), "nearest")
    assert np.allclose(near.start, [4, 0])
    assert near.lengths_mm.sum() == loop.lengths_mm.sum()


def test_islands_are_visited_nearest_first() -> None:
    islands = [shapely.box(20, 0, 21, 1), shapely.box(0, 0, 1, 1), shapely.box(10, 0, 11, 1)]
    assert order_islands(islands, np.array([-1.0, 0.0])) == [1, 2, 0]


def test_a_tie_is_won_by_the_earlier_path_whatever_the_noise() -> None:
    # Two lines whose near ends are equally far from the nozzle, one of them nudged by the
    # 1e-13 mm noise that geometry operations leave: the earlier line wins either way.
    for nudge in (-1e-13, 0.0, 1e-13):
        first = _line(1.0)
        second = ExtrusionPath(
            np.array([[0.0, -1.0 + nudge], [10.0, -1.0]]), np.array([0.45]), "solid_infill"
        )
        ordered, _ = order_group([first, second], np.array([0.0, 0.0]), "rear")
        assert ordered[0] is first, nudge


# --- The fast order_group against a plain reference --------------------------------------------
#
# The reference is the straightforward form of the rule: at each step, the rounded squared
# distance from the nozzle to every remaining entry (every path's start, or a loop's centre,
# then every open path's end), one numpy call each, the lowest index winning a tie.


def _reference_order(
    paths: list[ExtrusionPath], position: np.ndarray, seam: str
) -> tuple[list[ExtrusionPath], np.ndarray, int]:
    """Ordered paths, end position and how many choices were ties (a shared minimum)."""
    n = len(paths)
    pos = np.asarray(position, dtype=float)
    entry = np.full((2 * n, 2), np.inf)
    for i, p in enumerate(paths):
        entry[i] = p.points[:-1].mean(axis=0) if p.closed else p.points[0]
        if not p.closed:
            entry[n + i] = p.points[-1]
    out, ties = [], 0
    for _ in range(n):
        d = np.round(np.sum((entry - pos) ** 2, axis=1), 9)
        k = int(np.argmin(d))
        ties += int(np.count_nonzero(d == d[k]) > 1)
        path = paths[k % n]
        if k >= n:
            path = path.reversed()
        elif path.closed:
            path = place_seam(path, pos, seam)  # type: ignore[arg-type]
        entry[k % n] = entry[n + k % n] = np.inf
        out.append(path)
        pos = path.end
    return out, pos, ties


#: Coordinate noise: none, the 1e-13 mm of geometry operations, and offsets that move a
#: squared distance of about 1 mm^2 across a 1e-9 mm^2 rounding step.
_NUDGES = np.array([0.0, 0.0, 0.0, 1e-13, -1e-13, 3e-11, -2.5e-10, 2.5e-10, 4e-10])


def _random_group(
    rng: np.random.Generator, n: int, closed_share: float, extent: int = 8
) -> list[ExtrusionPath]:
    """Paths on a 0.5 mm grid (many exact ties), some nudged (near-ties), open and closed.

    Points lie within ``extent`` grid steps of the origin; a small extent for many paths
    makes duplicated points.
    """
    paths = []
    for _ in range(n):
        if rng.random() < closed_share:
            corner = rng.integers(-extent + 2, extent - 2, 2) * 0.5
            size = rng.integers(1, 4) * 0.5
            ring = corner + np.array([[0, 0], [size, 0], [size, size], [0, size]], float)
            ring = ring + rng.choice(_NUDGES, ring.shape)
            pts = np.vstack([ring, ring[:1]])
            paths.append(ExtrusionPath(pts, rng.uniform(0.3, 0.6, 4), "perimeter", True))
        else:
            k = int(rng.integers(2, 5))
            pts = rng.integers(-extent, extent, (k, 2)) * 0.5 + rng.choice(_NUDGES, (k, 2))
            if np.all(pts[0] == pts[-1]):
                pts[-1, 0] += 0.5
            paths.append(ExtrusionPath(pts, rng.uniform(0.3, 0.6, k - 1), "solid_infill"))
    return paths


def _same_paths(a: list[ExtrusionPath], b: list[ExtrusionPath]) -> bool:
    return len(a) == len(b) and all(
        p.role == q.role
        and p.closed == q.closed
        and p.points.tobytes() == q.points.tobytes()
        and p.widths.tobytes() == q.widths.tobytes()
        for p, q in zip(a, b, strict=True)
    )


@pytest.mark.parametrize("matrix_max", [ordering.MATRIX_MAX, 0])
@pytest.mark.parametrize("seam", ["rear", "nearest"])
def test_order_group_matches_the_reference_on_ties_and_near_ties(
    monkeypatch: pytest.MonkeyPatch, seam: str, matrix_max: int
) -> None:
    # matrix_max 0: every row of distances computed as the nozzle moves, as for a big group
    monkeypatch.setattr(ordering, "MATRIX_MAX", matrix_max)
    rng = np.random.default_rng(15)
    ties = 0
    sizes = [1, 1, 1, 2, 2, 3, 5, 8, 13, 30, 60] * 6 + [150]  # 150 paths: > MATRIX_MAX entries
    for n in sizes:
        group = _random_group(rng, n, closed_share=float(rng.choice([0.0, 0.3, 1.0])))
        start = rng.integers(-8, 8, 2) * 0.5 + rng.choice(_NUDGES, 2)
        want, want_end, tied = _reference_order(group, start, seam)
        got, got_end = order_group(group, start, seam)  # type: ignore[arg-type]
        assert _same_paths(got, want), (n, seam)
        assert got_end.tobytes() == want_end.tobytes()
        ties += tied
    # one line, both ends (nearly) as far from the nozzle: the start wins a tie
    for _ in range(200):
        a, y = rng.integers(1, 6, 2) * 0.5
        ends = np.array([[-a, y], [a, y]]) + rng.choice(_NUDGES, (2, 2))
        line = ExtrusionPath(ends, np.array([0.45]), "gap_fill")
        start = rng.choice(_NUDGES, 2)
        want, want_end, tied = _reference_order([line], start, seam)
        got, got_end = order_group([line], start, seam)  # type: ignore[arg-type]
        assert _same_paths(got, want) and got_end.tobytes() == want_end.tobytes()
        ties += tied
    assert ties > 100  # the grid does make ties: the rule for them is what is tested


def _brute_force_near(entries: np.ndarray, i: int) -> tuple[np.ndarray, np.ndarray]:
    """Every other candidate, nearest to candidate ``i`` first (rounded squared distance, then
    index), and those rounded distances: the plain definition."""
    d = np.round(np.sum((entries - entries[i]) ** 2, axis=1), 9)
    others = np.delete(np.arange(len(entries)), i)
    order = others[np.lexsort((others, d[others]))]
    return order, d[order]


@pytest.mark.parametrize("near_count", [2, 4, 16])
def test_near_lists_are_the_brute_force_order_cut_at_a_strict_gap(
    monkeypatch: pytest.MonkeyPatch, near_count: int
) -> None:
    # Each list must be the start of the plain nearest-first order, and every candidate left
    # out strictly farther (rounded) than the last one listed: only then is a list's first
    # live candidate the nearest live one of the whole group.
    monkeypatch.setattr(ordering, "NEAR_COUNT", near_count)
    rng = np.random.default_rng(near_count)
    listed_in_all = tied_in_lists = 0
    for extent, c in ((6, 300), (12, 400), (40, 500)):
        entries = rng.integers(-extent, extent, (c, 2)) * 0.5 + rng.choice(_NUDGES, (c, 2))
        lists = ordering._near_lists(entries)
        assert lists is not None
        near, off = lists
        for i in range(c):
            listed = near[off[i] : off[i + 1]]
            order, d = _brute_force_near(entries, i)
            assert listed == order[: len(listed)].tolist(), (extent, i)
            if 0 < len(listed) < c - 1:
                assert d[len(listed)] > d[len(listed) - 1], (extent, i)
            listed_in_all += len(listed)
            tied_in_lists += int(np.count_nonzero(np.diff(d[: len(listed)]) == 0))
    # not vacuous: the lists hold candidates, and ties that only the index breaks
    assert listed_in_all > 1200 and tied_in_lists > 100


def test_near_lists_refuse_coordinates_they_cannot_order() -> None:
    entries = np.array([[0.0, 0.0], [1.0, 0.0], [np.nan, 1.0], [2.0, 2.0]])
    assert ordering._near_lists(entries) is None
    far = np.array([[0.0, 0.0], [1e12, 0.0], [2e12, 1.0], [0.0, 3e12], [5.0, 5.0], [1e12, 1e12]])
    assert ordering._near_lists(far) is None  # squared distances beyond the sort key


def _zigzag_group(rng: np.random.Generator, n: int) -> list[ExtrusionPath]:
    """Infill-like: n parallel lines 0.5 mm apart in shuffled order, some duplicated, their
    ends on a grid (exact ties everywhere) with a share nudged by noise."""
    rows = np.arange(n - n // 10)
    ys = rng.permutation(np.concatenate([rows, rng.choice(rows, n // 10)])) * 0.5
    paths = []
    for y in ys:
        ends = np.array([[0.0, y], [10.0 + 0.5 * rng.integers(0, 3), y]])
        ends = ends + rng.choice(_NUDGES, (2, 2))
        if rng.random() < 0.5:
            ends = ends[::-1].copy()
        paths.append(ExtrusionPath(ends, np.array([0.45]), "solid_infill"))
    return paths


@pytest.mark.parametrize("seam", ["rear", "nearest"])
def test_big_groups_match_the_reference(seam: str) -> None:
    # more than MATRIX_MAX candidates: the near lists run, as in a big part's infill
    rng = np.random.default_rng(151)
    ties = 0
    groups = [_zigzag_group(rng, n) for n in (130, 260)]
    groups += [_random_group(rng, n, 0.0, extent) for n, extent in ((150, 6), (200, 20))]
    groups += [_random_group(rng, 180, 0.1, 30)]
    for group in groups:
        assert 2 * len(group) > ordering.MATRIX_MAX
        start = rng.integers(-8, 8, 2) * 0.5 + rng.choice(_NUDGES, 2)
        want, want_end, tied = _reference_order(group, start, seam)
        got, got_end = order_group(group, start, seam)  # type: ignore[arg-type]
        assert _same_paths(got, want), (len(group), seam)
        assert got_end.tobytes() == want_end.tobytes()
        ties += tied
    assert ties > 50


#: a point of the 0.5 mm grid and the index of its nudge in _NUDGES
_GRID_POINT = st.tuples(st.integers(-6, 6), st.integers(-6, 6), st.integers(0, len(_NUDGES) - 1))


@given(
    lines=st.lists(st.tuples(_GRID_POINT, _GRID_POINT), min_size=2, max_size=40),
    loops=st.lists(_GRID_POINT, max_size=3),
    start=_GRID_POINT,
    near_count=st.sampled_from([1, 2, 4, 8]),
)
def test_near_lists_order_as_the_reference_property(
    lines: list[tuple[tuple[int, int, int], tuple[int, int, int]]],
    loops: list[tuple[int, int, int]],
    start: tuple[int, int, int],
    near_count: int,
) -> None:
    # small groups forced through the near lists (MATRIX_MAX 0), on a 0.5 mm grid with noise:
    # duplicated points, exact ties and near-ties at every step
    def point(p: tuple[int, int, int]) -> np.ndarray:
        return np.array([p[0] * 0.5 + _NUDGES[p[2]], p[1] * 0.5 - _NUDGES[p[2]]])

    group = []
    for a, b in lines:
        pts = np.array([point(a), point(b)])
        if np.all(pts[0] == pts[1]):
            pts[1, 0] += 0.5
        group.append(ExtrusionPath(pts, np.array([0.45]), "solid_infill"))
    for corner in loops:
        ring = point(corner) + np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0, 0]], float)
        group.insert(len(group) // 2, ExtrusionPath(ring, np.full(4, 0.45), "perimeter", True))
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(ordering, "MATRIX_MAX", 0)
        patch.setattr(ordering, "NEAR_COUNT", near_count)
        got, got_end = order_group(group, point(start), "nearest")
    want, want_end, _ = _reference_order(group, point(start), "nearest")
    assert _same_paths(got, want)
    assert got_end.tobytes() == want_end.tobytes()


def test_rounding_in_plain_floats_is_numpys() -> None:
    rng = np.random.default_rng(3)
    values = np.concatenate(
        [
            rng.uniform(0, 1, 2000) * 10.0 ** rng.integers(-12, 7, 2000),
            (rng.integers(0, 10**6, 2000) + 0.5) / 1e9,  # halfway cases, ties to even
            np.nextafter((np.arange(1000) + 0.5) / 1e9, 1.0),
            [0.0, 1e-9, 5e-10, 1.5e-9, 2.5e-9, 4.5e15, 1e300],
        ]
    )
    with np.errstate(over="ignore"):
        want = np.round(values, ordering.DISTANCE_DECIMALS)
    got = np.array([ordering._rounded(float(v)) for v in values])
    assert got.tobytes() == want.tobytes()


def _reference_islands(islands: list[shapely.Polygon], position: np.ndarray) -> list[int]:
    centre = [p.representative_point() for p in islands]
    remaining = list(range(len(islands)))
    order: list[int] = []
    pos = shapely.Point(position)
    while remaining:
        k = remaining.pop(int(np.argmin([islands[i].distance(pos) for i in remaining])))
        order.append(k)
        pos = centre[k]
    return order


def test_order_islands_matches_the_reference() -> None:
    rng = np.random.default_rng(5)
    for m in (1, 2, 3, 7, 12):
        for _ in range(5):
            corners = rng.integers(0, 10, (m, 2)) * 3.0  # equal gaps: ties between islands
            islands = [shapely.box(x, y, x + 2.0, y + 1.0) for x, y in corners]
            start = rng.integers(-2, 32, 2) * 1.0
            assert order_islands(islands, start) == _reference_islands(islands, start)


@pytest.mark.parametrize("seed", range(6))
def test_grid_pairs_hold_every_pair_within_the_radius_once(seed: int) -> None:
    rng = np.random.default_rng(seed)
    c = int(rng.integers(50, 400))
    points = rng.uniform(-20, 20, (c, 2))
    points[: c // 5] = points[c // 5 : 2 * (c // 5)] + rng.choice(_NUDGES, (c // 5, 2))  # heaps
    radius = float(rng.choice([1e-12, 0.3, 1.0, 2.5]))
    pairs = ordering._pairs_within(points, radius)
    if pairs is None:  # refused only when heaped too densely for lists to pay
        assert radius >= 2.5
        return
    first, second = np.minimum(*pairs), np.maximum(*pairs)
    assert (first < second).all()  # no point paired with itself
    found = set(zip(first.tolist(), second.tolist(), strict=True))
    assert len(found) == len(first)  # each pair once, in one direction
    d = np.hypot(*(points[:, None, :] - points[None, :, :]).transpose(2, 0, 1))
    i, j = np.nonzero(np.triu(d <= radius, k=1))
    assert set(zip(i.tolist(), j.tolist(), strict=True)) <= found
