import numpy as np
import pytest

from csgpt.complete.grammar import GrammarLimits, completion_grammar
from csgpt.examples import EXAMPLES
from csgpt.script import read_script
from csgpt.script.writer import write_pair

xgr = pytest.importorskip("xgrammar")


@pytest.fixture(scope="module")
def compiler(model):
    return model.compiler


def accepts(compiler, grammar: str, text: str) -> bool:
    """Whether the grammar takes ``text`` and then the end marker, through the model's tokens."""
    matcher = xgr.GrammarMatcher(compiler.compile_grammar(grammar))
    return matcher.accept_string(text) and matcher.is_completed()


def pair(name: str, k: int):
    cells = EXAMPLES[name]().cells
    source, output = write_pair(cells[:k], cells[k:])
    return read_script(source), output


@pytest.mark.parametrize("name", sorted(EXAMPLES))
def test_every_true_completion_of_the_examples_is_in_the_grammar(compiler, name):
    cells = EXAMPLES[name]().cells
    for k in range(1, len(cells)):
        source, output = pair(name, k)
        grammar = completion_grammar(len(source.names), len(source.cells))
        assert accepts(compiler, grammar, output), (name, k, output)


def test_training_targets_are_in_the_grammar(compiler, rows):
    for row in rows[:40]:
        source = read_script(row["input"])
        assert accepts(compiler, completion_grammar(len(source.names), len(source.cells)), row["output"]), row


@pytest.mark.parametrize(
    "line, why",
    [
        ("C2 = openmc.Cell(region=+S1 & -S9)\n", "S9 is not defined"),
        ("S4 = openmc.ZPlane(z0=5.0)\nS4 = openmc.ZPlane(z0=6.0)\nC2 = openmc.Cell(region=+S4)\n", "S4 twice"),
        ("S5 = openmc.ZPlane(z0=5.0)\nC2 = openmc.Cell(region=+S5)\n", "S4 is next, not S5"),
        ("C3 = openmc.Cell(region=+S1)\n", "C2 is next"),
        ("S4 = openmc.ZPlane(z0=5.00)\nC2 = openmc.Cell(region=+S4)\n", "trailing zero"),
        ("S4 = openmc.ZPlane(z0=5)\nC2 = openmc.Cell(region=+S4)\n", "no decimal point"),
        ("S4 = openmc.ZCylinder(x0=1.0, y0=1.0, r=-2.0)\nC2 = openmc.Cell(region=-S4)\n", "negative radius"),
        ("S4 = openmc.ZCylinder(x0=1.0, y0=1.0, r=0.0)\nC2 = openmc.Cell(region=-S4)\n", "zero radius"),
        ("S4 = openmc.Plane(a=1.5, b=0.5, c=0.0, d=2.0)\nC2 = openmc.Cell(region=-S4)\n", "normal beyond 1"),
        ("S4 = openmc.Plane(a=-0.6, b=0.0, c=0.8, d=2.0)\nC2 = openmc.Cell(region=-S4)\n", "first component < 0"),
        ("S4 = openmc.Plane(a=0.0, b=-0.6, c=0.8, d=2.0)\nC2 = openmc.Cell(region=-S4)\n", "first non-zero < 0"),
        ("S4 = openmc.Plane(a=0.0, b=0.0, c=1.0, d=2.0)\nC2 = openmc.Cell(region=-S4)\n", "a z plane"),
        ("S4 = openmc.Plane(a=1.0, b=0.0, c=0.0, d=2.0)\nC2 = openmc.Cell(region=-S4)\n", "an x plane"),
        ("S4 = openmc.Plane(a=0.60, b=0.0, c=0.8, d=2.0)\nC2 = openmc.Cell(region=-S4)\n", "trailing zero"),
        ("S4 = openmc.Plane(a=0.6, b=-0.0, c=0.8, d=2.0)\nC2 = openmc.Cell(region=-S4)\n", "minus zero"),
        ("S4 = openmc.Plane(a=0.6, c=0.8, b=0.0, d=2.0)\nC2 = openmc.Cell(region=-S4)\n", "keyword order"),
        ("S4 = openmc.Plane(a=0.6, b=0.0, c=0.8)\nC2 = openmc.Cell(region=-S4)\n", "no offset"),
        ("S4 = openmc.Cylinder(x0=0.0, y0=0.0, z0=0.0, r=1.0, dx=1.0, dy=1.0, dz=0.0)\n", "a tilted cylinder"),
        ("S4 = openmc.ZPlane(z0=5.0)\n", "ends before a cell"),
        ("import os\nC2 = openmc.Cell(region=+S1)\n", "an import"),
        ("C2 = openmc.Cell(region=+S1 | -S2)\n", "a union"),
        ("C2 = openmc.Cell(region=+S1 & -S2)", "no final line break"),
    ],
)
def test_the_grammar_refuses(compiler, line, why):
    grammar = completion_grammar(3, 1)
    assert accepts(compiler, grammar, "C2 = openmc.Cell(region=+S1 & -S2 & +S3)\n")
    assert not accepts(compiler, grammar, line), why


