"""Energy, finite idle time, Markov commands and collision screening (docs/model.md)."""

import dataclasses
import itertools
import math

import numpy as np
import pytest
import sdfast
from hypothesis import given, settings
from hypothesis import strategies as st
from sdfast import reference as ref
from sdfast.costs import occurring_pairs

AIRCRAFT = {
    "weight": 40.0,
    "wing_area": 0.6,
    "air_density": 1.225,
    "cd0": 0.03,
    "span_efficiency": 0.9,
    "aspect_ratio": 8.0,
}


def example4(**changes):
    m = sdfast.load_mission(sdfast.__path__[0] + "/data/example4.toml")
    return dataclasses.replace(m, **changes)


# ---------------------------------------------------------------- power


@given(
    st.floats(0.5, 80.0),
    st.floats(1.0, 500.0),
    st.floats(0.05, 5.0),
    st.floats(0.5, 1.5),
    st.floats(0.005, 0.1),
    st.floats(0.6, 1.0),
    st.floats(2.0, 30.0),
    st.floats(0.0, 0.05),
)
def test_power_matches_the_drag_polar(v, w, s, rho, cd0, e, ar, cd0l):
    p = sdfast.power_required(
        [v, 2 * v], weight=w, wing_area=s, air_density=rho, cd0=cd0, span_efficiency=e, aspect_ratio=ar, cd0l=cd0l
    )
    expected = [ref.power(x, w, s, rho, cd0, e, ar, cd0l) for x in (v, 2 * v)]
    np.testing.assert_allclose(p, expected, rtol=1e-12)


@pytest.mark.parametrize("cd0l", [0.0, 0.02])
def test_minimum_power_speed_eq_5_6_and_5_7(cd0l):
    ac = sdfast.Aircraft(**AIRCRAFT, cd0l=cd0l)
    v = ac.min_power_speed()
    grid = np.linspace(0.3 * v, 3 * v, 4001)
    assert ac.power(v) <= ac.power(grid).min() * (1 + 1e-12)
    # Stationary: the derivative vanishes.
    h = 1e-4 * v
    assert abs((ac.power(v + h) - ac.power(v - h)) / (2 * h)) < 1e-6 * ac.power(v) / v
    if cd0l == 0.0:
        # Eq. 5.6, read as P_min = 4 sqrt(2) C_D0^(1/4) / (3 pi e AR)^(3/4) W sqrt((W/S)/rho).
        w, s, rho = AIRCRAFT["weight"], AIRCRAFT["wing_area"], AIRCRAFT["air_density"]
        k = 3 * math.pi * AIRCRAFT["span_efficiency"] * AIRCRAFT["aspect_ratio"]
        p_min = 4 * math.sqrt(2) * AIRCRAFT["cd0"] ** 0.25 / k**0.75 * w * math.sqrt(w / s / rho)
        assert float(ac.power(v)) == pytest.approx(p_min, rel=1e-12)


def test_power_is_vectorized_over_any_shape():
    ac = sdfast.Aircraft(**AIRCRAFT)
    v = np.linspace(5, 25, 12).reshape(3, 4)
    p = ac.power(v)
    assert p.shape == (3, 4)
    np.testing.assert_allclose(p.ravel(), ac.power(v.ravel()))


@pytest.mark.parametrize("key", [k for k in AIRCRAFT])
@pytest.mark.parametrize("value", [0.0, -1.0, math.nan, math.inf])
def test_power_rejects_non_positive_constants(key, value):
    with pytest.raises(ValueError, match=key):
        sdfast.power_required(10.0, **{**AIRCRAFT, key: value})


def test_power_errors():
    with pytest.raises(ValueError, match="cd0l"):
        sdfast.power_required(10.0, **AIRCRAFT, cd0l=-0.1)
    with pytest.raises(ValueError, match="speed"):
        sdfast.power_required([10.0, 0.0], **AIRCRAFT)
    with pytest.raises(TypeError, match="weight"):
        sdfast.Aircraft(**{**AIRCRAFT, "weight": "heavy"})


