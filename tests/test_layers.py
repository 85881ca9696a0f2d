"""The package's shape: layers without import circles, imports at module top, a light start-up,
a face (version, main names), and no pointers to text a user cannot see."""

from __future__ import annotations

import ast
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import rail_mbs

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "rail_mbs"
# Lazily imported on purpose: heavy or optional, and not needed by every command.
LAZY = ("exudyn", "matplotlib", "distributed", "scipy.signal", "scipy.optimize",
        "scipy.integrate")


def _module_name(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path: Path):
    """(imported rail_mbs module or name, inside a function?) for every import of ``path``."""
    name = _module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out = []

    def visit(node, in_function):
        for child in ast.iter_child_nodes(node):
            nested = in_function or isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef))
            if isinstance(child, ast.ImportFrom):
                if child.level:
                    base = package.split(".")[:len(package.split(".")) - (child.level - 1)]
                    target = ".".join(base + ([child.module] if child.module else []))
                else:
                    target = child.module or ""
                for alias in child.names:
                    full = f"{target}.{alias.name}"
                    is_module = (ROOT / (full.replace(".", "/") + ".py")).exists() or \
                        (ROOT / full.replace(".", "/")).is_dir()
                    out.append((full if is_module else target, in_function))
            elif isinstance(child, ast.Import):
                out.extend((a.name, in_function) for a in child.names)
            visit(child, nested)

    visit(ast.parse(path.read_text(encoding="utf-8")), False)
    return out


MODULES = sorted(PACKAGE.rglob("*.py"))


def test_no_function_level_imports_of_the_package_itself():
    found = [f"{p.relative_to(ROOT)}: {target}" for p in MODULES
             for target, local in _imports(p) if local and target.startswith("rail_mbs")]
    assert not found, "imports of rail_mbs modules inside functions: " + ", ".join(found)


def _graph():
    graph = {}
    for p in MODULES:
        graph[_module_name(p)] = {t for t, _ in _imports(p) if t.startswith("rail_mbs.")
                                  and t != _module_name(p)}
    return graph


