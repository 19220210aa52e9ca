"""The house rules: one error base, TypeError for types, NumPy scalars wherever numbers go,
one return type per function, JSON-ready reports, one engine pass per mission, and imports
that go one way."""

import ast
import json
from importlib import resources
from pathlib import Path

import numpy as np
import pytest
import sdfast

PACKAGE = Path(sdfast.__file__).parent
EXAMPLE4 = resources.files("sdfast").joinpath("data", "example4.toml")
REALISM = resources.files("sdfast").joinpath("data", "realism.toml")


def test_one_exception_base():
    assert issubclass(sdfast.SdfastError, ValueError)
    assert issubclass(sdfast.MissionError, sdfast.SdfastError)
    # Raised by the core (the speeds are checked in Rust) and by the Python layer alike.
    with pytest.raises(sdfast.SdfastError, match="max_speed: must exceed leader_speed"):
        sdfast.move_time([1.0, 0.0], leader_speed=20.0, max_speed=5.0)
    with pytest.raises(sdfast.SdfastError, match="points: a set needs at least one point"):
        sdfast.geometric_median(np.zeros((0, 2)))
    with pytest.raises(sdfast.SdfastError, match="transition_costs: every cost must be finite"):
        sdfast.evaluate_scenarios(-np.ones((2, 2)), np.ones(2), [1, 2])
    with pytest.raises(sdfast.MissionError, match="max_speed: must exceed leader_speed"):
        sdfast.Mission(slots=np.zeros((1, 2, 2)), leader_speed=5.0, max_speed=5.0, commands=(1, 2))


@pytest.mark.parametrize(
    "call",
    [
        lambda: sdfast.move_time([1.0, 0.0], leader_speed="5", max_speed=20.0),
        lambda: sdfast.geometric_median([[0.0, 1.0]], tol="small"),
        lambda: sdfast.geometric_median([[0.0, 1.0]], max_iter=2.5),
        lambda: sdfast.evaluate_scenarios(np.ones((2, 2)), np.ones(2), [1, 2], seed=1.5),
        lambda: sdfast.standby_point([[0.0, 1.0]], leader_speed=5.0, max_speed=20.0, objective=3),
        lambda: sdfast.integrate([0, 0, 0], [0.1], dt="0.1", speed=1.0),
    ],
)
def test_a_wrong_type_is_a_type_error(call):
    with pytest.raises(TypeError):
        call()


def test_numpy_scalars_go_wherever_numbers_do():
    slots = np.array([[[0.0, 1000.0], [1000.0, 1000.0], [1000.0, 0.0]]])
    plain = sdfast.Mission(slots=slots, leader_speed=5.0, max_speed=20.0, commands=(1, 1, 2, 3), idle_time=70.0)
    numpy = sdfast.Mission(
        slots=slots,
        leader_speed=np.float32(5.0),
        max_speed=np.float64(20.0),
        commands=tuple(np.array([1, 1, 2, 3])),
        idle_time=np.int64(70),
    )
    assert sdfast.evaluate(numpy).as_dict() == sdfast.evaluate(plain).as_dict()
    assert sdfast.evaluate_idle(numpy).as_dict() == sdfast.evaluate_idle(plain).as_dict()
    t = sdfast.move_time([100.0, 0.0], leader_speed=np.float32(5.0), max_speed=np.int32(20))
    assert float(t) == pytest.approx(100.0 / 15.0)
    res = sdfast.geometric_median(slots[0], tol=np.float32(1e-9), max_iter=np.int64(50), workers=np.int64(1))
    assert res.success
    stats = sdfast.evaluate_scenarios(np.ones((2, 2)), np.ones(2), [1, 2], sample=np.int64(100), seed=np.uint8(3))
    assert stats.scenarios == 100


def test_one_return_type_for_one_and_many_cost_sets():
    rng = np.random.default_rng(1)
    c, c0 = rng.uniform(0, 10, (3, 4, 4)), rng.uniform(0, 10, (3, 4))
    many = sdfast.evaluate_scenarios(c, c0, [1, 1, 2, 3, 4])
    assert type(many) is sdfast.ScenarioStats and many.sets == 3 and many.delta_avg.shape == (3,)
    for k, one in enumerate(many.per_set()):
        alone = sdfast.evaluate_scenarios(c[k], c0[k], [1, 1, 2, 3, 4])
        assert type(alone) is sdfast.ScenarioStats and alone.sets is None
        assert one.as_dict() == alone.as_dict() == many.select(k).as_dict()
    with pytest.raises(sdfast.SdfastError, match="k:"):
        many.select(3)