@given(st.floats(5.0, 500.0), st.floats(-1.0, 1.0), st.floats(0.0, 300.0))
def test_optimal_return_speed_beats_every_speed_that_arrives(dist, angle, idle):
    ac = sdfast.Aircraft(**AIRCRAFT)
    vl, vm = 5.0, 20.0
    d = dist * np.array([math.cos(angle * math.pi), math.sin(angle * math.pi)])
    v = float(sdfast.optimal_return_speed(d, leader_speed=vl, max_speed=vm, idle_time=idle, aircraft=ac))
    assert vl < v <= vm

    def idle_energy(speed):
        t = sdfast.move_time(d, leader_speed=vl, max_speed=speed)
        return float(ac.power(speed) * t + ac.power(vl) * (idle - t)), float(t)

    fastest = idle_energy(vm)[1]
    if fastest >= idle:
        assert v == vm
        return
    e, t = idle_energy(v)
    assert t <= idle * (1 + 1e-9)
    for speed in np.linspace(vl + 1e-3, vm, 400):
        e_s, t_s = idle_energy(speed)
        if t_s <= idle:
            assert e <= e_s + 1e-9 * abs(e_s) + 1e-9


# ---------------------------------------------------------------- finite idle time and energy


@st.composite
def small_missions(draw):
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    n, m = draw(st.integers(1, 3)), draw(st.integers(2, 3))
    slots = rng.uniform(-500, 500, (n, m, 2))
    commands = draw(st.lists(st.integers(1, m), min_size=1, max_size=4))
    vl = draw(st.floats(1.0, 8.0))
    vm = vl + draw(st.floats(2.0, 20.0))
    vr = draw(st.floats(vl + 0.5, vm)) if draw(st.booleans()) else None
    idle = draw(st.floats(0.0, 120.0))
    return sdfast.Mission(
        slots,
        vl,
        vm,
        tuple(commands),
        idle_time=idle,
        return_speed=vr,
        aircraft=sdfast.Aircraft(**AIRCRAFT),
        standby=draw(st.sampled_from(["distance", "time"])),
    )


@settings(max_examples=60)
@given(small_missions())
def test_idle_time_and_energy_against_a_step_by_step_brute_force(mission):
    sd = sdfast.standby_points(mission)
    idle = sdfast.evaluate_idle(mission)
    energy = sdfast.evaluate_energy(mission).uavs
    m = mission.n_formations
    vr = mission.max_speed if mission.return_speed is None else mission.return_speed
    for i in range(mission.n_uavs):
        rows = [
            ref.mission_flights(
                mission.slots[i],
                sd[i],
                s,
                seq,
                leader_speed=mission.leader_speed,
                max_speed=mission.max_speed,
                return_speed=vr,
                idle_time=mission.idle_time,
                power_of=lambda v: ref.power(v, **AIRCRAFT),
            )
            for s, seq in ref.scenarios(list(mission.commands), list(range(1, m + 1)))
        ]
        tp, t0 = np.array([r["tp"] for r in rows]), np.array([r["t0"] for r in rows])
        e1, e2 = np.array([r["e1"] for r in rows]), np.array([r["e2"] for r in rows])
        st_ = idle.stats[i]
        assert st_.tp_mean == pytest.approx(tp.mean(), rel=1e-9)
        assert st_.t0 == pytest.approx(t0.mean(), rel=1e-9, abs=1e-9)
        regular = tp >= np.finfo(float).tiny
        if regular.any():
            want = np.mean(1 - t0[regular] / tp[regular])
            assert st_.delta_avg == pytest.approx(want, rel=1e-9, abs=1e-9)
        en = energy[i]
        assert en.approach1_mean == pytest.approx(e1.mean(), rel=1e-9)
        assert en.approach2_mean == pytest.approx(e2.mean(), rel=1e-9)
        assert en.approach2_min == pytest.approx(e2.min(), rel=1e-9)
        # Zero (or subnormal) energy only with no move and no (or a subnormal) idle time: left
        # out, like t_p = 0.
        moved = e1 >= np.finfo(float).tiny
        if moved.any():
            assert en.delta_avg == pytest.approx(np.mean(1 - e2[moved] / e1[moved]), rel=1e-9, abs=1e-12)
        else:
            assert en.delta_avg is None


