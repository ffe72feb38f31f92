"""The API reference (docs/api): Sphinx builds it nitpicky (every cross-reference resolves)
with warnings as errors, each package face's page documents every class and function in the
face's ``__all__`` (the foundations page those of units, bounds and errors), and each of
them has numpydoc ``Parameters`` and ``Returns`` sections that name every parameter of its
signature."""

import importlib
import inspect
import re
import subprocess
import sys
from pathlib import Path

import pytest
from numpydoc.docscrape import ClassDoc, FunctionDoc

ROOT = Path(__file__).resolve().parents[1]
FACES = ("mpr", "conduction", "micromechanics", "dem", "hx", "study", "materials")
#: the pages of shared modules and their modules; a module without ``__all__`` has as public
#: names the functions and classes it defines whose names do not start with "_"
SHARED = {"foundations": ("units", "bounds", "errors"),
          "shared": ("packing", "trajectory", "testing", "results", "progress")}
#: the modules whose public functions and classes must have full numpydoc sections
COMPLETE = tuple(f"granheat.{name}"
                 for name in FACES + tuple(m for ms in SHARED.values() for m in ms))


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """The reference built into a fresh folder (a subprocess: autodoc's mock of lammps and
    the imports of every face stay out of the test process)."""
    out = tmp_path_factory.mktemp("api")
    run = subprocess.run([sys.executable, "-m", "sphinx", "-n", "-W", "--keep-going", "-E", "-q",
                          "-b", "html", str(ROOT / "docs" / "api"), str(out)],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    assert run.stderr == "", run.stderr
    return out


def test_builds_one_page_per_face(built):
    index = (built / "index.html").read_text(encoding="utf-8")
    for face in FACES:
        assert (built / f"{face}.html").is_file()
        assert f'href="{face}.html"' in index
    for page, modules in SHARED.items():
        html = (built / f"{page}.html").read_text(encoding="utf-8")
        assert f'href="{page}.html"' in index
        for module in modules:
            for name, _ in _public_callables(f"granheat.{module}"):
                assert f'id="{name}"' in html, f"{name} is not in the reference"


@pytest.mark.parametrize("face", FACES)
def test_face_page_documents_its_public_names(built, face):
    module = importlib.import_module(f"granheat.{face}")
    html = (built / f"{face}.html").read_text(encoding="utf-8")
    documented = set(re.findall(r'id="(granheat\.[\w.]+)"', html))
    callables = [name for name in module.__all__
                 if inspect.isclass(getattr(module, name))
                 or inspect.isfunction(getattr(module, name))]
    missing = [name for name in callables if f"granheat.{face}.{name}" not in documented]
    assert not missing, f"granheat.{face}: not in the reference: {missing}"
    # a constant is documented on the face's page where it is defined (its doc comment)
    missing = [name for name in set(module.__all__) - set(callables)
               if not any(d.startswith(f"granheat.{face}.") and d.endswith(f".{name}")
                          for d in documented)]
    assert not missing, f"granheat.{face}: constants not in the reference: {missing}"


def test_key_functions_are_rendered_with_their_sections(built):
    mpr = (built / "mpr.html").read_text(encoding="utf-8")
    conduction = (built / "conduction.html").read_text(encoding="utf-8")
    assert 'id="granheat.mpr.fit_sweep"' in mpr
    assert 'id="granheat.conduction.effective_conductivity"' in conduction
    for page in (mpr, conduction):
        assert ">Parameters<" in page and ">Returns<" in page


def _public_callables(package: str):
    module = importlib.import_module(package)
    names = getattr(module, "__all__", None)
    if names is None:
        names = [name for name, value in vars(module).items() if not name.startswith("_")
                 and getattr(value, "__module__", None) == package]
    for name in names:
        value = getattr(module, name)
        if inspect.isfunction(value) or inspect.isclass(value):
            yield f"{package}.{name}", value


def _public_methods(package: str):
    """The public methods the classes of ``package``'s face define themselves (those they
    inherit, such as the result face's, are documented where they are defined)."""
    for name, cls in _public_callables(package):
        if inspect.isclass(cls):
            for attr, value in vars(cls).items():
                if not attr.startswith("_") and inspect.isfunction(value):
                    yield f"{name}.{attr}", value


def _signature_names(value) -> list[str]:
    target = value.__init__ if inspect.isclass(value) else value
    if not inspect.isfunction(target):
        return []  # (a class with a built-in __init__, such as an exception, takes none)
    names = []
    for parameter in list(inspect.signature(target).parameters.values()):
        if parameter.name in ("self", "cls") or parameter.name.startswith("_"):
            continue  # (a private field, such as a result's cache, is no parameter)
        prefix = {inspect.Parameter.VAR_POSITIONAL: "*",
                  inspect.Parameter.VAR_KEYWORD: "**"}.get(parameter.kind, "")
        names.append(prefix + parameter.name)
    return names


@pytest.mark.parametrize("name, value", [
    pair for package in COMPLETE
    for pair in [*_public_callables(package), *_public_methods(package)]])
def test_numpydoc_sections_name_every_parameter(name, value):
    doc = (FunctionDoc(value) if inspect.isfunction(value)
           else ClassDoc(value, config={"show_class_members": False}))
    assert doc["Summary"], f"{name}: no docstring"
    # (a dataclass may list its fields as Attributes)
    documented = [n for section in ("Parameters", "Attributes") for item in doc[section]
                  for n in item.name.split(", ")]
    missing = [n for n in _signature_names(value) if n not in documented]
    assert not missing, f"{name}: parameters without an entry: {missing}"
    extra = [n for n in documented if n not in _signature_names(value)]
    assert not extra, f"{name}: entries for no parameter: {extra}"
    # (a method without arguments, such as report(), says what it returns in its summary)
    method = "." in value.__qualname__
    if (inspect.isfunction(value) and inspect.signature(value).return_annotation is not None
            and (_signature_names(value) or not method)):
        assert doc["Yields" if inspect.isgeneratorfunction(value) else "Returns"], \
            f"{name}: no Returns (or Yields) section"
