"""The package's layers hold: no import cycle between modules, and no module imports one of a
higher layer (every ``nnfbctl`` import counts, those inside functions too). The layers are
those of ``docs/design.md`` ("Layers"), lowest first; a module belongs to the longest prefix
that names it."""

import ast
from pathlib import Path

import nnfbctl

PACKAGE = Path(nnfbctl.__file__).parent

LAYERS = (
    ("kernel", ("kernel",)),
    ("engine", ("engine",)),
    ("components", ("plants", "actuators", "references", "networks", "fuzzy_systems", "controllers",
                    "design")),
    ("record", ("record", "design.folder")),
    ("config", ("config",)),
    ("application", ("", "commands", "design.app")),
    ("documentation", ("evidence",)),
)


def module_names():
    names = {}
    for path in PACKAGE.rglob("*.py"):
        parts = path.relative_to(PACKAGE).with_suffix("").parts
        names[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return names


MODULES = module_names()


def owner(name):
    """The module ``name`` (dotted, without the package) is in, or its package."""
    while name not in MODULES:
        name = name.rpartition(".")[0]
    return name


def imports(name):
    """The package's modules that module ``name`` imports."""
    found = set()
    for node in ast.walk(ast.parse(MODULES[name].read_text())):
        if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module and (
                node.module == "nnfbctl" or node.module.startswith("nnfbctl.")):
            base = node.module.removeprefix("nnfbctl").removeprefix(".")
            for alias in node.names:
                full = f"{base}.{alias.name}".lstrip(".")
                found.add(full if full in MODULES else owner(base))
        elif isinstance(node, ast.Import):
            found |= {owner(a.name.removeprefix("nnfbctl").removeprefix("."))
                      for a in node.names if a.name.split(".")[0] == "nnfbctl"}
    return found - {name}


GRAPH = {name: imports(name) for name in MODULES}


def layer(name):
    """``(index, layer name)`` of module ``name``: the longest prefix of :data:`LAYERS`."""
    best = None
    for index, (layer_name, prefixes) in enumerate(LAYERS):
        for prefix in prefixes:
            if name == prefix or name.startswith(prefix + ".") or (prefix == "" and not name):
                if best is None or len(prefix) > best[0]:
                    best = (len(prefix), index, layer_name)
    assert best is not None, f"nnfbctl.{name} is in no layer of LAYERS"
    return best[1:]


def test_every_module_is_in_a_layer():
    for name in MODULES:
        layer(name)


def test_no_module_imports_a_higher_layer():
    upward = [f"nnfbctl.{a} ({layer(a)[1]}) imports nnfbctl.{b} ({layer(b)[1]})"
              for a in sorted(GRAPH) for b in sorted(GRAPH[a]) if layer(b)[0] > layer(a)[0]]
    assert upward == []


def cycles(graph):
    """The strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on_stack, found = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = set()
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.add(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def test_no_import_cycle():
    assert cycles(GRAPH) == []


def test_the_check_sees_a_cycle_and_an_upward_import():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": set()}) == [["a", "b", "c"]]
    assert layer("controllers.optimal.designed")[1] == "components"
    assert layer("design.folder")[1] == "record" and layer("design.app")[1] == "application"
    assert "kernel.registry" in GRAPH["record.figures"]  # imported inside a function
    assert "kernel.interrupts" in GRAPH["commands.sweep.summary"]  # from nnfbctl.kernel import
