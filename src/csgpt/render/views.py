"""Four views of a part in one picture: the input grey, the output in colour, edges drawn.

Each view is an orthographic camera looking at the part from one corner of its bounding box
(two from above, two from below, so every face direction shows in two views); all views share
one scale. Every pixel casts a ray through the cells (:mod:`csgpt.render.raycast`); the nearest
hit gives depth, normal and *face*: the surface hit, together with the colour group of its cell.
A line is drawn wherever the face changes between neighbouring pixels (outlines, creases,
rims of holes) or the depth jumps. By default all output cells form one group, so the picture
shows the shape and not how it is cut into cells; :attr:`RenderOptions.color_cells` gives each
cell a colour of its own and draws every boundary between cells.

The picture is rendered at ``supersample`` times the size and averaged down, which smooths the
outlines. Rendering needs numpy alone: no CAD kernel, no display.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from csgpt.csg.cells import Cell, Halfspace
from csgpt.csg.surfaces import AxisCylinder, AxisPlane, Plane, Surface, XPlane, YPlane, ZPlane, other_axes
from csgpt.errors import CsgptError
from csgpt.render.raycast import RayCell, first_hits

__all__ = ["INPUT_COLOR", "OUTPUT_COLORS", "VIEWS", "RenderOptions", "View", "render"]

Array = NDArray[np.floating]
Image = NDArray[np.uint8]

INPUT_COLOR = (0.74, 0.74, 0.74)
"""The grey of input cells."""

OUTPUT_COLORS = (
    (0.24, 0.68, 0.31),
    (0.93, 0.55, 0.17),
    (0.22, 0.49, 0.83),
    (0.66, 0.36, 0.78),
    (0.85, 0.25, 0.27),
    (0.13, 0.66, 0.66),
    (0.86, 0.76, 0.16),
    (0.62, 0.43, 0.27),
    (0.93, 0.47, 0.70),
)
"""Output colours: the first for the whole output, or one per cell with ``color_cells`` (cycling)."""

BACKGROUND = (1.0, 1.0, 1.0)
EDGE = (0.12, 0.12, 0.14)
BORDER = (0.86, 0.86, 0.86)

MARGIN = 0.06
"""Share of each view's side left blank around the part."""

DEPTH_JUMP = 12.0
"""A depth step between neighbouring pixels of one face, in pixels, that is drawn as a line."""


@dataclass(frozen=True)
class View:
    """An orthographic camera on a sphere around the part, ``z`` up.

    Attributes:
        azimuth: degrees from ``+x`` towards ``+y`` of the direction from the part to the camera.
        elevation: degrees above the ``xy`` plane (negative: from below).
    """

    azimuth: float
    elevation: float

    def frame(self) -> tuple[Array, Array, Array]:
        """The viewing direction (into the scene), and the unit vectors right and up on the screen."""
        az, el = math.radians(self.azimuth), math.radians(self.elevation)
        towards_camera = np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])
        direction = -towards_camera
        right = np.cross(direction, [0.0, 0.0, 1.0])
        right /= np.linalg.norm(right)
        up = np.cross(right, direction)
        return direction, right, up


VIEWS = (View(-50.0, 28.0), View(130.0, 28.0), View(-130.0, -28.0), View(40.0, -28.0))
"""Front-right and back-left from above, front-left and back-right from below (a few degrees off
the exact corners, so that no two edges of a box fall on one line)."""


@dataclass(frozen=True)
class RenderOptions:
    """How a part is drawn.

    Attributes:
        size: pixels on a side of each view; the picture is two views by two.
        supersample: rays per pixel along each side (averaged down).
        color_cells: one colour per output cell, and a line along every boundary between cells.
        views: the four cameras, in reading order.
    """

    size: int = 320
    supersample: int = 2
    color_cells: bool = False
    views: tuple[View, ...] = VIEWS

    def check(self) -> None:
        problems = []
        if not 16 <= self.size <= 4096:
            problems.append(f"size must be within 16..4096 pixels, not {self.size}")
        if not 1 <= self.supersample <= 4:
            problems.append(f"supersample must be within 1..4, not {self.supersample}")
        if len(self.views) != 4:
            problems.append(f"four views are drawn, not {len(self.views)}")
        if problems:
            raise CsgptError("render options: " + "; ".join(problems))