def test_idle_time_limits_example_4():
    mission = example4(idle_time=70.0)
    long = sdfast.evaluate(mission)
    need = sdfast.evaluate_idle(mission).idle_needed
    # The longest return flight at max_speed: from each slot back to the SD point.
    sd = sdfast.standby_points(mission)
    want = [
        max(ref.move_time(sd[i] - p, 5.0, 20.0) for p in mission.slots[i]) for i in range(2)
    ]
    np.testing.assert_allclose(need[:2], want)
    assert need[2] == max(want)
    for t in (need[2], need[2] * 1.5, 1e6):
        res = sdfast.evaluate_idle(mission, t)
        for got, base in zip(res.stats, [u.stats for u in long.uavs] + [long.formation]):
            assert got.delta_avg == pytest.approx(base.delta_avg, abs=1e-12)
    # Below a UAV's longest return it is worse than with long idle; at zero it is Approach 1.
    short = sdfast.evaluate_idle(mission, 0.9 * need[1])
    assert short.stats[1].delta_avg < long.uavs[1].stats.delta_avg - 1e-6
    zero = sdfast.evaluate_idle(mission, 0.0)
    for s in zero.stats:
        assert s.delta_avg == pytest.approx(0.0, abs=1e-12) and s.t0 == pytest.approx(s.tp_mean)
    # Monotone: more idle time never hurts here.
    curve = sdfast.delta_vs_idle(mission, np.linspace(0, need[2], 9))
    assert np.all(np.diff(curve, axis=0) >= -1e-12)


def test_energy_example_4_and_optimal_return_speed():
    mission = example4(idle_time=70.0, aircraft=sdfast.Aircraft(**AIRCRAFT))
    fixed = sdfast.evaluate_energy(mission)
    best = sdfast.evaluate_energy(dataclasses.replace(mission, return_speed="optimal"))
    for a, b in zip(fixed.uavs, best.uavs):
        # Optimal return flights never cost more in the idle period, and arrive when max_speed does.
        assert b.approach2_mean <= a.approach2_mean * (1 + 1e-12)
        assert b.approach1_mean == pytest.approx(a.approach1_mean)
    # Per-scenario energies: the engine's table on the energy costs.
    model = sdfast.energy_costs(mission)
    e1, e2 = model.transition, model.standby
    rows = sdfast.scenario_table(e1, e2, mission.commands)
    np.testing.assert_allclose(rows["tp"].mean(axis=0), [e.approach1_mean for e in fixed.uavs])
    np.testing.assert_allclose(rows["t0"].mean(axis=0), [e.approach2_mean for e in fixed.uavs])
    sampled = sdfast.evaluate_energy(mission, sample=50_000, seed=3)
    for a, b in zip(sampled.uavs, fixed.uavs):
        assert not a.exact and abs(a.delta_avg - b.delta_avg) < 5 * a.delta_avg_se


# ---------------------------------------------------------------- Markov commands

T3 = np.array([[0.2, 0.5, 0.3], [0.5, 0.2, 0.3], [0.4, 0.4, 0.2]])


@given(st.integers(2, 5), st.integers(0, 2**32 - 1))
def test_stationary_distribution_against_power_iteration(m, seed):
    rng = np.random.default_rng(seed)
    t = rng.uniform(0.05, 1.0, (m, m))
    t /= t.sum(axis=1, keepdims=True)
    pi = sdfast.stationary_distribution(t)
    np.testing.assert_allclose(pi, ref.stationary_by_power_iteration(t, 5000), atol=1e-9)
    np.testing.assert_allclose(pi @ t, pi, atol=1e-12)


def test_stationary_distribution_of_a_periodic_chain_and_errors():
    flip = np.array([[0.0, 1.0], [1.0, 0.0]])
    np.testing.assert_allclose(sdfast.stationary_distribution(flip), [0.5, 0.5])
    np.testing.assert_allclose(ref.stationary_by_power_iteration(flip, 1000), [0.5, 0.5])
    with pytest.raises(ValueError, match="more than one stationary"):
        sdfast.stationary_distribution(np.eye(2))
    with pytest.raises(ValueError, match="square"):
        sdfast.check_transition(np.ones((2, 3)) / 3)
    with pytest.raises(ValueError, match=r"transition\[1\]: the row must sum to 1"):
        sdfast.check_transition([[1.0, 0.0], [0.5, 0.6]])
    with pytest.raises(ValueError, match=r"transition\[0\]\[1\]"):
        sdfast.check_transition([[1.5, -0.5], [0.5, 0.5]])
    with pytest.raises(ValueError, match="3 x 3"):
        sdfast.check_transition(np.eye(2), 3)


