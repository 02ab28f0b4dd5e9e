"""Shared fixtures: the study's subject and model, built once per test session."""
import os
from pathlib import Path

import numpy as np
import pytest

from exomuscle.markerset import load_markerset
from exomuscle.model.scaling import Subject, build_model, height_scales
from exomuscle.model.symbolic import SymbolicModel

REPO = Path(__file__).resolve().parents[1]
DATA_ROOT = Path(os.environ.get("EXOMUSCLE_DATA_ROOT", REPO.parent / "shared"))


@pytest.fixture(scope="session")
def subject():
    return Subject("male", 90.0, 1.93, 25)


@pytest.fixture(scope="session")
def markerset():
    return load_markerset("study_29")


@pytest.fixture(scope="session")
def model(subject, markerset):
    return build_model(subject, height_scales(subject), markerset)


@pytest.fixture(scope="session")
def sym(model):
    return SymbolicModel(model)


@pytest.fixture
def rng():
    return np.random.default_rng(12345)


def random_configuration(model, rng):
    """A random q well inside the joint limits."""
    lo, hi = model.lower, model.upper
    return lo + (hi - lo) * rng.uniform(0.2, 0.8, model.n_q)
