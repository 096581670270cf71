"""The public API is documented like a library's: every public function and class of the API modules has a
numpydoc docstring whose Parameters section names every parameter of its signature (as python-control's
docstrings_test.py checks), a Returns section (functions that return something) and an Example, and every
Example runs (doctest)."""

import doctest
import importlib
import inspect
import re

import pytest

API = ["ergimit.spectral", "ergimit.definitions", "ergimit.control.sac", "ergimit.evaluation", "ergimit.systems",
       "ergimit.stats"]
DOCTESTED = API[:-1] + ["ergimit.stats.paired", "ergimit.fileio"]


def sections(doc: str) -> dict[str, list[str]]:
    """numpydoc sections of a docstring: {title: its lines}."""
    lines, found, title = doc.splitlines(), {}, None
    for i, line in enumerate(lines):
        if i + 1 < len(lines) and re.fullmatch(r"-{3,}", lines[i + 1].strip()) and line.strip():
            title = line.strip()
            found[title] = []
        elif title is not None and not re.fullmatch(r"-{3,}", line.strip()):
            found[title].append(line)
    return found


def documented_parameters(doc: str) -> set[str]:
    """The names the Parameters section documents (``a, b : type`` documents a and b)."""
    names = set()
    for line in sections(doc).get("Parameters", []):
        if line and not line[0].isspace():
            names.update(n.strip() for n in line.split(" : ")[0].split(","))
    return names


def signature_parameters(obj) -> set[str]:
    star = {inspect.Parameter.VAR_POSITIONAL: "*", inspect.Parameter.VAR_KEYWORD: "**"}
    return {star.get(p.kind, "") + name for name, p in inspect.signature(obj).parameters.items()
            if name not in ("self", "cls")}


def problems(obj) -> list[str]:
    """What the docstring of `obj` lacks."""
    doc = inspect.getdoc(obj) or ""
    found = sections(doc)
    out = [f"undocumented parameter {p}" for p in sorted(signature_parameters(obj) - documented_parameters(doc))]
    out += [f"documents {p}, not a parameter" for p in sorted(documented_parameters(doc) - signature_parameters(obj))]
    if "Examples" not in found:
        out.append("no Examples section")
    if inspect.isfunction(obj) and inspect.signature(obj).return_annotation not in (None, "None") \
            and "Returns" not in found:
        out.append("no Returns section")
    return out


def public_api():
    for name in API:
        module = importlib.import_module(name)
        assert hasattr(module, "__all__"), f"{name} has no __all__"
        for attr in module.__all__:
            obj = getattr(module, attr)
            if inspect.isfunction(obj) or inspect.isclass(obj):
                yield f"{name}.{attr}", obj


def test_every_public_function_and_class_is_documented():
    api = dict(public_api())
    assert len(api) >= 30
    missing = {name: problems(obj) for name, obj in api.items() if problems(obj)}
    assert missing == {}


def test_the_check_finds_an_undocumented_parameter():
    def f(a, b, *args, c=1, **kw):
        """Add.

        Parameters
        ----------
        a, b : float
            The numbers.
        *args
            More.

        Examples
        --------
        >>> f(1, 2)
        """

    assert problems(f) == ["undocumented parameter **kw", "undocumented parameter c", "no Returns section"]


def test_the_api_modules_list_only_what_they_define_or_reexport():
    for name in API:
        module = importlib.import_module(name)
        assert len(module.__all__) == len(set(module.__all__))
        assert [a for a in module.__all__ if not hasattr(module, a)] == []


@pytest.mark.parametrize("name", DOCTESTED)
def test_the_examples_run(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE, verbose=False)
    assert result.attempted > 0 and result.failed == 0


def test_the_api_reference_builds_without_a_warning(tmp_path):
    """docs/api (Sphinx autodoc + napoleon) from the docstrings, warnings as errors."""
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    out = tmp_path / "api"
    run = subprocess.run([sys.executable, "-m", "sphinx", "-W", "-E", "-q", "-b", "html", str(root / "docs" / "api"),
                          str(out)], capture_output=True, text=True, cwd=root)
    assert run.returncode == 0, run.stderr
    page = (out / "index.html").read_text()
    for name in ("ergimit.spectral.Basis", "ergimit.definitions.learn", "ergimit.control.sac.reconstruct",
                 "ergimit.evaluation.stays", "ergimit.systems.load_plant", "ergimit.stats.compare"):
        assert f'id="{name}"' in page, name
    assert page.count("Parameters") >= 25 and page.count("Examples") >= 25