def _expected(mission, points_by_formation, t, pi, measure):
    """sum_a pi_a sum_b T_ab measure(P_b - x_a), by loops."""
    total = np.zeros(mission.n_uavs)
    for i in range(mission.n_uavs):
        for a in range(mission.n_formations):
            for b in range(mission.n_formations):
                total[i] += pi[a] * t[a, b] * measure(mission.slots[i, b] - points_by_formation[i][a])
    return total


@pytest.mark.parametrize("objective", ["distance", "time"])
def test_markov_standby_points_against_brute_force(objective):
    rng = np.random.default_rng(5)
    for _ in range(5):
        m = 3
        t = rng.uniform(0.0, 1.0, (m, m))
        t /= t.sum(axis=1, keepdims=True)
        mission = sdfast.Mission(
            rng.uniform(-800, 800, (2, m, 2)), 5.0, 20.0, (1, 2, 3), standby=objective, markov=sdfast.MarkovSpec(t)
        )
        rep = sdfast.markov_report(mission)
        pi = rep.stationary
        assert rep.objective == objective
        if objective == "distance":
            measure = np.linalg.norm
        else:
            measure = lambda d: ref.move_time(d, 5.0, 20.0)
        stay = [[mission.slots[i, a] for a in range(m)] for i in range(2)]
        single = [[u.standby] * m for u in rep.uavs]
        rows = [list(u.standby_by_formation) for u in rep.uavs]
        # Times from the report against loops over the transitions.
        tau = lambda d: ref.move_time(d, 5.0, 20.0)
        np.testing.assert_allclose([u.stay for u in rep.uavs], _expected(mission, stay, t, pi, tau), rtol=1e-10)
        np.testing.assert_allclose([u.single for u in rep.uavs], _expected(mission, single, t, pi, tau), rtol=1e-10)
        np.testing.assert_allclose([u.per_formation for u in rep.uavs], _expected(mission, rows, t, pi, tau), rtol=1e-10)
        # On the objective, per formation is never worse than one point or staying put.
        per = _expected(mission, rows, t, pi, measure)
        assert np.all(per <= _expected(mission, single, t, pi, measure) * (1 + 1e-9))
        assert np.all(per <= _expected(mission, stay, t, pi, measure) * (1 + 1e-9))
        # Each point is the brute-force optimum of its row.
        for i, u in enumerate(rep.uavs):
            for a in range(m):
                if objective == "distance":
                    want = ref.geometric_median(mission.slots[i], t[a])
                else:
                    want = ref.time_standby(mission.slots[i], t[a], 5.0, 20.0)
                f = lambda x: sum(t[a, b] * measure(mission.slots[i, b] - x) for b in range(m))
                assert f(u.standby_by_formation[a]) <= f(want) + 1e-9 * (1 + abs(f(want)))


def test_markov_horizon_exact_and_monte_carlo():
    spec = sdfast.MarkovSpec(T3, steps=4, start=2, samples=200_000, seed=1)
    mission = example4(markov=spec, standby="time")
    rep = sdfast.markov_report(mission)
    sd_rows = [u.standby_by_formation for u in rep.uavs]
    # Enumerate every chain of 4 commands with its probability.
    for i, u in enumerate(rep.uavs):
        h = u.horizon
        e_tp = e_t0 = e_delta = 0.0
        norm = 0.0
        for seq in itertools.product(range(3), repeat=4):
            prev, prob, tp, t0 = 1, 1.0, 0.0, 0.0
            for b in seq:
                prob *= T3[prev, b]
                tp += ref.move_time(mission.slots[i, b] - mission.slots[i, prev], 5.0, 20.0)
                t0 += ref.move_time(mission.slots[i, b] - sd_rows[i][prev], 5.0, 20.0)
                prev = b
            e_tp += prob * tp
            e_t0 += prob * t0
            if tp > 0:
                e_delta += prob * (1 - t0 / tp)
                norm += prob
        assert h.stay == pytest.approx(e_tp, rel=1e-10)
        assert h.per_formation == pytest.approx(e_t0, rel=1e-10)
        assert abs(h.delta_avg - e_delta / norm) < 5 * h.delta_avg_se
        assert abs(h.stay_mc - e_tp) < 5 * h.stay_mc_se
    again = sdfast.markov_report(mission)
    assert again.uavs[0].horizon == rep.uavs[0].horizon


