"""The layer order of docs/architecture.md, enforced: every module imports only from those
above it in the listing.

The listing is read from the document itself (its first code block), so the document and the
code cannot drift apart: a module missing from the listing, or an import of a module listed
below, fails here. Within a package, the submodules listed are in order too; those not
listed (helpers such as ``files/atomic``) may be imported by any module of their package.

Imports under ``if TYPE_CHECKING:`` are annotations only and are not counted. One seam may
reach down the order at run time: the notebook entry points (``plot``, ``figure_kinds``,
``_repr_html_``, ``_repr_png_``) import the report's figures and notebook views inside the
method.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

ROOT = Path(__file__).parents[1]
PACKAGE = ROOT / "src" / "hydrotraj"
SEAM_METHODS = {"plot", "figure_kinds", "_repr_html_", "_repr_png_"}
SEAM_MODULES = {"hydrotraj.report.figures", "hydrotraj.report.notebook"}
ENTRY_POINTS = {"hydrotraj", "hydrotraj.__main__", "hydrotraj.cli"}
"""The package's own ``__init__`` (version only), ``python -m`` and the CLI: above it all."""


def listing() -> list[tuple[str, list[str]]]:
    """[(top-level unit, [its listed submodules in order])] from the architecture document:
    ``("plant", ["chain", "coupling", ...])``, ``("errors", [])``."""
    text = (ROOT / "docs" / "architecture.md").read_text(encoding="utf-8")
    block = text.split("```", 2)[1]
    units: list[tuple[str, list[str]]] = []
    for line in block.splitlines():
        match = re.match(r"^( {0,2})([a-z_]+(?:/|(?:, [a-z_]+)+)?)(?=\s|$)", line)
        if match is None:
            continue
        indent, name = match.groups()
        if indent and units and units[-1][0].endswith("/"):
            units[-1][1].append(name.rstrip("/"))
        elif not indent:
            for part in name.split(", "):
                units.append((part, []))
    return units


def _rank() -> dict[str, tuple[int, int]]:
    """Each listed module's (unit position, position within its package) by dotted name."""
    rank: dict[str, tuple[int, int]] = {}
    for i, (unit, subs) in enumerate(listing()):
        name = "hydrotraj." + unit.rstrip("/")
        rank[name] = (i, -1)
        for j, sub in enumerate(subs):
            rank[f"{name}.{sub}"] = (i, j)
    # The leaves listed on one line are one layer.
    leaves = [u for u, _ in listing()[:4]]
    for leaf in leaves:
        rank["hydrotraj." + leaf] = (0, -1)
    return rank


def _modules() -> list[str]:
    return [
        ".".join(path.relative_to(PACKAGE.parent).with_suffix("").parts).removesuffix(".__init__")
        for path in sorted(PACKAGE.rglob("*.py"))
    ]


def _placed(module: str, rank: dict[str, tuple[int, int]]) -> tuple[str, tuple[int, int]]:
    """The listed module or package that ``module`` belongs to, and its rank."""
    parts = module.split(".")
    for n in range(len(parts), 1, -1):
        name = ".".join(parts[:n])
        if name in rank:
            return name, rank[name]
    raise KeyError(module)


def _runtime_imports(path: Path) -> list[tuple[str, str | None]]:
    """(imported hydrotraj module, the function it is imported in or None) outside
    ``if TYPE_CHECKING:`` blocks."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    found: list[tuple[str, str | None]] = []

    def visit(node: ast.AST, function: str | None) -> None:
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            for child in node.orelse:
                visit(child, function)
            return
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
            function = node.name
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            if node.module == "hydrotraj":
                found.extend((f"hydrotraj.{a.name}", function) for a in node.names)
            elif node.module.startswith("hydrotraj."):
                found.append((node.module, function))
        elif isinstance(node, ast.Import):
            found.extend((a.name, function) for a in node.names if a.name.startswith("hydrotraj"))
        for child in ast.iter_child_nodes(node):
            visit(child, function)

    visit(tree, None)
    return found


def test_every_module_is_in_the_listing() -> None:
    rank = _rank()
    missing = []
    for module in _modules():
        if module in ENTRY_POINTS:
            continue
        try:
            _placed(module, rank)
        except KeyError:
            missing.append(module)
    assert missing == []


def test_every_import_goes_up_the_listing() -> None:
    rank = _rank()
    wrong = []
    for path in sorted(PACKAGE.rglob("*.py")):
        module = _modules()[sorted(PACKAGE.rglob("*.py")).index(path)]
        if module in ENTRY_POINTS:
            continue
        home, (layer, position) = _placed(module, rank)
        for imported, function in _runtime_imports(path):
            if imported == "hydrotraj.__version__" or imported in ENTRY_POINTS - {"hydrotraj"}:
                continue
            if imported == "hydrotraj":
                continue
            target, (t_layer, t_position) = _placed(imported, rank)
            if target == home or module.startswith(target + "."):
                continue  # within its own module or package: free, see below
            same_package = t_layer == layer and t_position >= 0 and position >= 0
            if t_layer < layer or (same_package and t_position < position):
                continue
            if t_layer == layer and (t_position < 0 or position < 0):
                continue  # a package's unlisted helper, or the package from its members
            if function in SEAM_METHODS and imported in SEAM_MODULES:
                continue
            wrong.append(f"{module} imports {imported}" + (f" in {function}()" if function else ""))
    assert wrong == []


def test_the_listing_is_read_as_meant() -> None:
    """The parser of the listing itself: the leaves first, the pipeline in order, the
    packages with their submodules."""
    units = dict(listing())
    names = [u for u, _ in listing()]
    assert names[:4] == ["errors", "text", "units", "splines"]
    assert names.index("plant/") < names.index("physics/") < names.index("limits/")
    assert names.index("api") < names.index("study/") < names.index("report/") < names.index("cli")
    assert units["plant/"][:2] == ["chain", "coupling"]
    assert "circuits" in units["physics/"]