def test_optimizers_return_the_same_keys_for_one_and_many():
    one = sdfast.simulate_switch([0, 0], [100, 0], leader_speed=5.0, max_speed=20.0, omega_max=1.0)
    many = sdfast.simulate_switch([[0, 0], [0, 50]], [100, 0], leader_speed=5.0, max_speed=20.0, omega_max=1.0)
    assert isinstance(one, sdfast.OptimizeResult) and one.keys() == many.keys()
    assert one.leader is not None and many.leader is None
    recorded = sdfast.simulate_switch(
        [[0, 0], [0, 50]], [100, 0], leader_speed=5.0, max_speed=20.0, omega_max=1.0, record=True
    )
    np.testing.assert_array_equal(recorded.leader[0], one.leader)
    slots = np.array([[[0, 1000], [1000, 1000], [1000, 0]], [[0, -1000], [1000, -1000], [-1000, 0]]], float)
    fs = sdfast.formation_standby(slots, [0.5, 0.25, 0.25], leader_speed=5.0, max_speed=20.0)
    assert isinstance(fs, sdfast.OptimizeResult) and fs.x.shape == (2, 2) and fs.method in ("conic", "distance", "time")


def test_every_report_is_json_ready():
    mission = sdfast.load_mission(REALISM)
    reports = [
        sdfast.evaluate(mission),
        sdfast.evaluate_idle(mission),
        sdfast.evaluate_energy(mission),
        sdfast.markov_report(mission),
        sdfast.screen_collisions(mission),
        sdfast.simulate_scenario(mission, 1, [2], omega_max=0.5, dt=0.1)[0],
        sdfast.straight_separation([[0, 0], [10, 0]], [[0, 10], [10, 10]], [1.0, 1.0]),
    ]
    for report in reports:
        json.dumps(report.as_dict(), allow_nan=False)


def test_one_engine_pass_per_mission():
    two = sdfast.load_mission(EXAMPLE4)
    model = sdfast.time_costs(two)
    assert model.transition.shape == (3, 3, 3) and model.standby.shape == (3, 3)
    np.testing.assert_array_equal(model.transition[2], model.transition[:2].max(axis=0))
    one = sdfast.Mission(slots=two.slots[:1], leader_speed=5.0, max_speed=20.0, commands=two.commands)
    model = sdfast.time_costs(one)
    assert model.transition.shape == (1, 3, 3)  # the formation is that UAV: no second set
    res = sdfast.evaluate(one)
    assert res.formation is res.uavs[0].stats
    assert res.uavs[0].stats.as_dict() == sdfast.evaluate(two).uavs[0].stats.as_dict()
    rows = sdfast.scenario_rows(one)
    np.testing.assert_array_equal(rows["tp"][:, 0], rows["tp"][:, 1])


def _imports(path: Path) -> set[str]:
    """Modules of the package that ``path`` imports, anywhere in it (TYPE_CHECKING too)."""
    rel = path.relative_to(PACKAGE).with_suffix("")
    parts = ["sdfast", *rel.parts]
    if parts[-1] == "__init__":
        parts.pop()
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.level:
            base = parts[: len(parts) - node.level + (1 if path.name == "__init__.py" else 0)]
            target = ".".join(base + ([node.module] if node.module else []))
            names = [target + "." + a.name for a in node.names] if node.module is None else [target]
            out.update(names)
    return {m for m in out if not m.endswith("._core")}


def test_imports_go_one_way():
    modules = {}
    for path in PACKAGE.rglob("*.py"):
        rel = path.relative_to(PACKAGE).with_suffix("")
        name = ".".join(["sdfast", *rel.parts])
        modules[name.removesuffix(".__init__")] = path
    graph = {m: {t for t in _imports(p) if t in modules and t != m} for m, p in modules.items()}
    # The package's __init__ files re-export what is below them; leave them out of the cycles.
    graph = {m: {t for t in ts if t not in ("sdfast", "sdfast.analyses")} for m, ts in graph.items()}
    seen: dict[str, int] = {}

    def visit(m: str, path: list[str]) -> None:
        seen[m] = 1
        for t in graph[m]:
            assert seen.get(t) != 1, f"import cycle: {' -> '.join(path + [t])}"
            if t not in seen:
                visit(t, path + [t])
        seen[m] = 2

    for m in graph:
        if m not in seen:
            visit(m, [m])
    assert graph["sdfast.mission"].isdisjoint({"sdfast.costs", *[m for m in modules if m.startswith("sdfast.analyses")]})


def test_any_cost_model_goes_through_evaluate():
    mission = sdfast.load_mission(REALISM)
    energy = sdfast.evaluate(mission, sdfast.energy_costs(mission))
    assert energy.formation is None and energy.as_dict()["formation"] is None  # energies add up, no max
    report = sdfast.evaluate_energy(mission)
    for u, e in zip(energy.uavs, report.uavs):
        assert u.stats.tp_mean == e.approach1_mean and u.stats.t0 == e.approach2_mean
    idle = sdfast.evaluate(mission, sdfast.time_costs(mission, idle_time=mission.idle_time))
    assert [s.delta_avg for _, s in idle.rows()] == [s.delta_avg for s in sdfast.evaluate_idle(mission).stats]
