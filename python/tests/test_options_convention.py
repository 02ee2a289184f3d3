"""One options convention (issue 29): every options class of every module is built from keyword
arguments, refuses a name it does not have with the same ValueError naming the class and its
fields, and a function's dict of options is refused the same way."""
import importlib

import numpy as np
import pytest

MODULES = ["geometry", "face", "body", "audio", "tracking", "world", "rig"]


def options_classes():
    found = []
    for name in MODULES:
        module = importlib.import_module("rigsense." + name)
        for attr in sorted(dir(module)):
            if attr.endswith("Options") and isinstance(getattr(module, attr), type):
                found.append((name, attr, getattr(module, attr)))
    return found


@pytest.mark.parametrize("module,name,cls", options_classes(), ids=lambda v: v if isinstance(v, str) else "")
def test_an_options_class_takes_its_fields_by_name_and_refuses_any_other(module, name, cls):
    defaults = cls()
    fields = [f for f in dir(defaults) if not f.startswith("_") and not callable(getattr(defaults, f))]
    assert fields, f"{name} has no fields"
    with pytest.raises(ValueError, match=rf"^{name}: unknown option 'no_such_field' \(.*{fields[0]}"):
        cls(no_such_field=1)
    # a field given by name is the value read back (the first field that is a plain number)
    for field in fields:
        value = getattr(defaults, field)
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            try:
                options = cls(**{field: value})
            except ValueError:
                continue  # the default alone may not pass check() with the others (none here so far)
            assert getattr(options, field) == value
            break


def test_a_dict_of_options_is_refused_the_same_way():
    from rigsense import face
    eye = np.full((40, 60), 200, np.uint8)
    with pytest.raises(ValueError, match=r"^ImprovedIdoOptions: unknown option 'r_mni_px' \("):
        face.eye_centre(eye, (0, 0, 60, 40), options={"r_mni_px": 3})


def test_a_value_of_the_wrong_type_is_named_with_its_field():
    from rigsense import audio, tracking
    with pytest.raises(ValueError, match=r"^DoaOptions\.frame_length: must be int, got float 1024\.0"):
        audio.DoaOptions(frame_length=1024.0)
    with pytest.raises(ValueError, match=r"^GmPhdOptions\.p_detection: must be float, got str 'high'"):
        tracking.GmPhdOptions(p_detection="high")
    with pytest.raises(ValueError, match=r"^DoaOptions\.hop_length: must be int"):
        audio.estimate_doa_full(np.zeros((800, 4), np.float32), 16000, audio.MicArray.kinect_v1(),
                                options={"hop_length": "128"})
