"""Vine's LCM message types in Python (the `vine_lcm` package that lcm-gen makes from lcmtypes/).

The build generates them (lcmtypes/CMakeLists.txt: build/lcmtypes/python/vine_lcm) and
`cmake --install` installs them beside this package. They are looked for, in order: already
importable; $VINE_LCM_PYTHON_PATH (the folder holding vine_lcm/); this package's own folder's
parent (an installed tree); the source tree's build/ (an editable install from the repository).
"""
import importlib
import os
import sys

_HERE = os.path.dirname(os.path.abspath(__file__))


def _candidate_paths():
    env = os.environ.get("VINE_LCM_PYTHON_PATH")
    if env:
        yield env
    yield os.path.dirname(_HERE)
    yield os.path.join(os.path.dirname(os.path.dirname(_HERE)), "build", "lcmtypes", "python")


def load_vine_lcm():
    """The vine_lcm module, or ImportError saying where it was looked for."""
    try:
        return importlib.import_module("vine_lcm")
    except ImportError:
        pass
    tried = []
    for path in _candidate_paths():
        tried.append(path)
        if os.path.isfile(os.path.join(path, "vine_lcm", "__init__.py")):
            sys.path.insert(0, path)
            return importlib.import_module("vine_lcm")
    raise ImportError("vine_lcm (the Python LCM types) not found in " + ", ".join(tried) +
                      ": build the project (./scripts/build.sh generates build/lcmtypes/python) "
                      "or set VINE_LCM_PYTHON_PATH to the folder that holds vine_lcm/")


def message_types():
    """{packed fingerprint (8 bytes): class} for every Vine message type."""
    module = load_vine_lcm()
    types = {}
    for name in dir(module):
        cls = getattr(module, name)
        if isinstance(cls, type) and hasattr(cls, "_get_packed_fingerprint"):
            types[cls._get_packed_fingerprint()] = cls
    return types


def flatten(message, prefix="", out=None):
    """{column: value} of one message, named as `vine plot --csv` names them: arrays flattened
    with indices ("image_jacobian[1][2]"), nested types with a dotted prefix
    ("waypoints[3].pixel_uv[0]"). Byte arrays (camera pixels) are left out: see decode_image."""
    if out is None:
        out = {}
    for name, typename, dims in zip(message.__slots__, message.__typenames__, message.__dimensions__):
        if typename == "byte" and dims:
            continue
        _flatten_value(getattr(message, name), prefix + name, out)
    return out


def _flatten_value(value, name, out):
    if isinstance(value, (list, tuple)):
        for i, item in enumerate(value):
            _flatten_value(item, f"{name}[{i}]", out)
    elif hasattr(value, "__slots__"):
        flatten(value, name + ".", out)
    else:
        out[name] = value
