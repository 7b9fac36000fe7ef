"""Hypothesis settings shared by the fuzzers (tests/python/test_fuzz_*.py, docs/fuzzing.md).

In CI (the default) every fuzzer runs a fixed, small number of examples, derandomized (the same
examples every run: CI stays deterministic) and with no example database. With
``LEGMOTION_FUZZ_LONG=1`` (or ``LEGMOTION_LONG=1``) each runs ``LEGMOTION_FUZZ_FACTOR`` (default
50) times as many random examples and keeps failures in ``.hypothesis/`` for replay. A failure
found either way becomes a regression case: a file in ``tests/python/bad_inputs/`` (refused
input) or an ``@example`` on the fuzzer.
"""
import os

from hypothesis import HealthCheck, Phase, settings

LONG = os.environ.get("LEGMOTION_FUZZ_LONG", os.environ.get("LEGMOTION_LONG", "")) not in ("", "0")
FACTOR = int(os.environ.get("LEGMOTION_FUZZ_FACTOR", "50")) if LONG else 1


def fuzz_settings(examples: int, shrink: bool = True):
    """Settings for a fuzzer of ``examples`` examples in CI. ``shrink=False`` for expensive
    examples: CI reports the failing example as found instead of minutes of shrinking."""
    phases = [Phase.explicit, Phase.reuse, Phase.generate, Phase.target]
    if shrink or LONG:
        phases.append(Phase.shrink)
    common = dict(deadline=None, print_blob=True, phases=phases,
                  suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                         HealthCheck.filter_too_much,
                                         HealthCheck.function_scoped_fixture])
    if LONG:
        return settings(max_examples=examples * FACTOR, derandomize=False, **common)
    return settings(max_examples=examples, derandomize=True, database=None, **common)
