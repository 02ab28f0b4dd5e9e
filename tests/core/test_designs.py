"""The design registry: stages declare their designs (name or pattern, size, source); the OCP rules look them up."""
from __future__ import annotations

import pytest
from exomuscle.core.designs import DesignRegistry, UnknownDesignError


def one(config, variant, design):
    return 1


@pytest.fixture
def registry() -> DesignRegistry:
    r = DesignRegistry()
    r.register("study_weights", one, "rule ocp_study_design: the study's optimal weights")
    r.register(r"rsm-it\d+", lambda config, variant, design: config["size"][variant], "rule rsm_design: one iteration",
               pattern=True)
    return r


def test_registered_designs_give_their_points_from_the_config(registry):
    config = {"size": {"aom": 9, "amm-cr": 15}}
    assert registry.points("study_weights", config, "aom") == 1
    assert registry.points("rsm-it0", config, "aom") == 9
    assert registry.points("rsm-it12", config, "amm-cr") == 15
    assert registry.names() == ["study_weights", r"rsm-it\d+"]
    assert len(registry) == 2 and "rsm-it3" in registry and "rsm-verify" not in registry
    assert registry.lookup("rsm-it3").source == "rule rsm_design: one iteration"


def test_a_pattern_matches_whole_names_only(registry):
    for name in ("rsm-it", "rsm-itx", "rsm-it1-old", "xrsm-it1", "study_weights2"):
        assert name not in registry
        with pytest.raises(UnknownDesignError):
            registry.lookup(name)


def test_unknown_design_names_itself_and_the_registered_ones(registry):
    with pytest.raises(UnknownDesignError) as info:
        registry.points("rsm-bbd", {}, "amm-cr")
    message = str(info.value)
    assert "'rsm-bbd'" in message
    assert "study_weights (rule ocp_study_design: the study's optimal weights)" in message
    assert r"rsm-it\d+ (rule rsm_design: one iteration)" in message
    with pytest.raises(UnknownDesignError, match="registered designs: none"):
        DesignRegistry().lookup("study_weights")


def test_a_duplicate_or_overlapping_name_is_refused(registry):
    with pytest.raises(ValueError, match="already registered"):
        registry.register("study_weights", one, "another stage")
    with pytest.raises(ValueError, match="already registered"):
        registry.register(r"rsm-it\d+", one, "another stage", pattern=True)
    with pytest.raises(ValueError, match="overlaps"):
        registry.register("rsm-it0", one, "a literal name the pattern already matches")
    with pytest.raises(ValueError, match="overlaps"):
        registry.register(r"study_\w+", one, "a pattern matching a registered name", pattern=True)
    assert len(registry) == 2  # nothing refused was kept


def test_registration_needs_a_source_and_a_point_function():
    r = DesignRegistry()
    with pytest.raises(ValueError, match="where its table comes from"):
        r.register("verify", one, "  ")
    with pytest.raises(TypeError, match="function of"):
        r.register("verify", 1, "rule x")
    with pytest.raises(Exception):
        r.register("rsm-it(", one, "rule x", pattern=True)  # a malformed expression, refused at registration
    assert len(r) == 0


def test_a_design_solves_at_least_one_point_unless_it_may_be_empty():
    r = DesignRegistry()
    r.register("empty", lambda config, variant, design: 0, "a design with nothing to solve")
    with pytest.raises(ValueError, match="at least 1"):
        r.points("empty", {}, "aom")
    r.register(r"reusing-it\d+", lambda config, variant, design: int(design[-1]) - 1,
               "a design whose points may all be solved already", pattern=True, may_be_empty=True)
    assert r.points("reusing-it1", {}, "aom") == 0 and r.points("reusing-it3", {}, "aom") == 2
    with pytest.raises(ValueError, match="at least 0"):
        r.points("reusing-it0", {}, "aom")


def test_the_point_function_sees_the_design_name(registry):
    registry.register(r"by-name-\d+", lambda config, variant, design: int(design.rsplit("-", 1)[1]),
                      "a design sized by its name", pattern=True)
    assert registry.points("by-name-7", {}, "aom") == 7
