"""Cold start: the CLI as whole processes, the package's import time, and who imports what.

- Whole processes (median of several runs after one warm-up, files in the OS cache):
  ``python -c pass`` (the interpreter's floor), ``python -c "import numpy, pinocchio,
  yaml"`` (the floor of anything that reads YAML and runs Pinocchio: the goal's reference),
  ``python -c "import hydrotraj"``, ``hydrotraj --help``, ``hydrotraj check machine.yaml
  task.yaml --json`` on the example (written by ``hydrotraj example --write``) and
  ``hydrotraj demo --json``.
- Where ``check --json`` spends its time, in process: imports, load_case (YAML, validation,
  model, IK), evaluate (both durations), JSON.
- The import time of ``hydrotraj`` (in process, perf_counter around the import) and the
  packages it spends it in (``python -X importtime``, self times summed by top-level package).
- Which heavy modules each command imports: matplotlib, pandas, pyarrow, dask, toppra, …
  may only be imported by the commands that need them.

Run: ``.venv/bin/python benchmarks/bench_cold_start.py [--repeats 7] [--json out.json]``.
"""

from __future__ import annotations

import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _harness import (
    Goal,
    console,
    goal_table,
    parse_args,
    print_machine,
    write_goals,
)
from rich.table import Table

PYTHON = sys.executable
CHECK_GOAL = 1.5
"""check --json within this factor of the reference floor."""
REFERENCE = 'python -c "import numpy, pinocchio, yaml"'
CHECK = "hydrotraj check machine.yaml task.yaml --json"
DEMO = "hydrotraj demo --json"
CACHED, UNCACHED = "cached", "not written"

# Modules some commands need and others must not pay for.
HEAVY = (
    "matplotlib",
    "pandas",
    "pyarrow",
    "dask",
    "distributed",
    "toppra",
    "PIL",
    "jinja2",
    "roboticstoolbox",
    "scipy.interpolate",
    "scipy.linalg",
    "scipy.optimize",
    "scipy.sparse",
    "scipy.special",
    "pinocchio",
    "pint",
    "pydantic",
)
CLI = {"pydantic"}  # typer itself imports pydantic
CONFIG = {"pydantic"}  # reading and validating YAML files; pint only for rare unit names
PIPELINE = CONFIG | {"pinocchio"}

MODULES_CHILD = """
import json, sys
argv, out = json.loads(sys.argv[1]), sys.argv[2]
if argv == ["<import>"]:
    import hydrotraj
else:
    sys.argv = ["hydrotraj", *argv]
    from hydrotraj.cli import main
    try:
        main()
    except SystemExit:
        pass
with open(out, "w") as f:
    json.dump(sorted(sys.modules), f)
"""

IMPORT_CHILD = """
import importlib, sys, time
start = time.perf_counter()
importlib.import_module(sys.argv[1])
print(time.perf_counter() - start)
"""
IMPORTS = ("hydrotraj", "hydrotraj.cli", "hydrotraj.api")

PHASES_CHILD = """
import json, sys, time
machine, task = sys.argv[1], sys.argv[2]
marks = [("start", time.perf_counter())]
import hydrotraj.cli
marks.append(("import hydrotraj.cli (typer, ...)", time.perf_counter()))
from hydrotraj import api
marks.append(("import hydrotraj.api (the analysis stack)", time.perf_counter()))
case = api.load_case(machine, task)
marks.append(("load_case: YAML, validation, plant", time.perf_counter()))
case.path()
marks.append(("IK at the path points", time.perf_counter()))
runs = [api.check(case, s) for s in case.task.durations_s]
marks.append((f"check x{len(runs)} (trajectory ... verdict, shortest)", time.perf_counter()))
from hydrotraj.report.files import to_json, verdicts_document
text = to_json(verdicts_document(case, runs))
marks.append(("JSON document (import + render)", time.perf_counter()))
print(json.dumps([(name, t - marks[i][1]) for i, (name, t) in enumerate(marks[1:])]))
"""