@dataclass(frozen=True)
class _Scene:
    cells: tuple[RayCell, ...]
    boxes: tuple[Array, ...]  # per cell (2, 3): low and high corner
    surfaces: tuple[Surface, ...]  # every distinct surface of the part
    global_ids: tuple[NDArray[np.int64], ...]  # per cell: the index in ``surfaces`` of each of its surfaces
    colors: Array  # (cells, 3)
    groups: NDArray[np.int64]  # (cells,): 0 for input, 1 for output (or 1 + k for output cell k)
    lo: Array
    hi: Array


def _clipped(cell: Cell, lo: Array, hi: Array) -> Cell:
    """The cell cut at the box ``lo..hi``."""
    planes = (XPlane, YPlane, ZPlane)
    box = [Halfspace(planes[k](float(lo[k])), 1) for k in range(3)] + [
        Halfspace(planes[k](float(hi[k])), -1) for k in range(3)
    ]
    return Cell(cell.halfspaces + tuple(box))


def _scene(input_cells: Sequence[Cell], output_cells: Sequence[Cell], color_cells: bool) -> _Scene:
    read = [RayCell.of(c) for c in (*input_cells, *output_cells)]
    boxes = [np.array(r.box(), dtype=float).T for r in read]
    finite = [b for b in boxes if np.all(np.isfinite(b)) and np.all(b[0] < b[1])]
    if not finite:
        raise CsgptError("nothing to render: the part has no bounded, non-empty cell")
    lo = np.min([b[0] for b in finite], axis=0)
    hi = np.max([b[1] for b in finite], axis=0)
    ids: dict[Surface, int] = {}
    cells, clipped, global_ids, colors, groups = [], [], [], [], []
    for i, (cell, r, b) in enumerate(zip((*input_cells, *output_cells), read, boxes)):
        if not np.all(np.isfinite(b)):  # an unbounded cell is cut where the bounded ones end
            r = RayCell.of(_clipped(cell, lo, hi))
            b = np.array(r.box(), dtype=float).T
        if not np.all(b[0] < b[1]):
            continue  # empty
        k = i - len(input_cells)
        if k < 0:
            colors.append(INPUT_COLOR)
            groups.append(0)
        else:
            colors.append(OUTPUT_COLORS[k % len(OUTPUT_COLORS)] if color_cells else OUTPUT_COLORS[0])
            groups.append(1 + k if color_cells else 1)
        cells.append(r)
        clipped.append(b)
        global_ids.append(np.array([ids.setdefault(s, len(ids)) for s in r.surfaces], dtype=np.int64))
    return _Scene(
        tuple(cells),
        tuple(clipped),
        tuple(ids),
        tuple(global_ids),
        np.array(colors, dtype=float),
        np.array(groups, dtype=np.int64),
        lo,
        hi,
    )


def _corners(lo: Array, hi: Array) -> Array:
    return np.array([[(lo, hi)[(k >> a) & 1][a] for a in range(3)] for k in range(8)])


