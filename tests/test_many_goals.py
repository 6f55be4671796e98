"""The numpy-over-goals fast paths (from ``VECTOR_MIN_GOALS`` goals) against the plain loops.

Every per-step kernel has two forms, chosen by the number of goals; these tests force the
plain-float form on the same inputs (by raising the threshold) and require the same numbers.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from boir.errors import DataError
from boir.filters import bayes, models
from boir.geometry import fields, observe
from boir.geometry.fields import GoalFields
from boir.geometry.grid import CostmapParams, OccupancyGrid
from boir.geometry.observe import Observer
from boir.stream import StreamingRecognizer
from boir.trial import VECTOR_MIN_GOALS, Goal

N_GOALS = VECTOR_MIN_GOALS + 8
NEVER = 10**9


def _room() -> tuple[OccupancyGrid, list[Goal]]:
    occ = np.zeros((40, 60), dtype=np.int8)
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = 100
    occ[10:30, 25:28] = 100  # a wall to go around
    occ[30:36, 45:50] = 100
    grid = OccupancyGrid(occ, 0.1)
    rng = np.random.default_rng(5)
    goals: list[Goal] = []
    while len(goals) < N_GOALS:
        r, c = rng.integers(2, 38), rng.integers(2, 58)
        if occ[max(r - 2, 0) : r + 3, max(c - 2, 0) : c + 3].any():
            continue
        goals.append(Goal(f"g{len(goals)}", (c + 0.3) * 0.1, (r + 0.6) * 0.1))
    return grid, goals


@pytest.fixture(scope="module")
def room_fields() -> GoalFields:
    grid, goals = _room()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return GoalFields.build(
            grid, goals, CostmapParams(inscribed_radius=0.1, inflation_radius=0.3)
        )


def _poses(count: int, seed: int) -> list[tuple[float, float, float]]:
    rng = np.random.default_rng(seed)
    # across the whole map and a little beyond (off-map poses, poses in and next to walls)
    xs = rng.uniform(-0.2, 6.2, count)
    ys = rng.uniform(-0.2, 4.2, count)
    yaws = rng.uniform(-math.pi, math.pi, count)
    return list(zip(xs.tolist(), ys.tolist(), yaws.tolist(), strict=True))


def test_path_m_vector_form_equals_the_loop(room_fields: GoalFields) -> None:
    assert room_fields.vectorised
    loop = GoalFields.__new__(GoalFields)
    loop.__dict__.update(room_fields.__dict__)
    loop.vectorised = False
    edge = 0
    for x, y, _ in _poses(400, 1):
        want = loop.path_m(x, y)
        got = room_fields.path_m_array(x, y)
        assert room_fields.path_m(x, y) == pytest.approx(want, rel=1e-12, abs=1e-12)
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)
        # within half a cell of the map's edge, some corners are the inf padding: renormalised
        near_edge = min(x, y) < 0.05 or x > 5.95 or y > 3.95
        edge += int(near_edge and bool(np.isfinite(got).all()) and min(x, y) > -0.05)
    assert edge > 0


def test_observer_values_vector_form_equals_the_loop(room_fields: GoalFields) -> None:
    fast = Observer(fields=room_fields)
    slow = Observer(fields=room_fields)
    slow.vectorised = False
    slow_fields = GoalFields.__new__(GoalFields)
    slow_fields.__dict__.update(room_fields.__dict__)
    slow_fields.vectorised = False
    slow.fields = slow_fields
    assert fast.vectorised
    for x, y, yaw in _poses(300, 2):
        got = fast.values(x, y, yaw)
        want = slow.values(x, y, yaw)
        assert all(isinstance(v, np.ndarray) for v in got)
        for g, w in zip(got, want, strict=True):
            np.testing.assert_allclose(g, w, rtol=1e-12, atol=1e-9)


def test_kernels_vector_form_equals_the_loop(monkeypatch: pytest.MonkeyPatch) -> None:
    rng = np.random.default_rng(3)
    n = N_GOALS
    prior = np.log(rng.dirichlet(np.ones(n)))
    prior[3] = -math.inf
    angle = rng.uniform(0, 180, n)
    path = rng.uniform(0, 20, n)
    path[5] = math.inf
    euclid = rng.uniform(0, 15, n)
    term = rng.uniform(0, 180, n)
    action = np.log(rng.dirichlet(np.ones(n)))

    def run() -> list[np.ndarray]:
        lik = models.boir_log_likelihood_values(
            angle, path, weight_angle=0.6, weight_path=0.4, angle_max_deg=180.0, path_max_m=25.0
        )
        out = [
            np.asarray(lik),
            np.asarray(models.distance_log_likelihood_values(euclid, rate_per_m=5.5)),
            np.asarray(models.ecf_log_confidence_values(euclid, term, heading_gain=10.0)),
            np.asarray(
                models.ecf_geometric_log_confidence_values(euclid, angle, heading_gain=10.0)
            ),
            np.asarray(bayes.predict_sticky(prior, 0.2)),
            np.asarray(bayes.log_normalize_values(lik)),
        ]
        for act in (None, action):
            post, updated = bayes.sticky_filter_step(prior, 0.2, lik, act)
            assert updated
            out.append(np.asarray(post))
        return out

    fast = run()
    for module in (bayes, models):
        monkeypatch.setattr(module, "VECTOR_MIN_GOALS", NEVER)
    slow = run()
    for f, s in zip(fast, slow, strict=True):
        np.testing.assert_allclose(f, s, rtol=1e-12, atol=1e-12)
    assert math.isclose(float(np.exp(fast[-1]).sum()), 1.0, rel_tol=1e-12)


def test_kernel_vector_form_rejects_nan_like_the_loop() -> None:
    lik = np.zeros(N_GOALS)
    lik[2] = math.nan
    with pytest.raises(DataError, match="NaN"):
        bayes.sticky_filter_step(np.full(N_GOALS, -math.log(N_GOALS)), 0.2, lik)
    dead = np.full(N_GOALS, -math.inf)
    prior = np.full(N_GOALS, -math.log(N_GOALS))
    post, updated = bayes.sticky_filter_step(prior, 0.2, dead)
    assert not updated
    np.testing.assert_array_equal(np.asarray(post), prior)


@pytest.mark.parametrize("method", ["BOIR-AIRM", "BOIR", "RBII-1", "ECF"])
def test_streaming_many_goals_equals_the_loop(
    room_fields: GoalFields, method: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    def beliefs() -> np.ndarray:
        observer = Observer(fields=room_fields)
        stream = StreamingRecognizer(
            observer.step, observer.goals, method=method, observe_values=observer.values
        )
        out = []
        for k, (x, y, yaw) in enumerate(_poses(60, 4)):
            if k == 10:
                stream.click(observer.goals[4].name, 0.25 * k)
            out.append(stream.update(x, y, yaw, 0.25 * (k + 1)).probabilities)
        return np.array(out)

    fast = beliefs()
    for module in (bayes, models, fields, observe):
        monkeypatch.setattr(module, "VECTOR_MIN_GOALS", NEVER)
    slow = beliefs()
    np.testing.assert_allclose(fast, slow, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize(
    ("column", "index", "value"),
    [
        ("angle_deg", 3, 400.0),
        ("angle_deg", 0, -1.0),
        ("angle_deg", 7, math.nan),
        ("path_m", 5, -0.5),
        ("path_m", 2, math.nan),
        ("euclid_m", 1, math.inf),
        ("euclid_m", 4, math.nan),
        ("term_deg", 6, math.nan),
    ],
)
def test_step_check_on_arrays_refuses_what_the_list_form_refuses(
    column: str, index: int, value: float
) -> None:
    # The streaming update checks the observer's values; for many goals they are arrays, and
    # the array branch must refuse the same values with the same message as the plain lists.
    from boir.trial import check_step_values

    rng = np.random.default_rng(0)
    values = {
        "angle_deg": rng.uniform(0.0, 180.0, N_GOALS),
        "path_m": np.r_[rng.uniform(0.0, 9.0, N_GOALS - 1), math.inf],  # inf: unreachable
        "euclid_m": rng.uniform(0.0, 9.0, N_GOALS),
        "term_deg": rng.uniform(0.0, 180.0, N_GOALS),
    }
    check_step_values(*values.values())  # valid as arrays
    check_step_values(*(v.tolist() for v in values.values()))  # and as lists
    values[column][index] = value
    with pytest.raises(DataError) as as_lists:
        check_step_values(*(v.tolist() for v in values.values()))
    with pytest.raises(DataError) as as_arrays:
        check_step_values(*values.values())
    assert str(as_arrays.value) == str(as_lists.value)