def hydrotraj_exe() -> str:
    candidate = Path(PYTHON).parent / "hydrotraj"
    return str(candidate) if candidate.exists() else (shutil.which("hydrotraj") or "hydrotraj")


def run_checked(cmd: list[str], env: dict[str, str]) -> tuple[float, float]:
    """(wall, CPU) seconds of one whole process; CPU = the child's user + system time."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    proc = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env)
    elapsed = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        raise RuntimeError(f"{cmd} failed ({proc.returncode}): {proc.stderr.decode()[-500:]}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return elapsed, cpu


def wall_round_robin(
    runs: dict[tuple[str, str], tuple[list[str], dict[str, str]]], repeats: int
) -> dict[tuple[str, str], tuple[list[float], list[float]]]:
    """Wall and CPU times of every (command, mode), one run of each per round, 1 warm-up round."""
    out: dict[tuple[str, str], tuple[list[float], list[float]]] = {k: ([], []) for k in runs}
    for i in range(repeats + 1):
        for key, (cmd, env) in runs.items():
            elapsed, cpu = run_checked(cmd, env)
            if i:
                out[key][0].append(elapsed)
                out[key][1].append(cpu)
    return out


def modules_of(argv: list[str], workdir: Path, env: dict[str, str]) -> set[str]:
    out = workdir / "modules.json"
    subprocess.run(
        [PYTHON, "-c", MODULES_CHILD, json.dumps(argv), str(out)],
        check=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        cwd=workdir,
        env=env,
    )
    return set(json.loads(out.read_text()))


def import_breakdown(module: str, env: dict[str, str]) -> list[tuple[str, float]]:
    """Self import time (s) by top-level package for ``import module``, one run."""
    proc = subprocess.run(
        [PYTHON, "-X", "importtime", "-c", f"import {module}"],
        capture_output=True,
        text=True,
        check=True,
        env=env,
    )
    by_package: dict[str, float] = defaultdict(float)
    for line in proc.stderr.splitlines():
        if not line.startswith("import time:") or "self [us]" in line:
            continue
        head, _cumulative, name = line.split("|")
        by_package[name.strip().split(".")[0]] += int(head.split(":")[1]) / 1e6
    return sorted(by_package.items(), key=lambda kv: -kv[1])


def describe(allowed: set[str]) -> str:
    """A set of allowed modules, with the analysis stack named as such."""
    if allowed >= PIPELINE:
        return ", ".join(["analysis stack", *sorted(allowed - PIPELINE)])
    return ", ".join(sorted(allowed)) or "none"


def main() -> None:
    args = parse_args(__doc__.splitlines()[0], repeats=7)
    print_machine("Machine")
    exe = hydrotraj_exe()
    goals: list[Goal] = []
    with tempfile.TemporaryDirectory(prefix="hydrotraj-bench-") as tmp:
        work = Path(tmp)
        subprocess.run(
            [exe, "example", "--write", str(work / "example")],
            check=True,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        machine, task = str(work / "example" / "machine.yaml"), str(work / "example" / "task.yaml")

        # ---- whole processes, in two bytecode modes
        cached = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
        cached["PYTHONPYCACHEPREFIX"] = str(work / "pycache")  # never writes into src/
        uncached = {**os.environ, "PYTHONDONTWRITEBYTECODE": "1"}
        modes = {CACHED: cached, UNCACHED: uncached}
        commands = {
            "python -c pass": [PYTHON, "-c", "pass"],
            REFERENCE: [PYTHON, "-c", "import numpy, pinocchio, yaml"],
            'python -c "import hydrotraj"': [PYTHON, "-c", "import hydrotraj"],
            'python -c "import hydrotraj.api"': [PYTHON, "-c", "import hydrotraj.api"],
            "hydrotraj --help": [exe, "--help"],
            CHECK: [exe, "check", machine, task, "--json"],
            DEMO: [exe, "demo", "--json"],
        }
        for cmd in commands.values():  # fill the bytecode cache
            run_checked(cmd, cached)
        results = wall_round_robin(
            {
                (name, mode): (cmd, env)
                for name, cmd in commands.items()
                for mode, env in modes.items()
            },
            args.repeats,
        )
        table = Table(
            title=f"Whole processes (median of {args.repeats} after 1 warm-up, round-robin; "
            "CPU = the process's user + system time)",
            title_justify="left",
        )
        for col in ("command", "bytecode", "wall median", "wall min", "wall max", "CPU median"):
            table.add_column(col, justify="left" if col in ("command", "bytecode") else "right")
        for (name, mode), (walls, cpus) in results.items():
            table.add_row(
                name,
                mode,
                f"{statistics.median(walls) * 1e3:.0f} ms",
                f"{min(walls) * 1e3:.0f} ms",
                f"{max(walls) * 1e3:.0f} ms",
                f"{statistics.median(cpus) * 1e3:.0f} ms",
            )
        console.print(table)
        console.print(
            f"bytecode '{CACHED}': .pyc files are written once and reused (PYTHONPYCACHEPREFIX in "
            f"a temporary folder), as after a pip install; '{UNCACHED}': "
            "PYTHONDONTWRITEBYTECODE=1 as set in this sandbox and its CI, so hydrotraj's own "
            "sources (editable install, no __pycache__) are compiled again by every process."
        )

        def median_of(name: str, mode: str = CACHED) -> float:
            return statistics.median(results[(name, mode)][0])

        floor = median_of("python -c pass")
        reference = median_of(REFERENCE)
        check_s, demo_s = median_of(CHECK), median_of(DEMO)
        goals.append(
            Goal(
                f"hydrotraj check --json (example), whole process, vs {REFERENCE}",
                f"{check_s / reference:.2f}×",
                f"≤ {CHECK_GOAL:g}×",
                check_s <= CHECK_GOAL * reference,
                f"{check_s * 1e3:.0f} ms vs {reference * 1e3:.0f} ms, bytecode cached; "
                f"{median_of(CHECK, UNCACHED) * 1e3:.0f} ms vs "
                f"{median_of(REFERENCE, UNCACHED) * 1e3:.0f} ms with PYTHONDONTWRITEBYTECODE=1",
            )
        )
        goals.append(
            Goal(
                "hydrotraj demo --json, whole process (info)",
                f"{demo_s * 1e3:.0f} ms",
                "(no target)",
                None,
                f"{median_of(DEMO, UNCACHED) * 1e3:.0f} ms with PYTHONDONTWRITEBYTECODE=1",
            )
        )

        # ---- the report: every figure of both durations, the comparison, report.html
        report_walls = [
            run_checked([exe, "demo", "--out", str(work / f"report-{n}")], cached)[0]
            for n in range(3)
        ]
        figures = len(list((work / "report-0").rglob("*.png")))
        goals.append(
            Goal(
                "hydrotraj demo --out D: figures and report.html, whole process (info)",
                f"{statistics.median(report_walls):.2f} s",
                "(no target)",
                None,
                f"{figures} PNG figures (both durations and the comparison), median of 3",
            )
        )

        # ---- where check --json goes
        phases = []
        for _ in range(max(3, args.repeats // 2)):
            proc = subprocess.run(
                [PYTHON, "-c", PHASES_CHILD, machine, task],
                capture_output=True,
                text=True,
                check=True,
                env=cached,
            )
            phases.append(json.loads(proc.stdout))
        split = Table(
            title="Where `check --json` goes "
            f"(in process, bytecode cached, medians of {len(phases)})",
            title_justify="left",
        )
        split.add_column("phase")
        split.add_column("ms", justify="right")
        split.add_row("interpreter start-up (python -c pass)", f"{floor * 1e3:.0f}")
        inside = 0.0
        for i, (name, _) in enumerate(phases[0]):
            value = statistics.median(run[i][1] for run in phases)
            inside += value
            split.add_row(name, f"{value * 1e3:.0f}")
        split.add_row(
            "rest: typer/click dispatch, printing, interpreter exit (whole − above)",
            f"{(check_s - floor - inside) * 1e3:.0f}",
        )
        split.add_row("[bold]whole process[/]", f"[bold]{check_s * 1e3:.0f}[/]")
        console.print(split)

        # ---- import time
        import_s = {}
        for module in IMPORTS:
            import_s[module] = statistics.median(
                float(
                    subprocess.run(
                        [PYTHON, "-c", IMPORT_CHILD, module],
                        capture_output=True,
                        text=True,
                        check=True,
                        env=cached,
                    ).stdout
                )
                for _ in range(args.repeats)
            )
        imports = Table(
            title=f"Import time in a fresh process (median of {args.repeats}, bytecode cached)",
            title_justify="left",
        )
        imports.add_column("import")
        imports.add_column("ms", justify="right")
        for module, seconds in import_s.items():
            imports.add_row(module, f"{seconds * 1e3:.0f}")
        console.print(imports)
        heaviest = IMPORTS[-1]
        packages = import_breakdown(heaviest, cached)
        total_self = sum(v for _, v in packages)
        imp = Table(
            title=f"`import {heaviest}` by top-level package (-X importtime self times, one run; "
            f"the tracing inflates them: {total_self * 1e3:.0f} ms in all)",
            title_justify="left",
        )
        imp.add_column("package")
        imp.add_column("self ms", justify="right")
        imp.add_column("share", justify="right")
        for name, seconds in packages[:12]:
            imp.add_row(name, f"{seconds * 1e3:.0f}", f"{seconds / total_self:.0%}")
        console.print(imp)

        # ---- who imports what
        out_dir = work / "out"
        cases = {
            "import hydrotraj": (["<import>"], PIPELINE),
            "hydrotraj --help": (["--help"], CLI),
            "hydrotraj example --write": (["example", "--write", str(work / "ex2")], CONFIG),
            "hydrotraj check … --json": (["check", machine, task, "--json"], PIPELINE),
            "hydrotraj demo --json": (["demo", "--json"], PIPELINE),
            "hydrotraj check … --json --out D --no-figures": (
                ["check", machine, task, "--json", "--out", str(out_dir / "a"), "--no-figures"],
                PIPELINE,
            ),
            "hydrotraj check … --json --out D (figures)": (
                ["check", machine, task, "--json", "--out", str(out_dir / "b")],
                PIPELINE | {"matplotlib", "PIL"},
            ),
        }
        who = Table(
            title="Heavy modules each command imports (analysis stack: "
            + ", ".join(sorted(PIPELINE))
            + ")",
            title_justify="left",
        )
        who.add_column("command")
        who.add_column("imports (needed)")
        who.add_column("imports but does not need")
        who.add_column("ok")
        for label, (argv, allowed) in cases.items():
            loaded = modules_of(argv, work, cached)
            heavy = {m for m in HEAVY if m in loaded}
            extra = heavy - allowed
            who.add_row(
                label,
                ", ".join(sorted(heavy & allowed)) or "-",
                ", ".join(sorted(extra)) or "-",
                "[green]yes[/]" if not extra else "[bold red]no[/]",
            )
            if label.startswith(("hydrotraj check … --json", "hydrotraj demo", "hydrotraj --help")):
                goals.append(
                    Goal(
                        f"{label}: only the imports it needs",
                        ", ".join(sorted(extra)) or "none extra",
                        "no extra heavy import",
                        not extra,
                        "allowed: " + describe(allowed),
                    )
                )
        console.print(who)
        for module, seconds in import_s.items():
            goals.append(
                Goal(
                    f"import {module} (info)",
                    f"{seconds * 1e3:.0f} ms",
                    "(no target)",
                    None,
                    f"python start-up {floor * 1e3:.0f} ms on top",
                )
            )
    console.print(goal_table(goals, "Cold-start goals"))
    write_goals(args.json, "bench_cold_start", goals)


if __name__ == "__main__":
    main()