def test_markov_errors(tmp_path):
    with pytest.raises(sdfast.MissionError, match="markov.transition"):
        example4(markov=sdfast.MarkovSpec(np.eye(2)))
    with pytest.raises(ValueError, match="steps"):
        sdfast.MarkovSpec(T3, steps=0)
    with pytest.raises(ValueError, match="start"):
        sdfast.MarkovSpec(T3, start=4)
    with pytest.raises(sdfast.MissionError, match="markov: the mission has no"):
        sdfast.markov_report(example4())
    with pytest.raises(sdfast.MissionError, match="more than one stationary"):
        sdfast.markov_report(example4(markov=sdfast.MarkovSpec(np.eye(3))))


# ---------------------------------------------------------------- collisions


def test_crossing_and_parallel_flights():
    # Head-on swap through the same point: they meet at half time.
    s = sdfast.straight_separation([[0, 0], [10, 0]], [[10, 0], [0, 0]], [2.0, 2.0])
    assert s.min == pytest.approx(0.0, abs=1e-12) and s.time[0, 1] == pytest.approx(1.0)
    # Crossing paths with an offset in time: closest approach by hand.
    # A: (0,0) -> (10,0) in 10 s; B: (5,-5) -> (5,5) in 10 s; relative r(t) = (5 - t, -5 + t).
    s = sdfast.straight_separation([[0, 0], [5, -5]], [[10, 0], [5, 5]], [10.0, 10.0])
    assert s.min == pytest.approx(0.0, abs=1e-12) and s.time[0, 1] == pytest.approx(5.0)
    s = sdfast.straight_separation([[0, 0], [5, -7]], [[10, 0], [5, 3]], [10.0, 10.0])
    # r(t) = (5 - t, -7 + t): least at t = 6, |(-1, -1)| = sqrt(2).
    assert s.min == pytest.approx(math.sqrt(2)) and s.time[0, 1] == pytest.approx(6.0)
    # Parallel at the same speed: the offset stays.
    s = sdfast.straight_separation([[0, 0], [0, 3]], [[50, 0], [50, 3]], [5.0, 5.0])
    assert s.min == pytest.approx(3.0)
    # One arrives early and waits: the knot at its arrival bends the relative motion.
    s = sdfast.straight_separation([[0, 0], [20, 1]], [[10, 0], [0, 1]], [1.0, 4.0])
    # A sits at (10, 0) from t = 1; B passes x = 10 at t = 2: distance 1.
    assert s.min == pytest.approx(1.0) and s.time[0, 1] == pytest.approx(2.0)
    assert s.pair == (0, 1)


@given(st.integers(0, 2**32 - 1), st.integers(2, 4), st.integers(2, 6))
def test_separation_against_fine_sampling(seed, n, t):
    rng = np.random.default_rng(seed)
    times = np.concatenate([[0.0], np.cumsum(rng.uniform(0.5, 3.0, t - 1))])
    paths = rng.uniform(-10, 10, (t, n, 2))
    exact = sdfast.min_separation(paths, times)
    sampled = ref.separation_by_sampling(paths, times)
    off = ~np.eye(n, dtype=bool)
    # Sampling can only miss the closest approach, by at most the relative speed times the step.
    rel = paths[:, :, None, :] - paths[:, None, :, :]
    speed = (np.linalg.norm(np.diff(rel, axis=0), axis=-1) / np.diff(times)[:, None, None]).max()
    step = times[-1] / 20000
    assert np.all(exact.distance[off] <= sampled[off] + 1e-9)
    assert np.all(sampled[off] - exact.distance[off] <= speed * step + 1e-9)
    # The reported time is where the distance occurs.
    i, j = exact.pair
    k = np.searchsorted(times, exact.time[i, j], side="right") - 1
    k = min(k, t - 2)
    s = (exact.time[i, j] - times[k]) / (times[k + 1] - times[k])
    r = (1 - s) * rel[k, j, i] + s * rel[k + 1, j, i]
    assert np.linalg.norm(r) == pytest.approx(exact.min, abs=1e-9)


