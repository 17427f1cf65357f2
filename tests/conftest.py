"""Shared fixtures: the built-in example machine and task, and the machine with its load."""

from __future__ import annotations

from pathlib import Path

import pytest

from hydrotraj import config
from hydrotraj.config import TaskSpec
from hydrotraj.machine import Machine
from hydrotraj.machine import example_machine as build_example_machine
from hydrotraj.model import LoadedModel, attach_load

DATA = Path(__file__).parent / "data"


@pytest.fixture(scope="session")
def data_dir() -> Path:
    return DATA


@pytest.fixture(scope="session")
def example_machine() -> Machine:
    return build_example_machine()


@pytest.fixture(scope="session")
def example_task() -> TaskSpec:
    source = "example task.yaml"
    return config.task_from_dict(
        config.parse_yaml(config.example_text("task.yaml"), source), source
    )


@pytest.fixture(scope="session")
def example_loaded(example_machine: Machine, example_task: TaskSpec) -> LoadedModel:
    return attach_load(example_machine.chain, example_task.load, example_machine.load_link)
