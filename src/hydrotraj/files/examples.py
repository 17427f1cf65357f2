"""The built-in example, shipped inside the package: a 5-DOF loader crane and its task."""

from __future__ import annotations

from importlib import resources

EXAMPLE = "loader_crane"
MACHINE_SOURCE = "example machine.yaml"
TASK_SOURCE = "example task.yaml"


def example_text(name: str) -> str:
    """Text of the built-in example's ``machine.yaml`` or ``task.yaml``."""
    return resources.files("hydrotraj").joinpath(f"examples/{EXAMPLE}/{name}").read_text("utf-8")
