"""The hand-written .pyi stubs against the modules they describe: what an IDE or a type checker
shows a notebook user must be what the module has. Every function and class a stub names exists
(with its methods), every public name a module defines is in its stub, and the parameter names
agree: pybind11's signatures from the docstrings, inspect.signature for Python functions."""
import ast
import importlib
import inspect
import re
from pathlib import Path

import pytest

import rigsense

PACKAGE = Path(rigsense.__file__).parent
STUBS = sorted(PACKAGE.glob("*.pyi"))


def stub_tree(stub):
    """Top-level defs of a stub, with `from .x import *` followed into x's stub."""
    names = {}
    for node in ast.parse(stub.read_text()).body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            names[node.name] = node
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names[node.target.id] = node
        elif isinstance(node, ast.Assign):
            names.update({t.id: node for t in node.targets if isinstance(t, ast.Name)})
        elif isinstance(node, ast.ImportFrom) and node.level == 1 and node.module:
            other = PACKAGE / f"{node.module}.pyi"
            if any(a.name == "*" for a in node.names) and other.exists():
                names.update(stub_tree(other))
            else:
                names.update({(a.asname or a.name): node for a in node.names})
    return names


def split_top_level(text):
    parts, depth, current = [], 0, ""
    for ch in text:
        depth += ch in "([{"
        depth -= ch in ")]}"
        if ch == "," and depth == 0:
            parts.append(current)
            current = ""
        else:
            current += ch
    return parts + ([current] if current.strip() else [])


def runtime_signatures(obj):
    """Parameter-name lists of a callable (one per pybind11 overload); None when unknown."""
    doc = getattr(obj, "__doc__", None) or ""
    found = []
    for line in doc.splitlines():
        match = re.match(r"^(?:\d+\. )?(\w+)\((.*)\) -> ", line)
        if match:
            found.append([p.split(":")[0].strip() for p in split_top_level(match.group(2))])
    if found:
        return found
    try:
        return [[("*" if p.kind == p.VAR_POSITIONAL else "**" if p.kind == p.VAR_KEYWORD else "") + p.name
                 for p in inspect.signature(obj).parameters.values()]]
    except (TypeError, ValueError):
        return None


def stub_signature(node):
    a = node.args
    names = [x.arg for x in a.posonlyargs + a.args]
    names += ["*" + a.vararg.arg] if a.vararg else []
    names += [x.arg for x in a.kwonlyargs]
    names += ["**" + a.kwarg.arg] if a.kwarg else []
    return names


def comparable(names):
    """Without self/cls and with variadic parameters' names dropped (pybind11 calls them args,
    kwargs; a stub may say what they hold)."""
    return [("*" if n.startswith("*") and not n.startswith("**") else "**" if n.startswith("**") else n)
            for n in names if n not in ("self", "cls")]


@pytest.mark.parametrize("stub", STUBS, ids=[s.stem for s in STUBS])
def test_stub_names_exist_and_every_public_name_is_stubbed(stub):
    module = importlib.import_module(f"rigsense.{stub.stem}")
    names = stub_tree(stub)
    only_in_stub = [n for n, node in names.items()
                    if isinstance(node, (ast.FunctionDef, ast.ClassDef)) and not hasattr(module, n)]
    assert not only_in_stub, f"{stub.name} names what rigsense.{stub.stem} lacks: {only_in_stub}"
    defined_here = [n for n in dir(module) if not n.startswith("_")
                    and not inspect.ismodule(getattr(module, n))
                    and (getattr(getattr(module, n), "__module__", "") or "").startswith("rigsense")]
    unstubbed = sorted(set(defined_here) - set(names))
    assert not unstubbed, f"rigsense.{stub.stem} defines what {stub.name} does not name: {unstubbed}"
    for name, node in names.items():
        if isinstance(node, ast.ClassDef):
            check_class(stub, name, node, getattr(module, name))


def check_class(stub, label, node, runtime):
    """A stub class's methods and nested classes exist at run time, and so do the nested classes'
    fields; the run time's nested classes are all in the stub (rigsense.world.primitives' results)."""
    members = [b.name for b in node.body if isinstance(b, ast.FunctionDef)]
    missing = [m for m in members if not hasattr(runtime, m)]
    assert not missing, f"{stub.name}: {label} has no {missing} at run time"
    nested = {b.name: b for b in node.body if isinstance(b, ast.ClassDef) and not b.name.startswith("_")}
    runtime_nested = {n for n in dir(runtime) if not n.startswith("_") and inspect.isclass(getattr(runtime, n))}
    assert not runtime_nested - set(nested), f"{stub.name}: {label} lacks {sorted(runtime_nested - set(nested))}"
    private = {b.name: b for b in node.body if isinstance(b, ast.ClassDef) and b.name.startswith("_")}
    for name, inner in nested.items():
        assert hasattr(runtime, name), f"{stub.name}: {label}.{name} does not exist at run time"
        fields = [f for c in [inner] + [private[b.id] for b in inner.bases if isinstance(b, ast.Name) and b.id in private]
                  for f in [x.target.id for x in c.body if isinstance(x, ast.AnnAssign)]
                  + [x.name for x in c.body if isinstance(x, ast.FunctionDef)]]
        lacking = [f for f in fields if not hasattr(getattr(runtime, name), f)]
        assert not lacking, f"{stub.name}: {label}.{name} has no {lacking} at run time"
        extra = {a for a in dir(getattr(runtime, name)) if not a.startswith("_")} - set(fields)
        assert not extra, f"{stub.name}: {label}.{name} does not name {sorted(extra)}"


@pytest.mark.parametrize("stub", STUBS, ids=[s.stem for s in STUBS])
def test_stub_parameter_names_match_the_runtime(stub):
    module = importlib.import_module(f"rigsense.{stub.stem}")
    wrong = []

    def check(node, obj, label):
        signatures = runtime_signatures(obj)
        if signatures and comparable(stub_signature(node)) not in [comparable(s) for s in signatures]:
            wrong.append(f"{label}: stub {stub_signature(node)}, run time {signatures}")

    for name, node in stub_tree(stub).items():
        if isinstance(node, ast.FunctionDef):
            check(node, getattr(module, name), name)
        elif isinstance(node, ast.ClassDef):
            for member in node.body:
                if isinstance(member, ast.FunctionDef) and not member.name.startswith("__"):
                    check(member, getattr(getattr(module, name), member.name), f"{name}.{member.name}")
    assert not wrong, f"{stub.name}:\n" + "\n".join(wrong)
