"""The meshes the page picks on: every triangle lies on the surface it is labelled with."""

from __future__ import annotations

import base64

import numpy as np
import pytest

from csgpt.cad.tessellate import default_tolerance
from csgpt.examples import EXAMPLES
from csgpt.serve.mesh import NO_SURFACE, mesh_payload, surface_distance
from csgpt.serve.parts import example_part, script_part


def decoded(cell: dict, key: str, dtype: str, width: int) -> np.ndarray:
    array = np.frombuffer(base64.b64decode(cell[key]), dtype=dtype)
    return array.reshape(-1, width) if width > 1 else array


@pytest.mark.parametrize("name", list(EXAMPLES))
def test_each_triangle_lies_on_its_surface_a_surface_of_its_cell(name):
    part = example_part(name)
    cells, names = part.script.cells, part.script.names
    payload = mesh_payload(cells, names, len(cells), [(0.5, 0.5, 0.5)] * len(cells))
    table = [s["name"] for s in payload["surfaces"]]
    assert table == list(names)
    chord = default_tolerance(cells)
    for cell, shown in zip(cells, payload["cells"]):
        positions = decoded(shown, "positions", "<f4", 3).astype(float)
        corners = decoded(shown, "indices", "<u4", 3)
        surfaces = decoded(shown, "surfaces", "<u2", 1)
        assert len(surfaces) == len(corners) == shown["triangles"] > 0
        assert NO_SURFACE not in surfaces
        centres = positions[corners].mean(axis=1)
        for index in np.unique(surfaces):
            surface = names[table[index]]
            assert surface in cell.surfaces
            on = surfaces == index
            assert surface_distance(surface, centres[on]).max() <= 2 * chord + 1e-6
            # and no other surface of the cell fits every one of those triangles as well
            for other in cell.surfaces:
                if other != surface:
                    assert surface_distance(other, centres[on]).max() > 2 * chord + 1e-6


def test_every_face_of_a_box_is_its_own_plane():
    part = example_part("boss_plate", 1)
    payload = mesh_payload(part.script.cells, part.script.names, 1, [(0.5, 0.5, 0.5)])
    surfaces = decoded(payload["cells"][0], "surfaces", "<u2", 1)
    assert sorted(set(surfaces.tolist())) == [0, 1, 2, 3, 4, 5]  # S1..S6, two triangles each
    assert np.bincount(surfaces).tolist() == [2] * 6
    assert payload["box"] == [[0.0, 0.0, 0.0], [40.0, 20.0, 10.0]]


def test_a_surface_named_twice_is_labelled_with_its_first_name():
    text = (
        "import openmc\n"
        "S1 = openmc.XPlane(x0=0.0)\nS2 = openmc.XPlane(x0=1.0)\nS3 = openmc.YPlane(y0=0.0)\n"
        "S4 = openmc.YPlane(y0=1.0)\nS5 = openmc.ZPlane(z0=0.0)\nS6 = openmc.ZPlane(z0=1.0)\n"
        "S7 = openmc.XPlane(x0=0.0)\n"
        "C1 = openmc.Cell(region=+S7 & -S2 & +S3 & -S4 & +S5 & -S6)\n"
    )
    part = script_part(text)  # canonical form: S7 is the same plane as S1 and goes
    assert list(part.script.names) == ["S1", "S2", "S3", "S4", "S5", "S6"]


def test_the_faces_of_tilted_planes_are_picked_as_their_planes():
    part = example_part("chamfered_block")
    cells, names = part.script.cells, part.script.names
    payload = mesh_payload(cells, names, 1, [(0.5, 0.5, 0.5)] * len(cells))
    tilted = [s for s in payload["surfaces"] if s["kind"] == "Plane"]
    assert [s["name"] for s in tilted] == ["S8", "S9", "S10"] and all(s["shown"] for s in tilted)
    assert tilted[1]["label"] == "S9 Plane a=0.6 b=0.0 c=0.8 d=43.2"
    table = [s["name"] for s in payload["surfaces"]]
    wedge = decoded(payload["cells"][1], "surfaces", "<u2", 1)
    assert "S9" in {table[i] for i in wedge}  # the wedge's slope is the plate's chamfer plane, one name
