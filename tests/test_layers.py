"""The house rules, as tests: which layer may import which, and no private names across modules.

Layers, bottom to top (docs/getting-started.md, "Layers"):

* ``predictors`` takes plain arrays: it imports nothing from ``ship_env`` or ``agents``;
* ``ship_env`` imports nothing from ``agents``;
* ``ship_env.motion`` and ``ship_env.envs`` import nothing from ``ship_env.studies``
  (the papers' studies sit on top of the library, not under it);
* the library modules of ``agents`` import nothing from ``agents.cli``;
* no module imports another module's ``_private`` name;
* the module import graph has no cycles (imports under ``if TYPE_CHECKING:`` excepted).

Imports are read from the source with :mod:`ast` (also those inside functions), so a
late import cannot hide a dependency. ``test_each_rule_can_fail`` runs the same checker
on a small made-up tree that breaks every rule once.
"""

from __future__ import annotations

import ast
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("predictors", "ship_env", "agents")

# (importer prefix, forbidden imported prefix, why)
FORBIDDEN = (
    ("predictors", "ship_env", "predictors takes plain arrays"),
    ("predictors", "agents", "predictors takes plain arrays"),
    ("ship_env", "agents", "the library does not know its users"),
    ("ship_env.motion", "ship_env.studies", "the motion core does not stand on a study"),
    ("ship_env.envs", "ship_env.studies", "the envs do not stand on a study"),
)


