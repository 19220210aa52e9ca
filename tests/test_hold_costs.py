"""Plans priced until they hold their slots (sdfast.hold_costs): the rule the flown costs
price flights by, applied to the plans themselves."""

import math

import numpy as np
import pytest

import sdfast
from sdfast.costs import FLOWN_ARRIVAL, FLOWN_DT, hold_times

FIXED_WING = sdfast.load_mission(sdfast.examples.path("fixed_wing"))


def test_straight_ahead_holds_in_closed_form():
    # Slot to slot straight ahead by d: full acceleration for T/2, full braking for T/2,
    # T = 2 sqrt(d / a). Braking, the gap is a s^2 / 2 and the speed excess a s at s seconds
    # before the end: the hold starts when both are within the rule for good.
    a = FIXED_WING.acceleration
    for d in (10.0, 25.0, 40.0):
        plan = 2 * math.sqrt(d / a)
        s = min(math.sqrt(2 * FLOWN_ARRIVAL["arrival_radius"] / a), FLOWN_ARRIVAL["speed_tolerance"] / a)
        hold = float(hold_times(FIXED_WING, np.array([d, 0.0])))
        assert plan - s - 1e-9 <= hold <= plan - s + FLOWN_DT + 1e-9, (d, hold, plan - s)


def test_hold_costs_are_the_kinematic_flights_without_tracking_error():
    hold, plan, flown = sdfast.hold_costs(FIXED_WING), sdfast.time_costs(FIXED_WING), sdfast.flown_costs(FIXED_WING)
    assert np.all(hold.transition <= plan.transition + 1e-9) and np.all(hold.standby <= plan.standby + 1e-9)
    assert np.all(hold.transition >= 0)
    # sdfast's tracking strays by under a millimetre: the flights enter the hold within a
    # sample of the plans.
    assert np.max(np.abs(hold.transition - flown.transition)) <= FLOWN_DT + 1e-9
    assert np.max(np.abs(hold.standby - flown.standby)) <= FLOWN_DT + 1e-9
    held, flew = sdfast.evaluate(FIXED_WING, hold), sdfast.evaluate(FIXED_WING, flown)
    assert abs(held.formation.delta_avg - flew.formation.delta_avg) <= 1e-3


def test_hold_costs_need_the_aircraft_model():
    example4 = sdfast.load_mission(sdfast.examples.path("example4"))
    with pytest.raises(sdfast.MissionError, match="^model"):
        sdfast.hold_costs(example4)


@pytest.mark.parametrize("costs", [sdfast.hold_costs, sdfast.time_costs, sdfast.flown_costs, sdfast.energy_costs,
                                   sdfast.assignment_costs])  # fmt: skip
def test_a_cost_model_of_something_else_is_a_type_error(costs):
    with pytest.raises(TypeError, match="^mission: expected an sdfast.Mission, got str"):
        costs("fixed_wing")