@dataclass(frozen=True)
class _Camera:
    """One view's rays: pixel ``(i, j)`` starts at ``base + ys[i] * up + xs[j] * right``, going ``direction``."""

    direction: Array
    right: Array
    up: Array
    base: Array
    xs: Array
    ys: Array
    pixel: float

    @classmethod
    def of(cls, view: View, scene: _Scene, pixel: float, n: int) -> _Camera:
        direction, right, up = view.frame()
        corners = _corners(scene.lo, scene.hi)
        centre = 0.5 * (scene.lo + scene.hi)
        sx, sy = (corners - centre) @ right, (corners - centre) @ up
        centre = centre + 0.5 * (sx.max() + sx.min()) * right + 0.5 * (sy.max() + sy.min()) * up
        base = centre - (2.0 * float(np.linalg.norm(scene.hi - scene.lo)) + 1.0) * direction
        xs = (np.arange(n) + 0.5 - 0.5 * n) * pixel
        ys = (0.5 * n - 0.5 - np.arange(n)) * pixel
        return cls(direction, right, up, base, xs, ys, pixel)

    def window(self, lo: Array, hi: Array) -> tuple[slice, slice]:
        """The rows and columns of pixels that the box ``lo..hi`` can cover."""
        c = _corners(lo, hi) - self.base
        cols = (c @ self.right - self.xs[0]) / self.pixel
        rows = (self.ys[0] - c @ self.up) / self.pixel
        n = len(self.xs)
        return (
            slice(max(0, math.floor(rows.min())), min(n, math.ceil(rows.max()) + 1)),
            slice(max(0, math.floor(cols.min())), min(n, math.ceil(cols.max()) + 1)),
        )


def _cast(scene: _Scene, camera: _Camera) -> tuple[NDArray[np.float32], NDArray[np.int64], NDArray[np.int64]]:
    """Depth, cell index and surface index (into ``scene.surfaces``) of the nearest hit per pixel (-1: none)."""
    n = len(camera.xs)
    base, up, right = (v.astype(np.float32) for v in (camera.base, camera.up, camera.right))
    xs, ys = camera.xs.astype(np.float32), camera.ys.astype(np.float32)
    depth = np.full((n, n), np.inf, dtype=np.float32)
    cell_of = np.full((n, n), -1, dtype=np.int64)
    surface_of = np.full((n, n), -1, dtype=np.int64)
    for index, (cell, box, global_ids) in enumerate(zip(scene.cells, scene.boxes, scene.global_ids)):
        rows, cols = camera.window(box[0], box[1])
        if rows.start >= rows.stop or cols.start >= cols.stop:
            continue
        origins = base + ys[rows, None, None] * up + xs[None, cols, None] * right
        shape = origins.shape[:2]
        t, which = first_hits(cell, origins.reshape(-1, 3), camera.direction)
        t = t.reshape(shape)
        nearer = t < depth[rows, cols]
        np.copyto(depth[rows, cols], t, where=nearer)
        np.copyto(cell_of[rows, cols], index, where=nearer)
        np.copyto(surface_of[rows, cols], global_ids[which].reshape(shape), where=nearer)
    return depth, cell_of, surface_of


def _shade(
    scene: _Scene, camera: _Camera, depth: Array, cell_of: NDArray[np.int64], surface_of: NDArray[np.int64]
) -> Array:
    """Each hit pixel in its cell's colour, lit by its surface's normal; the background white."""
    n = len(camera.xs)
    d = camera.direction
    key_light = -d * 0.55 + camera.up * 0.6 - camera.right * 0.58
    key_light /= np.linalg.norm(key_light)

    def brightness(normal: Array) -> Array:
        """Ambient, a key light from the upper left, and a little light from the camera."""
        lit: Array = 0.45 + 0.5 * np.maximum(normal @ key_light, 0.0) + 0.12 * np.abs(normal @ d)
        return np.minimum(lit, 1.0)

    flat = np.flatnonzero(cell_of >= 0)
    surfaces = surface_of.ravel()[flat]
    plane_light = np.ones(len(scene.surfaces), dtype=np.float32)
    for k, s in enumerate(scene.surfaces):
        if isinstance(s, AxisPlane):
            normal = np.zeros(3)
            normal[s.axis] = -1.0 if d[s.axis] > 0 else 1.0
            plane_light[k] = brightness(normal)
        elif isinstance(s, Plane):
            normal = np.array([s.a, s.b, s.c], dtype=float)
            normal /= np.linalg.norm(normal)
            plane_light[k] = brightness(-normal if normal @ d > 0 else normal)  # the side facing the camera
    light = plane_light[surfaces]
    for k, s in enumerate(scene.surfaces):
        if not isinstance(s, AxisCylinder):
            continue
        on = np.flatnonzero(surfaces == k)
        row, col = np.divmod(flat[on], n)
        points = camera.base + camera.ys[row, None] * camera.up + camera.xs[col, None] * camera.right
        points += depth.ravel()[flat[on], None] * d
        normal = np.zeros_like(points)
        u, v = other_axes(s.axis)
        normal[:, u] = (points[:, u] - s.center[0]) / s.r
        normal[:, v] = (points[:, v] - s.center[1]) / s.r
        normal[normal @ d > 0.0] *= -1.0  # the side that faces the camera (the inside wall of a hole)
        light[on] = brightness(normal)
    palette = np.vstack([scene.colors, BACKGROUND]).astype(np.float32)  # index -1: the background row
    shade = np.ones(n * n, dtype=np.float32)
    shade[flat] = light
    return (palette[cell_of.ravel()] * shade[:, None]).reshape(n, n, 3)


