"""Shared helpers of the benchmark scripts: timing, machine description, tables, goal verdicts.

Timing: ``time.perf_counter``, warm-up calls first, then ``repeats`` timed calls; the median is
the figure reported (min and the inter-quartile range show the spread). Candidates that are
compared with each other are timed round-robin (one call of each per round), so a change in
the machine's load during the run hits all of them alike.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from importlib import metadata
from pathlib import Path

from rich.console import Console
from rich.table import Table

# Piped output (run_all, a log file) gets a fixed width so the tables do not wrap.
console = Console(highlight=False, width=None if sys.stdout.isatty() else 120)


@dataclass(frozen=True)
class Stats:
    """Seconds per call over the timed repeats."""

    median: float
    minimum: float
    q1: float
    q3: float
    repeats: int


def _stats(samples: list[float]) -> Stats:
    samples = sorted(samples)
    if len(samples) >= 4:
        q1, _, q3 = statistics.quantiles(samples, n=4)
    else:
        q1, q3 = samples[0], samples[-1]
    return Stats(statistics.median(samples), samples[0], q1, q3, len(samples))


def measure(fn: Callable[[], object], repeats: int = 15, warmup: int = 3) -> Stats:
    """Median (and spread) of ``repeats`` timed calls of ``fn`` after ``warmup`` calls."""
    return measure_interleaved({"x": fn}, repeats, warmup)["x"]


def measure_interleaved(
    fns: dict[str, Callable[[], object]], repeats: int = 15, warmup: int = 3
) -> dict[str, Stats]:
    """Time several candidates round-robin: each round calls every candidate once."""
    for fn in fns.values():
        for _ in range(warmup):
            fn()
    samples: dict[str, list[float]] = {name: [] for name in fns}
    for _ in range(repeats):
        for name, fn in fns.items():
            start = time.perf_counter()
            fn()
            samples[name].append(time.perf_counter() - start)
    return {name: _stats(values) for name, values in samples.items()}


# --------------------------------------------------------------------------------------------
# Goals


@dataclass(frozen=True)
class Goal:
    """A measured figure against its target; ``passed`` is None when it could not be measured."""

    name: str
    measured: str
    target: str
    passed: bool | None
    note: str = ""


def verdict(passed: bool | None) -> str:
    if passed is None:
        return "[yellow]n/a[/]"
    return "[bold green]PASS[/]" if passed else "[bold red]MISS[/]"


def goal_table(goals: list[Goal], title: str = "Goals") -> Table:
    table = Table(title=title, title_justify="left")
    table.add_column("goal")
    table.add_column("measured", justify="right")
    table.add_column("target", justify="right")
    table.add_column("verdict")
    table.add_column("note")
    for g in goals:
        table.add_row(g.name, g.measured, g.target, verdict(g.passed), g.note)
    return table


def write_goals(path: str | None, script: str, goals: list[Goal]) -> None:
    """For run_all: the goals of one script as JSON."""
    if path:
        Path(path).write_text(
            json.dumps({"script": script, "goals": [asdict(g) for g in goals]}, indent=1),
            encoding="utf-8",
        )


def process_median(cmd: list[str], repeats: int) -> float:
    """Median wall time (s) of ``repeats`` runs of a whole process, after one warm-up run
    (files in the OS cache)."""
    import subprocess

    subprocess.run(cmd, capture_output=True, check=True)
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        subprocess.run(cmd, capture_output=True, check=True)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def parse_args(description: str, repeats: int = 15) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument(
        "--repeats", type=int, default=repeats, help=f"timed repeats (default {repeats})"
    )
    parser.add_argument("--json", metavar="PATH", help="also write the goal verdicts as JSON")
    return parser.parse_args()


# --------------------------------------------------------------------------------------------
# Formatting


def fmt_time(seconds: float) -> str:
    """Seconds in the unit that reads best (µs, ms, s)."""
    if seconds < 1e-3:
        return f"{seconds * 1e6:.1f} µs"
    if seconds < 1.0:
        return f"{seconds * 1e3:.2f} ms"
    return f"{seconds:.3f} s"


def fmt_spread(s: Stats) -> str:
    """Inter-quartile range relative to the median."""
    return f"±{50 * (s.q3 - s.q1) / s.median:.0f}%"


# --------------------------------------------------------------------------------------------
# The machine


def _version(dist: str) -> str:
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return "not installed"


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def _blas() -> str:
    try:
        from threadpoolctl import threadpool_info

        infos = threadpool_info()
        return "; ".join(
            f"{i.get('internal_api')} {i.get('version')} ({i.get('architecture', '?')}, "
            f"{i.get('num_threads')} threads)"
            for i in infos
        )
    except ImportError:
        import numpy as np

        blas = np.__config__.CONFIG.get("Build Dependencies", {}).get("blas", {})
        return f"{blas.get('name', '?')} {blas.get('version', '?')} (threadpoolctl not installed)"


def machine_rows() -> list[tuple[str, str]]:
    """What the figures were measured on."""
    import numpy as np  # noqa: F401  (BLAS is loaded by numpy)

    load = os.getloadavg() if hasattr(os, "getloadavg") else ("?",) * 3
    openblas_env = {k: v for k, v in os.environ.items() if k.startswith("OPENBLAS_")}
    try:
        affinity = len(os.sched_getaffinity(0))
    except AttributeError:
        affinity = os.cpu_count()
    rows = [
        ("CPU", _cpu_model()),
        ("cores", f"{os.cpu_count()} logical, {affinity} usable"),
        ("load average (1/5/15 min)", " / ".join(f"{x:.2f}" for x in load)),
        ("OS", platform.platform()),
        ("Python", f"{platform.python_implementation()} {sys.version.split()[0]}"),
        ("numpy", _version("numpy")),
        ("scipy", _version("scipy")),
        ("pinocchio (pin)", _version("pin")),
        ("roboticstoolbox-python", _version("roboticstoolbox-python")),
        ("hydrotraj", _version("hydrotraj")),
        ("BLAS", _blas()),
    ]
    if openblas_env:
        rows.append(("OPENBLAS_* env", ", ".join(f"{k}={v}" for k, v in openblas_env.items())))
    return rows


def print_machine(title: str) -> None:
    table = Table(title=title, title_justify="left", show_header=False)
    table.add_column(style="bold")
    table.add_column()
    for key, value in machine_rows():
        table.add_row(key, value)
    console.print(table)


def titled_table(title: str, first: str, *numeric: str) -> Table:
    """A left-titled table: one text column, then right-justified numeric columns."""
    table = Table(title=title, title_justify="left")
    table.add_column(first)
    for name in numeric:
        table.add_column(name, justify="right")
    return table
