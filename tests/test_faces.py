"""Each package's face: every name in ``__all__`` resolves to the object of the module it
comes from, and the lazy faces (mpr, hx, study) import no heavy library until a name is
used."""

import importlib
import json
import subprocess
import sys
import types

import pytest

PACKAGES = ("granheat.conduction", "granheat.dem", "granheat.hx", "granheat.micromechanics",
            "granheat.mpr", "granheat.study")
LAZY = ("granheat.hx", "granheat.mpr", "granheat.study")


@pytest.mark.parametrize("package", PACKAGES)
def test_every_public_name_resolves(package):
    module = importlib.import_module(package)
    assert len(set(module.__all__)) == len(module.__all__)
    for name in module.__all__:
        value = getattr(module, name)
        assert not isinstance(value, types.ModuleType), f"{package}.{name} is a module"
        home = getattr(value, "__module__", None)
        if home is not None and home.startswith(package + "."):
            assert getattr(importlib.import_module(home), name) is value
        assert name in dir(module)
    with pytest.raises(AttributeError, match="no attribute 'not_a_name'"):
        _ = module.not_a_name


def test_lazy_faces_import_no_heavy_library():
    code = (f"import json, sys; import {', '.join(LAZY)}; "
            "print(json.dumps(sorted({m.split('.')[0] for m in sys.modules})))")
    loaded = set(json.loads(subprocess.run([sys.executable, "-c", code], check=True,
                                           capture_output=True, text=True).stdout))
    assert not loaded & {"scipy", "matplotlib", "pint", "numpy", "h5py", "CoolProp"}
