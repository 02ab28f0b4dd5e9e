"""Solver strategies (ocp.strategies) on the arm-only model with a constant elbow torque c (test_ocp_constants):
continuation over c ends where a solve at the last c ends, a start carried over from a solution is that solution,
and the best of several starts keeps the lowest converged objective and refuses a start of another layout."""
import numpy as np
import pytest
from exomuscle.ocp.results import objective
from exomuscle.ocp.strategies import best_of, continuation, start_from
from test_ocp_constants import WEIGHTS, build


@pytest.fixture(scope="module")
def built(model, efe_data):
    return build(model, efe_data)[1]


def test_continuation_ends_at_the_last_steps_solution(built):
    direct = built.solve(WEIGHTS, constants={"elbow_torque": 1.5})
    sol, records = continuation(built, WEIGHTS, [{"elbow_torque": 3.0}, {"elbow_torque": 1.5}])
    assert direct.success and [r["success"] for r in records] == [True, True]
    assert set(records[0]) == {"status", "iterations", "wall_s", "success"}
    assert sol.constants == {"elbow_torque": [1.5]}
    np.testing.assert_allclose(sol.w, direct.w, rtol=1e-6, atol=1e-6)


def test_a_start_from_a_solution_of_the_same_problem_is_that_solution(built):
    sol = built.solve(WEIGHTS)
    np.testing.assert_allclose(start_from(built, sol)["x"], sol.w, rtol=1e-12, atol=1e-12)


def test_the_best_of_several_starts_is_the_lowest_converged_objective(built):
    starts = {"guess": {"x": built.initial_guess()}, "other": built.solve(WEIGHTS).primal_dual}
    sol, kept, tried = best_of(built, WEIGHTS, starts, {"elbow_torque": 1.5})
    assert [t["start"] for t in tried] == ["guess", "other"] and all(t["success"] for t in tried)
    assert kept == min(tried, key=lambda t: t["objective"])["start"]
    assert objective(sol)["total"] == min(t["objective"] for t in tried)
    with pytest.raises(ValueError, match="'short'.*not the same layout"):
        best_of(built, WEIGHTS, {"short": {"x": np.zeros(3)}})
    with pytest.raises(ValueError, match="no start"):
        best_of(built, WEIGHTS, {})