def test_limits_bound_the_completion(compiler):
    grammar = completion_grammar(1, 1, GrammarLimits(max_new_surfaces=1, max_cells=2, max_halfspaces=2))
    assert accepts(compiler, grammar, "S2 = openmc.XPlane(x0=1.5)\nC2 = openmc.Cell(region=+S1 & -S2)\n")
    assert not accepts(compiler, grammar, "C2 = openmc.Cell(region=+S1 & -S1 & +S1)\n")
    three = "".join(f"C{i} = openmc.Cell(region=+S1)\n" for i in (2, 3, 4))
    assert accepts(compiler, grammar, three[: three.index("C4")]) and not accepts(compiler, grammar, three)
    two = "S2 = openmc.XPlane(x0=1.0)\nS3 = openmc.XPlane(x0=2.0)\nC2 = openmc.Cell(region=+S2 & -S3)\n"
    assert not accepts(compiler, grammar, two)
    with pytest.raises(ValueError):
        GrammarLimits(max_cells=0)


@pytest.mark.parametrize(
    "plane",
    [
        "Plane(a=0.707107, b=0.0, c=0.707107, d=72.91968)",
        "Plane(a=0.0, b=0.823474, c=0.567354, d=-23.242552)",
        "Plane(a=0.6, b=-0.8, c=0.0, d=0.0)",
        "Plane(a=0.57735, b=-0.57735, c=0.57735, d=-12.5)",
        "Plane(a=1.0, b=0.000775, c=0.0, d=3.0)",
    ],
)
def test_the_grammar_takes_canonical_tilted_planes(compiler, plane):
    grammar = completion_grammar(3, 1)
    assert accepts(compiler, grammar, f"S4 = openmc.{plane}\nC2 = openmc.Cell(region=+S1 & -S4)\n")


def test_every_tilted_plane_the_writer_writes_is_in_the_grammar(compiler):
    from csgpt.csg.cells import Cell, Halfspace
    from csgpt.csg.surfaces import Plane

    rng = np.random.default_rng(3)
    grammar = completion_grammar(0, 0)
    planes = [Plane(*rng.normal(size=3), rng.uniform(-100, 100)) for _ in range(30)]
    planes += [Plane(0.0, *rng.normal(size=2), 1.0), Plane(rng.normal(), 0.0, rng.normal(), -1.0)]
    planes += [Plane(1.0, 1e-4, 0.0, 1.0), Plane(-1e-4, 1.0, -1e-6, 2.0)]
    for plane in planes:
        output = write_pair([], [Cell((Halfspace(plane, -1),))])[1]
        assert output.startswith("S1 = openmc.Plane(") or "Plane" not in output
        assert accepts(compiler, grammar, output), output