def _outline(
    scene: _Scene, camera: _Camera, depth: Array, cell_of: NDArray[np.int64], surface_of: NDArray[np.int64]
) -> NDArray[np.bool_]:
    """Pixels on a line: where the face (colour group and surface) changes, or the depth jumps."""
    key = np.where(cell_of >= 0, scene.groups[cell_of] * len(scene.surfaces) + surface_of, -1)
    edges = np.zeros(key.shape, dtype=bool)
    jump = np.float32(DEPTH_JUMP * camera.pixel)
    with np.errstate(invalid="ignore"):  # inf - inf between background pixels
        step = (key[:, :-1] != key[:, 1:]) | (np.abs(depth[:, :-1] - depth[:, 1:]) > jump)
        edges[:, :-1] |= step
        edges[:, 1:] |= step
        step = (key[:-1, :] != key[1:, :]) | (np.abs(depth[:-1, :] - depth[1:, :]) > jump)
        edges[:-1, :] |= step
        edges[1:, :] |= step
    return edges


def _view(scene: _Scene, view: View, pixel: float, n: int) -> Array:
    """One view as ``(n, n, 3)`` floats in 0..1."""
    camera = _Camera.of(view, scene, pixel, n)
    depth, cell_of, surface_of = _cast(scene, camera)
    image = _shade(scene, camera, depth, cell_of, surface_of)
    image[_outline(scene, camera, depth, cell_of, surface_of)] = EDGE
    return image


def _downsample(image: Array, factor: int) -> Array:
    if factor == 1:
        return image
    total = sum(image[i::factor, j::factor] for i in range(factor) for j in range(factor))
    mean: Array = np.asarray(total) / (factor * factor)
    return mean


def render(
    input_cells: Sequence[Cell], output_cells: Sequence[Cell], options: RenderOptions = RenderOptions()
) -> Image:
    """Four views of the part, input cells grey and output cells in colour, as an RGB image.

    Returns:
        An array of shape ``(2 * size, 2 * size, 3)``, dtype uint8: the views two by two.

    Raises:
        CsgptError: bad options, or no cell that is bounded and non-empty (nothing to draw).
        UnsupportedSurfaceError: a cell has a general (tilted) cylinder.
    """
    options.check()
    scene = _scene(input_cells, output_cells, options.color_cells)
    n = options.size * options.supersample
    extent = 0.0
    corners = _corners(scene.lo, scene.hi)
    for view in options.views:
        _, right, up = view.frame()
        extent = max(extent, float(np.ptp(corners @ right)), float(np.ptp(corners @ up)))
    pixel = max(extent, 1e-9) / (n * (1.0 - 2.0 * MARGIN))
    size = options.size
    picture = np.empty((2 * size, 2 * size, 3))
    for k, view in enumerate(options.views):
        i, j = divmod(k, 2)
        tile = _downsample(_view(scene, view, pixel, n), options.supersample)
        tile[[0, -1], :] = BORDER
        tile[:, [0, -1]] = BORDER
        picture[i * size : (i + 1) * size, j * size : (j + 1) * size] = tile
    return np.round(picture * 255.0).astype(np.uint8)
