"""Shared fixtures: the built-in example as specs, plant, parameters and case."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest
from hypothesis import settings

# Test helpers (reference_rnea) import as top-level modules under importlib mode.
sys.path.insert(0, str(Path(__file__).parent))

from hydrotraj.case import Case
from hydrotraj.files import build, examples
from hydrotraj.files.schema import MachineSpec, TaskSpec
from hydrotraj.plant.chain import LoadedModel
from hydrotraj.plant.plant import Plant

DATA = Path(__file__).parent / "data"

# CI is deterministic: the same examples every run, no database to replay from. Locally the
# default profile explores; what it finds becomes an explicit @example.
settings.register_profile("ci", derandomize=True, database=None, print_blob=True)
settings.register_profile("dev", print_blob=True)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "dev"))


@pytest.fixture(scope="session")
def data_dir() -> Path:
    return DATA


@pytest.fixture(scope="session")
def example_machine_spec() -> MachineSpec:
    return build.example_machine_spec()


@pytest.fixture(scope="session")
def example_task_spec() -> TaskSpec:
    return build.example_task_spec()


@pytest.fixture(scope="session")
def example_case() -> Case:
    return build.load_case(None, None)


@pytest.fixture(scope="session")
def example_plant(example_case: Case) -> Plant:
    return example_case.plant


@pytest.fixture(scope="session")
def example_loaded(example_case: Case) -> LoadedModel:
    return example_case.plant.loaded_model(example_case.params.load)


@pytest.fixture(scope="session")
def example_source() -> str:
    return examples.MACHINE_SOURCE
