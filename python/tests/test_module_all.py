"""Every rigsense module has an `__all__`, so help() and `from ... import *` show its whole API.

Each name in `__all__` exists; every public class and function a module defines is in it (a CLI's
`main` aside); and every public class of the compiled extension behind a module, and every
extension function the module exposes, is in the module's `__all__` (help() of a module that
star-imports an extension otherwise lists none of its classes).
"""
import importlib
import inspect
import pkgutil

import pytest

import rigsense

# The Python module that presents each extension.
EXTENSIONS = {
    "rigsense._geometry": "rigsense.geometry", "rigsense._geometry_pose": "rigsense.geometry",
    "rigsense._face_frontend": "rigsense.face", "rigsense._face_eyes": "rigsense.face", "rigsense._face_lbp": "rigsense.face",
    "rigsense._tracking": "rigsense.tracking", "rigsense._audio": "rigsense.audio", "rigsense._body": "rigsense.body",
    "rigsense._world": "rigsense.world", "rigsense._rig": "rigsense.rig",
}
# Extension classes a module deliberately does not re-export, and why.
NOT_EXPORTED = {
    "FileError": "the package's own error: rigsense.FileError",
    "KeywordRecognizerCore": "wrapped by rigsense.audio.KeywordRecognizer",
    "KeywordPhrase": "the core's entry type; KeywordRecognizer.phrases gives (id, phrase, threshold)",
}

MODULES = sorted(info.name for info in pkgutil.walk_packages(rigsense.__path__, "rigsense.")
                 if not info.name.rsplit(".", 1)[-1].startswith("_"))


def public(module):
    return {n: getattr(module, n) for n in dir(module) if not n.startswith("_")}


def test_every_extension_is_presented_by_a_module():
    import importlib.machinery
    import importlib.util
    compiled = tuple(importlib.machinery.EXTENSION_SUFFIXES)  # not the private Python helpers (_pickling)
    extensions = {f"rigsense.{info.name}" for info in pkgutil.iter_modules(rigsense.__path__)
                  if info.name.startswith("_") and not info.ispkg
                  and importlib.util.find_spec(f"rigsense.{info.name}").origin.endswith(compiled)}
    assert extensions == set(EXTENSIONS)


@pytest.mark.parametrize("name", MODULES)
def test_all_is_complete_and_exists(name):
    module = importlib.import_module(name)
    assert hasattr(module, "__all__"), f"{name} has no __all__"
    names = module.__all__
    assert len(names) == len(set(names)), f"{name}.__all__ repeats a name"
    missing = [n for n in names if not hasattr(module, n)]
    assert not missing, f"{name}.__all__ names what it lacks: {missing}"
    own = [n for n, v in public(module).items() if (inspect.isclass(v) or inspect.isfunction(v))
           and getattr(v, "__module__", "") == name and n != "main"]
    assert not set(own) - set(names), f"{name} defines what __all__ leaves out: {sorted(set(own) - set(names))}"


@pytest.mark.parametrize("extension", sorted(EXTENSIONS))
def test_extension_classes_are_in_the_modules_all(extension):
    ext, module = importlib.import_module(extension), importlib.import_module(EXTENSIONS[extension])
    classes = [n for n, v in public(ext).items() if inspect.isclass(v) and n not in NOT_EXPORTED]
    exposed = [n for n, v in public(ext).items() if callable(v) and not inspect.isclass(v)
               and getattr(module, n, None) is v]
    left_out = sorted(set(classes + exposed) - set(module.__all__))
    assert not left_out, f"{EXTENSIONS[extension]}.__all__ lacks {extension}'s {left_out}"
