"""The house's shape, checked on the source: sdf/ and fractals/ are leaves
(numpy, OpenVDB, each other's pure parts; never engine/ or ui/), and sdf/
has no import circle, function-level imports included."""

import ast
import os

import pytest

from conftest import ROOT


def _imports(package):
    """{module: {imported sibling modules}}, and the other packages imported."""
    folder = os.path.join(ROOT, package)
    graph, outside = {}, set()
    for name in sorted(os.listdir(folder)):
        if not name.endswith(".py"):
            continue
        module = name[:-3]
        graph[module] = set()
        tree = ast.parse(open(os.path.join(folder, name), encoding="utf-8").read())
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and node.level == 1:
                if node.module:
                    graph[module].add(node.module.split(".")[0])
                else:
                    graph[module].update(a.name for a in node.names)
            elif isinstance(node, ast.ImportFrom) and node.level >= 2:
                outside.add((node.module or node.names[0].name).split(".")[0])
    return graph, outside


@pytest.mark.parametrize("package,allowed", [("sdf", {"fractals", "compat", "gpu_textures"}), ("fractals", set())])
def test_leaf_packages_import_no_engine_or_ui(package, allowed):
    _graph, outside = _imports(package)
    assert outside <= allowed, "%s imports %s" % (package, sorted(outside - allowed))


def test_sdf_has_no_import_circle():
    graph, _ = _imports("sdf")
    graph = {m: {d for d in deps if d in graph and d != m} for m, deps in graph.items()}
    seen, stack = set(), []

    def visit(m):
        assert m not in stack, "import circle: %s" % " -> ".join(stack[stack.index(m):] + [m])
        if m in seen:
            return
        stack.append(m)
        for d in sorted(graph[m]):
            visit(d)
        stack.pop()
        seen.add(m)

    for m in graph:
        visit(m)


def test_every_script_parses():
    """The scripts outside the add-on (bench/, tools/, docs/research/, farm/)
    run only when someone runs them, so no other test imports them: a
    research probe once sat here with its docstring unclosed."""
    bad = []
    for folder in ("bench", "tools", "farm", os.path.join("docs", "research")):
        for base, _dirs, files in os.walk(os.path.join(ROOT, folder)):
            for name in sorted(f for f in files if f.endswith(".py")):
                path = os.path.join(base, name)
                try:
                    ast.parse(open(path, encoding="utf-8").read(), filename=path)
                except SyntaxError as e:
                    bad.append("%s:%s: %s" % (os.path.relpath(path, ROOT), e.lineno, e.msg))
    assert not bad, "\n".join(bad)