def _cycles(graph):
    index, low, stack, on, out = {}, {}, [], set(), []

    def connect(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
            if w not in graph:
                continue
            if w not in index:
                connect(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                out.append(sorted(component))

    for v in graph:
        if v not in index:
            connect(v)
    return out


def test_no_import_circles_between_modules_or_subpackages():
    graph = _graph()
    graph.pop("rail_mbs", None)   # the face imports from every layer, nobody imports it
    assert _cycles(graph) == []
    layers = {}
    for module, targets in graph.items():
        a = ".".join(module.split(".")[:2])
        for t in targets:
            b = ".".join(t.split(".")[:2])
            if a != b and b != "rail_mbs.__init__":
                layers.setdefault(a, set()).add(b)
    assert _cycles(layers) == []


def test_the_cycle_finder_finds_a_circle():
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


def test_the_frequency_domain_commands_import_no_heavy_dependency():
    code = ("import sys\nfrom rail_mbs.cli import main\n"
            "status = main(['ride', '--speeds', '300,350', '--json'])\n"
            f"print(status, [m for m in {LAZY!r} if m in sys.modules])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=ROOT, check=True).stdout.strip().splitlines()[-1]
    assert out == "0 []"


def test_the_face_version_and_main_names():
    assert re.fullmatch(r"\d+\.\d+\.\d+", rail_mbs.__version__)
    for name in ("Vehicle", "LinearModel", "load_spectrum", "pem_psd", "ride_indices",
                 "Scenario", "simulate", "PSDResult", "load_simulation", "compare_with_pem",
                 "run_sweep", "design_isolator", "reproduce"):
        assert callable(getattr(rail_mbs, name)), name
    out = subprocess.run([sys.executable, "-m", "rail_mbs", "--version"], capture_output=True,
                         text=True, cwd=ROOT)
    assert out.returncode == 0 and out.stdout.strip() == f"rail-mbs {rail_mbs.__version__}"
    # the README's example, with one import
    vehicle = rail_mbs.Vehicle.load()
    result = rail_mbs.pem_psd(rail_mbs.LinearModel.from_vehicle(vehicle),
                              rail_mbs.load_spectrum("german-high"), 350.0)
    w = rail_mbs.ride_indices(f_hz=result.f_hz, psd=result["centre"]).sperling
    assert 1.0 < w < 4.0
    assert result.meta["vehicle_digest"] == vehicle.digest
    # one speed or several (km/h), the same PSDs; reprs print plain numbers
    model = rail_mbs.LinearModel.from_vehicle(vehicle)
    both = rail_mbs.pem_psd(model, rail_mbs.load_spectrum("german-high"), np.array([300., 350.]))
    assert [r.speed_kmh for r in both] == [300.0, 350.0]
    np.testing.assert_array_equal(both[1]["centre"], result["centre"])
    modes = rail_mbs.modal_analysis(model.M, model.C, model.K, model.dofs)
    assert "np.float64" not in repr(modes[0]) and "np.float64" not in repr(
        rail_mbs.ride_indices(f_hz=result.f_hz, psd=result["centre"]))


def _defined_names(path: Path) -> set:
    """Names a module binds at its top level (definitions and assignments, not imports)."""
    out = set()
    for node in ast.parse(path.read_text(encoding="utf-8")).body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            out.add(node.name)
        elif isinstance(node, ast.Assign):
            out |= {t.id for t in node.targets if isinstance(t, ast.Name)}
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            out.add(node.target.id)
    return out


def test_every_subpackage_exports_its_public_names():
    """A public name a module defines (in its ``__all__``) is importable from its subpackage;
    a name several modules define (each sweep engine's ``evaluate_case``) from the first."""
    import importlib

    for package in sorted(p for p in PACKAGE.iterdir() if (p / "__init__.py").is_file()):
        if package.name == "cli":
            continue
        sub = importlib.import_module(f"rail_mbs.{package.name}")
        seen = set()
        for path in sorted(package.glob("[!_]*.py")):
            module = importlib.import_module(f"rail_mbs.{package.name}.{path.stem}")
            defined = _defined_names(path)
            for name in getattr(module, "__all__", ()):
                if name not in defined:
                    continue   # imported there, defined elsewhere
                assert name in sub.__all__, f"{sub.__name__} does not export {name}"
                if name not in seen:
                    seen.add(name)
                    assert getattr(sub, name) is getattr(module, name), f"{sub.__name__}.{name}"


_HIDDEN = re.compile(r"\bSPEC\b|EXUDYN_NOTES|shared/|\b[Ii]ssue \d|[Ii]ssue's|DEVELOPERS\.md")


def test_user_facing_text_cites_nothing_a_user_cannot_see():
    files = [p for d in ("rail_mbs", "models", "irregularity", "docs", "scripts", "tests")
             for p in (ROOT / d).rglob("*") if p.is_file() and p.suffix in
             (".py", ".toml", ".md", ".csv", ".txt")] + [ROOT / "README.md", ROOT / "pyproject.toml"]
    found = []
    for p in files:
        if p == Path(__file__).resolve():
            continue
        for n, line in enumerate(p.read_text(encoding="utf-8").splitlines(), 1):
            if _HIDDEN.search(line):
                found.append(f"{p.relative_to(ROOT)}:{n}: {line.strip()[:80]}")
    assert not found, "\n".join(found)


def test_theory_document_has_the_cited_sections():
    text = (ROOT / "docs" / "theory.md").read_text(encoding="utf-8")
    cited = set()
    for p in MODULES:
        cited |= set(re.findall(r"docs/theory\.md §(\d)", p.read_text(encoding="utf-8")))
    assert cited, "the package cites docs/theory.md"
    for section in sorted(cited):
        assert re.search(rf"^## §{section} ", text, re.M), f"§{section} missing"


def test_tf_to_ss_realises_the_transfer_function():
    from rail_mbs.linear.covariance import tf_to_ss

    s = 1j * np.geomspace(0.05, 50.0, 11)
    for num, den in [([1.0, 2.0], [1.0, 3.0, 5.0]), ([2.0, 1.0, 3.0], [4.0, 1.0, 2.0]),
                     ([0.5], [1.0, 0.2, 0.3, 0.1]), ([3.0], [2.0])]:
        A, B, C, D = tf_to_ss(num, den)
        h = [(C @ np.linalg.solve(x * np.eye(len(A)) - A, B) + D)[0, 0] if len(A) else D[0, 0]
             for x in s]
        np.testing.assert_allclose(h, np.polyval(num, s) / np.polyval(den, s), rtol=1e-12)
    with pytest.raises(ValueError, match="improper"):
        tf_to_ss([1.0, 0.0, 0.0], [1.0, 1.0])


@pytest.mark.slow
def test_the_readme_python_example_runs_with_one_import():
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    code = re.search(r"```python\n(.+?)\n```", text, flags=re.S).group(1)
    assert code.splitlines()[0].startswith("from rail_mbs import ")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 0, out.stderr[-2000:]
    lines = out.stdout.strip().splitlines()
    assert 1.0 < float(lines[0]) < 4.0 and "centre" in lines[1]


# ------------------------------------------------------------------------------ one vocabulary
VOCABULARY = PACKAGE / "vehicle" / "outputs.py"


def _literal(node):
    try:
        return ast.literal_eval(node)
    except (ValueError, TypeError, SyntaxError, MemoryError, RecursionError):
        return None


def _vocabulary_redefinitions(path: Path) -> list:
    """Literals in ``path`` that spell out the point tuple, the bands or the output titles
    instead of importing them from rail_mbs.vehicle.outputs."""
    from rail_mbs.vehicle.outputs import BANDS_HZ, OUTPUT_TITLES, POINTS

    points, bands = list(POINTS), [list(b) for b in BANDS_HZ]
    titles = set(OUTPUT_TITLES.values())
    where = path.relative_to(ROOT) if path.is_relative_to(ROOT) else path.name
    found = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, (ast.Tuple, ast.List)):
            value = _literal(node)
            if value is None:
                continue
            value = [list(v) if isinstance(v, (tuple, list)) else v for v in value]
            if value == points:
                found.append(f"{where}:{node.lineno}: the point tuple")
            elif value == bands:
                found.append(f"{where}:{node.lineno}: the bands")
        elif isinstance(node, ast.Dict):
            value = _literal(node)
            if isinstance(value, dict) and len(titles & set(map(str, value.values()))) >= 3:
                found.append(f"{where}:{node.lineno}: the output titles")
    return found


def test_points_bands_and_titles_are_defined_once():
    found = [f for p in MODULES if p != VOCABULARY for f in _vocabulary_redefinitions(p)]
    assert not found, "import these from rail_mbs.vehicle.outputs:\n" + "\n".join(found)


def test_the_vocabulary_rule_finds_a_redefinition(tmp_path):
    probe = tmp_path / "probe.py"
    probe.write_text('POINTS = ("centre", "leading", "trailing")\nB = [(0.3, 3.0), (3.0, 20.0)]\n'
                     'T = {"centre": "car body centre", "leading": "above leading bogie",\n'
                     '     "trailing": "above trailing bogie"}\n', encoding="utf-8")
    found = _vocabulary_redefinitions(probe)
    assert [f.split(": ", 1)[1] for f in found] == ["the point tuple", "the bands",
                                                    "the output titles"]


# ------------------------------------------------------------------------------ module size
#: Longest module, lines: a module past it holds more than one concern.
MAX_MODULE_LINES = 700
#: Modules over the limit that are yet to be split, with the length they must not pass; an
#: entry must go once its module is split (the test below fails on a stale entry).
TO_SPLIT = {"rail_mbs/isolator/design.py": 800, "rail_mbs/isolator/model.py": 760,
            "rail_mbs/track/profile.py": 890, "rail_mbs/vehicle/definition.py": 760,
            "rail_mbs/mbs/result.py": 710}


def test_no_module_is_over_the_size_limit():
    lengths = {str(p.relative_to(ROOT)): len(p.read_text(encoding="utf-8").splitlines())
               for p in MODULES}
    long = {m: n for m, n in lengths.items() if n > TO_SPLIT.get(m, MAX_MODULE_LINES)}
    assert not long, f"modules over {MAX_MODULE_LINES} lines (split them): {long}"
    stale = [m for m in TO_SPLIT if lengths.get(m, 0) <= MAX_MODULE_LINES]
    assert not stale, f"split already, remove from TO_SPLIT: {stale}"