def _module_name(root: Path, path: Path) -> str:
    parts = list(path.relative_to(root).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _is_package(root: Path, module: str) -> bool:
    return (root / module.replace(".", "/") / "__init__.py").exists()


def _resolve(module: str, node: ast.ImportFrom, root: Path) -> str:
    """The absolute module an ``from X import ...`` names (relative imports resolved)."""
    if not node.level:
        return node.module or ""
    package = module if _is_package(root, module) else module.rpartition(".")[0]
    base = package.split(".")[: len(package.split(".")) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def _type_checking_nodes(tree: ast.AST) -> set[int]:
    """ids of import nodes under ``if TYPE_CHECKING:`` (typing only, never executed)."""
    ids: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            ids.update(id(n) for n in ast.walk(node) if isinstance(n, (ast.Import, ast.ImportFrom)))
    return ids


def read_imports(root: Path, packages: tuple[str, ...] = PACKAGES):
    """Yield (module, imported module, imported name or None, line, typing-only) for every import."""
    for package in packages:
        for path in sorted((root / package).rglob("*.py")):
            module = _module_name(root, path)
            tree = ast.parse(path.read_text(), filename=str(path))
            typing_only = _type_checking_nodes(tree)
            for node in ast.walk(tree):
                if isinstance(node, ast.Import):
                    for alias in node.names:
                        yield module, alias.name, None, node.lineno, id(node) in typing_only
                elif isinstance(node, ast.ImportFrom):
                    target = _resolve(module, node, root)
                    for alias in node.names:
                        sub = f"{target}.{alias.name}"
                        if _is_package(root, sub) or (root / (sub.replace(".", "/") + ".py")).exists():
                            yield module, sub, None, node.lineno, id(node) in typing_only
                        else:
                            yield module, target, alias.name, node.lineno, id(node) in typing_only


def _within(module: str, prefix: str) -> bool:
    return module == prefix or module.startswith(prefix + ".")


def _find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return stack[stack.index(nxt):] + [nxt]
            if nxt not in state:
                found = visit(nxt)
                if found:
                    return found
        stack.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state:
            found = visit(node)
            if found:
                return found
    return None


def layer_violations(root: Path, packages: tuple[str, ...] = PACKAGES) -> list[str]:
    """Every broken house rule in the tree under ``root``, one line each."""
    found: dict[str, None] = {}  # ordered set: one line per broken import, however many names it takes
    graph: dict[str, set[str]] = {}
    for module, target, name, line, typing_only in read_imports(root, packages):
        where = f"{module}:{line}"
        for importer, forbidden, why in FORBIDDEN:
            if _within(module, importer) and _within(target, forbidden):
                found[f"{where} imports {target} ({why})"] = None
        if _within(module, "agents") and not _within(module, "agents.cli") and _within(target, "agents.cli"):
            found[f"{where} imports {target} (agents' library modules do not depend on the CLI)"] = None
        if name is not None and name.startswith("_") and not name.startswith("__") and target != module:
            found[f"{where} imports the private name {name} from {target}"] = None
        if not typing_only and target.split(".")[0] in packages and target != module:
            # A module's own parent packages are loaded before it anyway: not a dependency edge.
            if not _within(module, target):
                graph.setdefault(module, set()).add(target)
    cycle = _find_cycle(graph)
    if cycle:
        found["import cycle: " + " -> ".join(cycle)] = None
    return list(found)


def private_attribute_uses(root: Path, packages: tuple[str, ...] = PACKAGES) -> list[str]:
    """``module._name`` of one of ``packages``' modules reached through the module object."""
    found = []
    for package in packages:
        for path in sorted((root / package).rglob("*.py")):
            tree = ast.parse(path.read_text())
            modules = set()
            for node in ast.walk(tree):
                if isinstance(node, ast.Import):
                    modules.update((a.asname or a.name).split(".")[0] for a in node.names
                                   if a.name.split(".")[0] in packages)
                elif isinstance(node, ast.ImportFrom):
                    target = _resolve(_module_name(root, path), node, root)
                    for alias in node.names:
                        if _is_package(root, f"{target}.{alias.name}") or \
                                (root / f"{target}.{alias.name}".replace(".", "/")).with_suffix(".py").exists():
                            modules.add(alias.asname or alias.name)
            for node in ast.walk(tree):
                if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) \
                        and node.value.id in modules and node.attr.startswith("_") and not node.attr.startswith("__"):
                    found.append(f"{_module_name(root, path)}:{node.lineno} uses {node.value.id}.{node.attr}")
    return found


def test_the_house_keeps_its_rules():
    assert layer_violations(ROOT) == []
    assert private_attribute_uses(ROOT) == []


def _write(root: Path, files: dict[str, str]) -> None:
    for name, text in files.items():
        path = root / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(textwrap.dedent(text))


@pytest.mark.parametrize("files, expected", [
    ({"predictors/kalman.py": "from ship_env.sea import SeaState\n"}, "predictors takes plain arrays"),
    ({"predictors/kalman.py": "import agents.rules\n"}, "predictors takes plain arrays"),
    ({"ship_env/sea.py": "def f():\n    from agents.benchmark import run\n"}, "does not know its users"),
    ({"ship_env/motion/designs.py": "from ship_env.studies.sensitivity import bank\n"},
     "motion core does not stand on a study"),
    ({"ship_env/envs/task.py": "from ship_env.studies import predictability\n"}, "envs do not stand on a study"),
    ({"agents/benchmark.py": "from agents.cli.args import write\n"}, "do not depend on the CLI"),
    ({"ship_env/motion/deck.py": "from ship_env.statespace import _psd_factor\n"}, "private name _psd_factor"),
    ({"ship_env/a.py": "import ship_env.b\n", "ship_env/b.py": "from ship_env.a import x\n"}, "import cycle"),
])
def test_each_rule_can_fail(tmp_path, files, expected):
    """Each rule, broken once in a made-up tree, is reported (and a clean tree is not)."""
    skeleton = {f"{p}/__init__.py": "" for p in ("predictors", "ship_env", "ship_env/motion", "ship_env/envs",
                                                 "ship_env/studies", "agents", "agents/cli")}
    skeleton.update({"ship_env/sea.py": "SeaState = 1\n", "ship_env/statespace.py": "_psd_factor = 1\n",
                     "ship_env/studies/sensitivity.py": "bank = 1\n", "ship_env/studies/predictability.py": "",
                     "agents/cli/args.py": "write = 1\n", "agents/rules.py": "", "agents/benchmark.py": "run = 1\n",
                     "ship_env/a.py": "x = 1\n", "ship_env/b.py": ""})
    _write(tmp_path, skeleton)
    assert layer_violations(tmp_path) == []
    _write(tmp_path, files)
    violations = layer_violations(tmp_path)
    assert any(expected in v for v in violations), violations


def test_private_attribute_through_a_module_is_caught(tmp_path):
    _write(tmp_path, {"ship_env/__init__.py": "", "predictors/__init__.py": "", "agents/__init__.py": "",
                      "ship_env/motion.py": "_cache = {}\n",
                      "ship_env/user.py": "from ship_env import motion\nmotion._cache.clear()\n"})
    assert private_attribute_uses(tmp_path) == ["ship_env.user:2 uses motion._cache"]