def test_collision_screening_of_example_4():
    mission = example4(safety_distance=1200.0)
    res = sdfast.screen_collisions(mission)
    pairs = occurring_pairs(mission)
    assert res.switches == sum(1 for a, b in pairs if a != b) + len(pairs)
    # UAV 2 and 3 mirror each other in y in formations 1 and 2: the closest approach is 2000
    # apart at least there; formation 3 brings them to (1000, 0) and (-1000, 0).
    assert res.min_separation <= 2000.0
    below = [c for c in res.conflicts]
    assert all(c.separation < 1200.0 for c in below)
    assert res.min_separation == pytest.approx(min([c.separation for c in below], default=res.min_separation))
    again = sdfast.screen_collisions(mission, 1e5)
    uav_pairs = [c for c in again.conflicts if "leader" not in c.uavs]
    # Each leg once: the switches, approach 2's return flights (one from each origin) and its
    # flights from the standby points (one to each target).
    legs = sum(1 for a, b in pairs if a != b) + len({a for a, _ in pairs}) + len({b for _, b in pairs})
    assert len(uav_pairs) == legs
    # Every UAV is screened against the leader too, on every leg.
    assert len(again.conflicts) - len(uav_pairs) == mission.n_uavs * legs
    assert sdfast.screen_collisions(mission, 1.0).conflicts == []
    with pytest.raises(sdfast.MissionError, match="safety_distance"):
        sdfast.screen_collisions(example4())


def test_screening_simulated_flights():
    mission = example4()
    reports = sdfast.simulate_scenario(mission, 1, [3, 2], omega_max=0.5, dt=0.05)
    flights = [r for r in reports if r.approach == 1 and r.origin == 1]
    length = max(len(r.path) for r in flights)
    paths = np.stack([np.vstack([r.path, np.repeat(r.path[-1:], length - len(r.path), 0)]) for r in flights], 1)
    sep = sdfast.min_separation(paths, 0.05 * np.arange(length))
    assert 0 < sep.min < np.inf and sep.pair == (0, 1)
    res = sdfast.screen_flights(reports, 0.05, 1e5)
    assert res.switches == 6 and len(res.conflicts) == 6
    first = res.conflicts[0]
    assert (first.origin, first.target, first.approach) == (1, 3, 1) and first.separation == pytest.approx(sep.min)
    assert res.min_separation == min(c.separation for c in res.conflicts)
    assert sdfast.screen_flights(reports, 0.05, 1.0).conflicts == []
    with pytest.raises(sdfast.MissionError, match="dt"):
        sdfast.screen_flights(reports, 0.0, 10.0)


def test_separation_errors():
    with pytest.raises(ValueError, match="positions"):
        sdfast.min_separation(np.zeros((3, 2)))
    with pytest.raises(ValueError, match="times: must be non-decreasing"):
        sdfast.min_separation(np.zeros((3, 2, 2)), [0, 2, 1])
    with pytest.raises(ValueError, match="times: expected shape"):
        sdfast.min_separation(np.zeros((3, 2, 2)), [0, 1])
    with pytest.raises(ValueError, match="end"):
        sdfast.straight_separation(np.zeros((2, 2)), np.zeros((3, 2)), [1, 1])
    with pytest.raises(ValueError, match="duration"):
        sdfast.straight_separation(np.zeros((2, 2)), np.ones((2, 2)), [1, 0])
    with pytest.raises(ValueError, match="positions: contains NaN"):
        sdfast.min_separation(np.full((2, 2, 2), np.nan))


# ---------------------------------------------------------------- mission inputs


