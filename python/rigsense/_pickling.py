"""Pickling for the extension types (issue 29: results and models pickle), registered with copyreg
so that pickle, copy.deepcopy and multiprocessing work on them as on Python objects.

- Options classes (every ``*Options`` of a module, and the field structs they hold): by their
  fields, rebuilt field by field on ``cls()``, so a pickle made by one version loads in another as
  long as the fields it names exist.
- Trained models with ``save(path)`` / ``cls.load(path)``: by the bytes of the file ``save`` writes
  (the library's own format, the one a user keeps on disk), rebuilt with ``load``.
"""
import copyreg
import os
import tempfile

__all__ = ["options_classes", "register_options", "register_saved_models"]


def option_fields(options):
    """The settable public data attributes of an options object (what its constructor takes by
    name; a read-only property such as GmPhdOptions.n_births is derived from the others)."""
    fields = {}
    for name in dir(options):
        attribute = getattr(type(options), name, None)
        if name.startswith("_") or (isinstance(attribute, property) and attribute.fset is None):
            continue
        value = getattr(options, name)
        if not callable(value):
            fields[name] = value
    return fields


def _rebuild_options(cls, fields):
    options = cls()
    for name, value in fields.items():
        setattr(options, name, value)
    return options


def _reduce_options(options):
    return _rebuild_options, (type(options), option_fields(options))


def options_classes(namespace):
    """The extension's options classes among a module's names (``*Options`` types from ``_*``)."""
    return [v for k, v in namespace.items() if k.endswith("Options") and isinstance(v, type)
            and v.__module__.startswith("rigsense._")]


def register_options(*classes):
    for cls in classes:
        copyreg.pickle(cls, _reduce_options)


def _saved_bytes(model, suffix):
    with tempfile.TemporaryDirectory(prefix="rigsense-pickle-") as folder:
        path = os.path.join(folder, "model" + suffix)
        model.save(path)
        with open(path, "rb") as f:
            return f.read()


def _rebuild_saved(cls, suffix, data):
    with tempfile.TemporaryDirectory(prefix="rigsense-pickle-") as folder:
        path = os.path.join(folder, "model" + suffix)
        with open(path, "wb") as f:
            f.write(data)
        return cls.load(path)


def register_saved_models(classes_and_suffixes):
    """{cls: file suffix save/load want (the format some of them read from the name)}."""
    for cls, suffix in classes_and_suffixes.items():
        copyreg.pickle(cls, lambda model, cls=cls, suffix=suffix: (_rebuild_saved,
                                                                   (cls, suffix, _saved_bytes(model, suffix))))
