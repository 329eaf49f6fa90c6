"""The four-view pictures: what they show, in which colours, and that they read back as PNG."""

import struct
import zlib

import numpy as np
import pytest

from csgpt.errors import CsgptError
from csgpt.examples import EXAMPLES
from csgpt.render.png import encode_png, write_png
from csgpt.render.views import BACKGROUND, INPUT_COLOR, OUTPUT_COLORS, RenderOptions, render

SMALL = RenderOptions(size=96, supersample=1)


def decode_png(data: bytes) -> np.ndarray:
    """Our own PNGs back to pixels (8-bit RGB, filter 0 rows)."""
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    width, height = struct.unpack(">II", data[16:24])
    raw = b""
    at = 8
    while at < len(data):
        (length,) = struct.unpack(">I", data[at : at + 4])
        kind = data[at + 4 : at + 8]
        if kind == b"IDAT":
            raw += data[at + 8 : at + 8 + length]
        at += 12 + length
    rows = np.frombuffer(zlib.decompress(raw), dtype=np.uint8).reshape(height, 1 + 3 * width)
    assert (rows[:, 0] == 0).all()
    return rows[:, 1:].reshape(height, width, 3)


def hues(image):
    """Masks of grey (input), green (output) and near-black (edge) pixels."""
    r, g, b = (image[..., k].astype(int) for k in range(3))
    grey = (abs(r - g) < 4) & (abs(g - b) < 4) & (r > 40) & (r < 200)
    green = (g > r + 30) & (g > b + 30)
    dark = (r < 60) & (g < 60) & (b < 60)
    return grey, green, dark


def test_input_grey_output_green_with_edges_in_every_view():
    cells = EXAMPLES["boss_plate"]().cells
    image = render(cells[:1], cells[1:], RenderOptions(size=160))
    assert image.shape == (320, 320, 3) and image.dtype == np.uint8
    for i in range(2):
        for j in range(2):
            tile = image[160 * i : 160 * (i + 1), 160 * j : 160 * (j + 1)]
            grey, green, dark = hues(tile)
            assert grey.mean() > 0.05 and green.mean() > 0.005 and dark.mean() > 0.005
            inner = tile[1:-1, 1:-1]
            ring = np.concatenate([inner[:3].reshape(-1, 3), inner[-3:].reshape(-1, 3), inner[:, :3].reshape(-1, 3)])
            assert (ring == np.round(np.array(BACKGROUND) * 255)).all()  # the part fits in the view


def test_a_full_script_alone_is_all_colour():
    cells = EXAMPLES["bracket"]().cells
    grey, green, _ = hues(render((), cells, SMALL))
    assert green.mean() > 0.1 and grey.mean() < 0.01
    grey, green, _ = hues(render(cells, (), SMALL))
    assert grey.mean() > 0.1 and green.mean() == 0


def test_color_cells_gives_each_output_cell_its_colour():
    cells = EXAMPLES["manifold"]().cells
    image = render(cells[:1], cells[1:], RenderOptions(size=128, color_cells=True))
    colours = {tuple(np.round(np.array(c) * 255).astype(int)) for c in OUTPUT_COLORS[:2]}
    # a lit face keeps its hue: compare directions of the RGB vectors
    flat = image.reshape(-1, 3).astype(float)
    norm = flat / np.maximum(np.linalg.norm(flat, axis=1, keepdims=True), 1.0)
    for c in colours:
        v = np.array(c, float) / np.linalg.norm(c)
        assert ((norm @ v) > 0.995).mean() > 0.002
    assert INPUT_COLOR[0] == INPUT_COLOR[1] == INPUT_COLOR[2]


def test_pictures_are_deterministic_and_round_trip_as_png(tmp_path):
    cells = EXAMPLES["flange"]().cells
    a, b = render(cells[:1], cells[1:], SMALL), render(cells[:1], cells[1:], SMALL)
    assert (a == b).all()
    data = encode_png(a)
    assert data == encode_png(b)
    assert (decode_png(data) == a).all()
    path = write_png(a, tmp_path / "sub" / "flange.png")
    assert path.read_bytes() == data and not list(path.parent.glob(".*.tmp"))


def test_nothing_to_draw_is_a_clear_error():
    from csgpt.csg.shapes import box

    empty = box((0, 0, 0), (-1, 1, 1))
    with pytest.raises(CsgptError, match="nothing to render"):
        render((), (empty,))
    with pytest.raises(CsgptError, match="size"):
        render((), EXAMPLES["boss_plate"]().cells, RenderOptions(size=4))


def test_an_unbounded_cell_is_cut_at_the_bounded_ones():
    from csgpt.csg.cells import Cell, Halfspace
    from csgpt.csg.surfaces import ZPlane

    cells = EXAMPLES["boss_plate"]().cells
    slab = Cell((Halfspace(ZPlane(25.0), 1),))  # everything above the boss
    image = render(cells, (slab,), SMALL)
    assert image.shape == (192, 192, 3)


def test_a_wedge_is_drawn_with_its_slope():
    """A box cut in half by a tilted plane covers less of every view than the box, and its slope
    is lit by its own normal (a shade that neither the box's faces nor the background have)."""
    from csgpt.csg.cells import Cell, Halfspace
    from csgpt.csg.shapes import box
    from csgpt.csg.surfaces import Plane

    block = box((0, 0, 0), (8, 5, 6))
    wedge = Cell(block.halfspaces + (Halfspace(Plane(0.6, 0.0, 0.8, 4.8), -1),))
    options = RenderOptions(size=96, supersample=1)
    whole, cut = render((), (block,), options), render((), (wedge,), options)
    _, green_whole, _ = hues(whole)
    _, green_cut, _ = hues(cut)
    for i in range(2):
        for j in range(2):
            tile = (slice(96 * i, 96 * (i + 1)), slice(96 * j, 96 * (j + 1)))
            assert 0.1 * green_whole[tile].mean() < green_cut[tile].mean() < 0.95 * green_whole[tile].mean()
    shades = lambda image: {tuple(p) for p in image[hues(image)[1]]}  # noqa: E731
    assert shades(cut) - shades(whole)


def test_the_chamfered_block_shows_its_chamfers():
    cells = EXAMPLES["chamfered_block"]().cells
    image = render(cells[:1], cells[1:], SMALL)
    grey, green, dark = hues(image)
    assert grey.mean() > 0.1 and green.mean() > 0.01 and dark.mean() > 0.01
    # without its tilted planes the plate's picture differs: the chamfers are drawn
    from csgpt.csg.cells import Cell
    from csgpt.csg.surfaces import Plane

    square = Cell(tuple(h for h in cells[0].halfspaces if not isinstance(h.surface, Plane)))
    assert (render((square,), cells[1:], SMALL) != image).any(axis=2).mean() > 0.005