def test_mission_input_errors():
    ac = sdfast.Aircraft(**AIRCRAFT)
    with pytest.raises(sdfast.MissionError, match="aircraft: expected an sdfast.Aircraft"):
        example4(aircraft={"weight": 1.0})
    with pytest.raises(sdfast.MissionError, match="markov: expected an sdfast.MarkovSpec"):
        example4(markov=T3)
    with pytest.raises(ValueError, match="aircraft.weight: missing"):
        sdfast.Aircraft.from_dict({})
    with pytest.raises(ValueError, match="aircraft.mass: unknown key"):
        sdfast.Aircraft.from_dict({"mass": 1.0})
    with pytest.raises(sdfast.MissionError, match="return_speed: must be in"):
        example4(return_speed=30.0)
    with pytest.raises(sdfast.MissionError, match="return_speed: must be in"):
        example4(return_speed=5.0)
    with pytest.raises(sdfast.MissionError, match='"optimal" needs the \\[aircraft\\]'):
        example4(return_speed="optimal")
    with pytest.raises(sdfast.MissionError, match="return_speed: expected a speed"):
        example4(return_speed="fast")
    with pytest.raises(sdfast.MissionError, match="idle_time"):
        example4(idle_time=-1.0)
    with pytest.raises(sdfast.MissionError, match="safety_distance"):
        example4(safety_distance=0.0)
    with pytest.raises(sdfast.MissionError, match="idle_time: the energy needs"):
        sdfast.evaluate_energy(example4(aircraft=ac))
    with pytest.raises(sdfast.MissionError, match="aircraft: the energy needs"):
        sdfast.evaluate_energy(example4(idle_time=10.0))
    with pytest.raises(sdfast.MissionError, match="acceleration"):
        sdfast.evaluate_energy(example4(idle_time=10.0, aircraft=ac, acceleration=2.0))
    with pytest.raises(sdfast.MissionError, match="idle_time: not set"):
        sdfast.evaluate_idle(example4())
    with pytest.raises(TypeError, match="aircraft"):
        sdfast.optimal_return_speed([1.0, 0.0], leader_speed=5, max_speed=20, idle_time=10, aircraft=None)
    with pytest.raises(ValueError, match="idle_time"):
        sdfast.optimal_return_speed([1.0, 0.0], leader_speed=5, max_speed=20, idle_time=-1, aircraft=ac)


def test_edge_cases_one_uav_and_bad_matrix_shapes():
    one = sdfast.Mission([[[0.0, 100.0], [100.0, 0.0]]], 5.0, 20.0, (1, 2), safety_distance=10.0)
    res = sdfast.screen_collisions(one)
    # One UAV is still screened against the leader: its straight lines pass the origin no
    # closer than the chord from (0, 100) to (100, 0), 100 / sqrt(2) m.
    assert res.min_separation == pytest.approx(100 / math.sqrt(2)) and res.conflicts == []
    assert sdfast.screen_collisions(one, 80.0).conflicts[0].uavs == ("UAV 1", "leader")
    s = sdfast.min_separation(np.zeros((3, 1, 2)))
    assert s.min == math.inf and s.pair is None
    c = np.ones((2, 3, 3))
    with pytest.raises(ValueError, match="standby_costs: expected shape"):
        sdfast.evaluate_scenarios(c, np.ones((2, 3, 2)), [1, 2])
    with pytest.raises(ValueError, match="standby_costs: every cost must be finite"):
        sdfast.evaluate_scenarios(c, -np.ones((2, 3, 3)), [1, 2])
    single = sdfast.Mission([[[0.0, 100.0]]], 5.0, 20.0, (1,), markov=sdfast.MarkovSpec([[1.0]], steps=2))
    rep = sdfast.markov_report(single)
    assert rep.uavs[0].stay == 0.0 and rep.uavs[0].per_formation == 0.0 and rep.uavs[0].horizon.pathological > 0


def test_simulated_returns_follow_the_idle_time_and_return_speed():
    mission = example4(idle_time=30.0, return_speed=15.0)
    reports = sdfast.simulate_scenario(mission, 2, [3], omega_max=0.5, dt=0.05)
    sd = sdfast.standby_points(mission)
    cut = 0
    for i, name in enumerate(mission.names):
        a1, back, a2 = [r for r in reports if r.uav == name]
        assert (a1.approach, back.approach, a2.approach) == (1, 2, 2) and not back.counts
        # The return flies at 15 m/s and is cut at 30 s, short of the SD point ...
        want = sdfast.move_time(sd[i] - mission.slots[i, 1], leader_speed=5.0, max_speed=15.0)
        assert back.ideal == pytest.approx(want) and want > 40.0
        assert not back.arrived and back.simulated == 30.0
        assert np.linalg.norm(back.path[-1] - sd[i]) > 100.0
        # ... and the switch starts where it ended.
        start = back.path[-1]
        assert np.allclose(a2.path[0], start)
        assert a2.ideal == pytest.approx(float(sdfast.move_time(mission.slots[i, 2] - start, leader_speed=5.0, max_speed=20.0)))
        cut += 1
    assert cut == 2
    none = sdfast.simulate_scenario(example4(idle_time=0.0), 1, [3], omega_max=0.5, dt=0.05)
    back = [r for r in none if r.approach == 2 and r.target == 0]
    assert all(len(r.path) == 1 and r.simulated == 0.0 for r in back)
