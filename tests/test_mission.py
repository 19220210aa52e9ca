"""Missions: building, loading, costs, and every error path of the file loader."""

import numpy as np
import pytest
import sdfast
from shared import GOOD


def load(tmp_path, text):
    p = tmp_path / "m.toml"
    p.write_text(text)
    return sdfast.load_mission(p)


def test_loads_and_defaults(tmp_path):
    m = load(tmp_path, GOOD)
    assert m.names == ("UAV 2", "UAV 2")  # the second is unnamed: "UAV <position from 1>"
    assert m.n_uavs == 2 and m.n_formations == 3 and m.starts is None and m.acceleration is None
    np.testing.assert_allclose(m.weights, [0.5, 0.25, 0.25])
    assert m.scenario_count == 36


def test_default_uav_names_count_from_one(tmp_path):
    m = load(tmp_path, GOOD.replace('name = "UAV 2"\n', ""))
    assert m.names == ("UAV 1", "UAV 2")


def test_costs_are_move_times(tmp_path):
    m = load(tmp_path, GOOD)
    model = sdfast.time_costs(m)
    c, c0 = model.transition, model.standby
    assert c.shape == (3, 3, 3) and c0.shape == (3, 3)
    d = m.slots[0, 2] - m.slots[0, 0]
    assert c[0, 0, 2] == pytest.approx(float(sdfast.move_time(d, leader_speed=5.0, max_speed=20.0)))
    np.testing.assert_array_equal(c[2], c[:2].max(axis=0))
    np.testing.assert_array_equal(np.diagonal(c, axis1=1, axis2=2), 0)


def test_built_from_python_equals_the_file(tmp_path):
    a = load(tmp_path, GOOD)
    b = sdfast.Mission(slots=a.slots, leader_speed=5, max_speed=20, commands=[1, 1, 2, 3], names=a.names)
    np.testing.assert_array_equal(sdfast.time_costs(a).transition, sdfast.time_costs(b).transition)
    assert sdfast.evaluate(a).formation.as_dict() == sdfast.evaluate(b).formation.as_dict()


@pytest.mark.parametrize(
    ("edit", "text"),
    [
        (lambda t: t.replace("max_speed = 20.0\n", ""), "max_speed: missing"),
        (lambda t: "speed = 3\n" + t, "speed: unknown key"),
        (lambda t: t.replace("leader_speed = 5.0", 'leader_speed = "fast"'), "leader_speed: expected a real number"),
        (lambda t: t.replace("leader_speed = 5.0", "leader_speed = -5.0"), "leader_speed: must be finite and >= 0"),
        (lambda t: t.replace("max_speed = 20.0", "max_speed = 4.0"), "max_speed: must exceed leader_speed"),
        (lambda t: t.replace("commands = [1, 1, 2, 3]", "commands = [1, 4]"), "commands[1]: formation 4 does not exist"),
        (lambda t: t.replace("commands = [1, 1, 2, 3]", "commands = []"), "commands: expected a non-empty list"),
        (lambda t: t.replace("commands = [1, 1, 2, 3]", "commands = [1, 2]\nstarts = [0]"), "starts[0]: formation 0"),
        (lambda t: t.replace("commands = [1, 1, 2, 3]", "commands = [1, 1.5]"), "commands[1]: expected a formation number"),
        (lambda t: "acceleration = 0\n" + t, "acceleration: must be finite and > 0"),
        (lambda t: 'standby = "fastest"\n' + t, "standby: expected one of distance, time, formation"),
        (lambda t: t.replace("[1000, 1000], [1000, 0]]\n[[uav]]", "[1000, 1000]]\n[[uav]]"), "uav[0].slots: 2 slots, but the mission has 3 formations"),
        (lambda t: t.replace("[1000, -1000], [-1000, 0]]", "[1000, -1000, 5], [-1000, 0]]"), "uav[1].slots[1]: expected 2 numbers, got 3"),
        (lambda t: t.replace("[[0, 1000],", '[[0, "a"],'), "uav[0].slots[0][1]: expected a finite number"),
        (lambda t: t.replace('name = "UAV 2"', "name = 2"), "uav[0].name: expected a string"),
        (lambda t: t.replace('name = "UAV 2"', "colour = 2"), "uav[0].colour: unknown key"),
        (lambda t: t.split("[[uav]]")[0], "uav: missing"),
        (lambda t: t.replace("[[0, 1000], [1000, 1000], [1000, 0]]", "[[0, 1, 2, 3]]"), "uav[0].slots[0]: expected 2 or 3 numbers"),
    ],
)
def test_file_errors_name_the_field(tmp_path, edit, text):
    with pytest.raises(sdfast.MissionError) as info:
        load(tmp_path, edit(GOOD))
    assert text in str(info.value)


def test_python_errors():
    with pytest.raises(sdfast.MissionError, match="slots: expected shape"):
        sdfast.Mission(slots=np.zeros((2, 3)), leader_speed=5, max_speed=20, commands=[1])
    with pytest.raises(sdfast.MissionError, match="slots: contain NaN"):
        sdfast.Mission(slots=np.full((1, 2, 2), np.nan), leader_speed=5, max_speed=20, commands=[1])
    with pytest.raises(sdfast.MissionError, match="names: expected 1 strings"):
        sdfast.Mission(slots=np.zeros((1, 2, 2)), leader_speed=5, max_speed=20, commands=[1], names=("a", "b"))
    assert issubclass(sdfast.MissionError, ValueError)
