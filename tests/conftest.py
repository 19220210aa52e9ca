"""Shared test set-up: hypothesis profiles, chosen with HYPOTHESIS_PROFILE (default "ci")."""

import os

from hypothesis import HealthCheck, settings

# CI is derandomized (no flaky runs); "thorough" explores new examples.
settings.register_profile(
    "ci", max_examples=150, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)
settings.register_profile("dev", max_examples=30, deadline=None)
settings.register_profile("thorough", max_examples=2000, deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))

import pytest  # noqa: E402

# Long tests (the aircraft model's standby optimizations, missions flown on the 6-DOF model) run with the
# thorough profile, as CI runs, or with SDFAST_SLOW=1; the README's command skips them.
SLOW = os.environ.get("HYPOTHESIS_PROFILE") == "thorough" or os.environ.get("SDFAST_SLOW") == "1"


def pytest_collection_modifyitems(config, items):
    if SLOW:
        return
    skip = pytest.mark.skip(reason="long: HYPOTHESIS_PROFILE=thorough or SDFAST_SLOW=1 runs it")
    for item in items:
        if "slow" in item.keywords:
            item.add_marker(skip)
