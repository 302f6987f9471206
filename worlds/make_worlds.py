"""Write the occupancy-grid worlds of this folder (ROS map_server PGM + YAML).

A maintainer's script, not a command (tests/test_worlds.py runs it into a temporary
folder): ``python worlds/make_worlds.py [OUT_DIR]`` (default: this folder). Every map is
drawn from a fixed seed, so the files are reproducible; nothing here was tuned on a run.

- ``plus.yaml``: a plus maze, four 2.7 m arms 1.2 m wide from a 1.2 m centre, 5 cm cells.
- ``slam_arena.yaml``: what a robot's SLAM leaves of a 5.7 m x 5.2 m arena with nine
  pillars: ragged 1-3-cell walls, each 0.25 m pillar a lidar ring of cells (its inside
  unknown), unknown space outside the walls, stray occupied cells (noise), 5 cm cells.
- ``office.yaml``: an 8.4 m x 6.4 m office, four rooms off a 1.6 m corridor with 0.8 m
  doors (larger than today's unique range of the place code: it is refused at load).
- ``hex_pillars.yaml``: a hexagonal arena 5.6 m across its corners with a 3 x 3 grid of
  round pillars (0.3 m across, 1.1 m apart), like the TurtleBot3 world: no wall is
  axis-aligned; ragged 1-2-cell SLAM edges, unknown outside.
- ``padded.yaml``: a 4.6 m x 3.6 m room with a table (a free-standing block) inside the
  unknown padding a robot's SLAM leaves all round: a 19.2 m x 19.2 m image (384 x 384 cells,
  as ROBOTIS's map_server files of the TurtleBot3 world) of which the room is a corner.
- ``rotated_room.yaml``: a 5.0 m x 4.0 m room rotated by 3 degrees with ragged SLAM walls,
  a cabinet along one wall and a free-standing box.
- ``dead_ends.yaml``: a 6.0 m x 5.0 m maze of 0.9 m corridors with four dead ends and one
  loop round a block.
- ``shop_floor.yaml``: a ~15 m x 9.6 m shop floor (larger than 7 m: ``Maze.from_yaml``
  refuses it without ``max_extent``; ``gridbot run`` takes it, within the place code's
  35 m): four 6 m shelf rows with 1.4 m aisles, three tables
  turned by 10 degrees, a curved wall (the north-east corner rounded, 3 m radius); ragged
  1-2-cell SLAM edges, unknown outside.
- ``warehouse.yaml``: a ~30 m x 23 m warehouse: two blocks of four 11 m rack rows (1.2 m
  deep, 2.8 m aisles) with a 3 m cross aisle and two columns in it, a staging area with
  pallets and a 14 m loading bay (a 2.5 m recess in the north wall with dock bumpers);
  ragged 1-2-cell SLAM edges, unknown outside.
- ``heldout_l_room.yaml``, ``heldout_ring.yaml``: two worlds kept out of all tuning (an
  L-shaped room with two free-standing boxes rotated by 20 degrees; a ring corridor around
  a block with a side room behind a 0.9 m door), run only for the reported results.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from PIL import Image

FREE, UNKNOWN, OCC = 254, 205, 0
RES = 0.05


def _write(out: Path, name: str, img: np.ndarray, extra: str = "") -> Path:
    Image.fromarray(img.astype(np.uint8)).save(out / f"{name}.pgm")
    path = out / f"{name}.yaml"
    path.write_text(
        f"image: {name}.pgm\nresolution: {RES}\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
        f"occupied_thresh: 0.65\nfree_thresh: 0.196\nname: {name}\n{extra}"
    )
    return path


def plus() -> np.ndarray:
    n = int(round((2 * 2.7 + 1.2) / RES)) + 4  # arms + centre + wall cells
    img = np.full((n, n), UNKNOWN, np.uint8)
    c0, c1 = (n - 24) // 2, (n - 24) // 2 + 24  # the 1.2 m corridor band (24 cells)
    img[2:-2, c0:c1] = FREE
    img[c0:c1, 2:-2] = FREE
    free = img == FREE
    grown = np.zeros_like(free)  # a 1-cell wall around the free space
    for dr in (-1, 0, 1):
        for dc in (-1, 0, 1):
            grown |= np.roll(np.roll(free, dr, 0), dc, 1)
    img[grown & ~free] = OCC
    return img


def slam_arena(seed: int = 11) -> np.ndarray:
    rng = np.random.default_rng(seed)
    h, w = int(5.2 / RES), int(5.7 / RES)
    pad = 6
    img = np.full((h + 2 * pad, w + 2 * pad), UNKNOWN, np.uint8)
    img[pad : pad + h, pad : pad + w] = FREE
    # ragged walls: 1-3 cells thick, changing every few cells
    for k in range(h):
        t = rng.integers(1, 4)
        img[pad + k, pad : pad + t] = OCC
        img[pad + k, pad + w - rng.integers(1, 4) : pad + w] = OCC
    for k in range(w):
        img[pad : pad + rng.integers(1, 4), pad + k] = OCC
        img[pad + h - rng.integers(1, 4) : pad + h, pad + k] = OCC
    # nine pillars, 0.25 m across: a ring of cells, unknown inside
    yy, xx = np.mgrid[0 : img.shape[0], 0 : img.shape[1]]
    for i in range(3):
        for j in range(3):
            cy = pad + (i + 1) * h / 4 + rng.uniform(-4, 4)
            cx = pad + (j + 1) * w / 4 + rng.uniform(-4, 4)
            r = np.hypot(yy - cy, xx - cx)
            img[r < 2.5 - 1.0] = UNKNOWN
            img[(r >= 1.5) & (r < 2.6)] = OCC
    # stray returns in the free space (lidar noise SLAM kept)
    free = np.argwhere(img == FREE)
    for r, c in free[rng.choice(len(free), 25, replace=False)]:
        img[r, c] = OCC
    return img


def office() -> np.ndarray:
    h, w = int(6.4 / RES), int(8.4 / RES)
    img = np.full((h, w), FREE, np.uint8)
    img[[0, -1], :] = img[:, [0, -1]] = OCC
    img[:2, :] = img[-2:, :] = OCC
    img[:, :2] = img[:, -2:] = OCC
    cy0, cy1 = h // 2 - 16, h // 2 + 16  # the 1.6 m corridor, rows
    img[cy0 : cy0 + 2, :] = OCC
    img[cy1 - 2 : cy1, :] = OCC
    img[:cy0, w // 2 - 1 : w // 2 + 1] = OCC  # rooms split in two on each side
    img[cy1:, w // 2 - 1 : w // 2 + 1] = OCC
    for x in (w // 4, 3 * w // 4):  # one 0.8 m door into each room
        img[cy0 : cy0 + 2, x - 8 : x + 8] = FREE
        img[cy1 - 2 : cy1, x - 8 : x + 8] = FREE
    return img


def _grid(h_m: float, w_m: float, pad: int = 4):
    """An all-unknown image of ``h_m`` x ``w_m`` (+ ``pad`` cells each side) and the
    world coordinates (x, y in m, y up, origin at the image's bottom left) of its cells."""
    h, w = int(round(h_m / RES)) + 2 * pad, int(round(w_m / RES)) + 2 * pad
    img = np.full((h, w), UNKNOWN, np.uint8)
    rows, cols = np.mgrid[0:h, 0:w]
    return img, (cols + 0.5) * RES, (h - rows - 0.5) * RES


def _ragged(img: np.ndarray, free: np.ndarray, rng, thick=(1, 3)) -> np.ndarray:
    """``free`` cells free, and the solid around them a wall of ``thick`` cells (the
    number drawn per wall cell, as SLAM leaves a wall's returns); the rest unknown."""
    from scipy import ndimage

    img[free] = FREE
    depth = ndimage.distance_transform_cdt(~free, metric="chessboard")
    want = rng.integers(thick[0], thick[1] + 1, size=img.shape)
    img[(~free) & (depth <= want)] = OCC
    return img


def _rot(x, y, cx, cy, deg):
    """Coordinates ``(x, y)`` turned by ``-deg`` about ``(cx, cy)`` (a frame turned by deg)."""
    a = np.radians(deg)
    dx, dy = x - cx, y - cy
    return cx + dx * np.cos(a) + dy * np.sin(a), cy - dx * np.sin(a) + dy * np.cos(a)


def hex_pillars(seed: int = 21) -> np.ndarray:
    rng = np.random.default_rng(seed)
    size = 5.6  # across the corners
    img, x, y = _grid(size * np.sqrt(3) / 2 + 0.4, size + 0.4)
    cx, cy, r = x.mean(), y.mean(), size / 2
    # a regular hexagon with two corners on the x axis: |y| <= r sin60, and the slanted sides
    dx, dy = np.abs(x - cx), np.abs(y - cy)
    inside = (dy <= r * np.sqrt(3) / 2 - 0.05) & (np.sqrt(3) * dx + dy <= np.sqrt(3) * r - 0.1)
    for i in (-1, 0, 1):
        for j in (-1, 0, 1):
            px, py = (
                cx + 1.1 * i + rng.uniform(-0.05, 0.05),
                cy + 1.1 * j + rng.uniform(-0.05, 0.05),
            )
            inside &= np.hypot(x - px, y - py) > 0.15
    return _ragged(img, inside, rng, (1, 2))


def padded(seed: int = 22) -> np.ndarray:
    rng = np.random.default_rng(seed)
    img = np.full((384, 384), UNKNOWN, np.uint8)
    rows, cols = np.mgrid[0:384, 0:384]
    x, y = (cols + 0.5) * RES, (384 - rows - 0.5) * RES
    x0, y0 = 11.3, 10.2  # the room's corner in the image: off its centre, as SLAM leaves it
    inside = (x > x0) & (x < x0 + 4.6) & (y > y0) & (y < y0 + 3.6)
    inside &= ~((x > x0 + 2.6) & (x < x0 + 3.6) & (y > y0 + 1.2) & (y < y0 + 2.0))  # a table
    return _ragged(img, inside, rng, (1, 3))


def rotated_room(seed: int = 23) -> np.ndarray:
    rng = np.random.default_rng(seed)
    img, x, y = _grid(4.6, 5.6)
    cx, cy = x.mean(), y.mean()
    u, v = _rot(x, y, cx, cy, 3.0)  # the room's own frame, turned by 3 degrees
    inside = (np.abs(u - cx) < 2.5) & (np.abs(v - cy) < 2.0)
    inside &= ~((u - cx > -1.5) & (u - cx < 0.3) & (v - cy > 1.55))  # a cabinet on the wall
    inside &= ~((np.abs(u - cx - 1.0) < 0.3) & (np.abs(v - cy + 0.6) < 0.3))  # a box
    img = _ragged(img, inside, rng, (1, 3))
    free = np.argwhere(img == FREE)  # stray returns SLAM kept
    for r, c in free[rng.choice(len(free), 12, replace=False)]:
        img[r, c] = OCC
    return img


def dead_ends() -> np.ndarray:
    img, x, y = _grid(5.0, 6.0)
    x, y = x - 0.2, y - 0.2  # the maze's own frame: walls 0.1 m thick around 0..6 x 0..5 m
    corridors = [  # (x0, y0, x1, y1), 1.0 m wide
        (0.1, 0.1, 5.9, 1.0),  # the bottom, a dead end at its right end
        (0.1, 0.1, 1.0, 4.9),  # the left side
        (0.1, 4.0, 4.6, 4.9),  # the top, past the loop to a dead end at x = 4.6
        (2.6, 0.1, 3.5, 4.9),  # the middle: closes the loop round the left block
        (2.6, 2.0, 5.9, 2.9),  # a branch to the right, a dead end at x = 5.9
        (1.0, 2.0, 1.7, 2.7),  # a short dead end off the left side, into the block
    ]
    inside = np.zeros(x.shape, bool)
    for a, b, c, d in corridors:
        inside |= (x > a) & (x < c) & (y > b) & (y < d)
    from scipy import ndimage

    img[inside] = FREE
    img[ndimage.binary_dilation(inside, np.ones((3, 3)), iterations=2) & ~inside] = OCC
    return img


def heldout_l_room(seed: int = 31) -> np.ndarray:
    rng = np.random.default_rng(seed)
    img, x, y = _grid(5.4, 6.0)
    x, y = x - 0.2, y - 0.2
    inside = ((x > 0) & (x < 5.6) & (y > 0) & (y < 2.4)) | ((x > 0) & (x < 2.6) & (y > 0)
                                                              & (y < 5.0))  # fmt: skip
    for bx, by in ((3.8, 1.2), (1.3, 3.6)):  # two boxes, turned by 20 degrees
        u, v = _rot(x, y, bx, by, 20.0)
        inside &= ~((np.abs(u - bx) < 0.35) & (np.abs(v - by) < 0.25))
    return _ragged(img, inside, rng, (1, 2))


def heldout_ring(seed: int = 32) -> np.ndarray:
    rng = np.random.default_rng(seed)
    img, x, y = _grid(5.2, 6.2)
    x, y = x - 0.2, y - 0.2
    ring = (x > 0) & (x < 4.2) & (y > 0) & (y < 5.0)
    ring &= ~((x > 1.1) & (x < 3.1) & (y > 1.1) & (y < 3.9))  # the block the ring goes round
    room = (x > 4.4) & (x < 6.0) & (y > 2.0) & (y < 4.6)
    door = (x >= 4.2) & (x <= 4.4) & (y > 2.9) & (y < 3.8)  # 0.9 m
    return _ragged(img, ring | room | door, rng, (1, 2))


def shop_floor(seed: int = 41) -> np.ndarray:
    rng = np.random.default_rng(seed)
    img, x, y = _grid(9.6, 15.0)
    x, y = x - 0.2, y - 0.2
    inside = (x > 0) & (x < 14.6) & (y > 0) & (y < 9.2)
    cx, cy, r = 14.6 - 3.0, 9.2 - 3.0, 3.0  # the curved wall: a corner rounded
    inside &= ~((x > cx) & (y > cy) & ((x - cx) ** 2 + (y - cy) ** 2 > r * r))
    for k in range(4):  # shelf rows, 6 m x 0.6 m, 1.4 m aisles
        y0 = 1.2 + 2.0 * k
        inside &= ~((x > 1.5) & (x < 7.5) & (y > y0) & (y < y0 + 0.6))
    for bx, by in ((10.0, 2.0), (11.6, 4.4), (9.6, 6.6)):  # tables, turned by 10 degrees
        u, v = _rot(x, y, bx, by, 10.0)
        inside &= ~((np.abs(u - bx) < 0.6) & (np.abs(v - by) < 0.4))
    return _ragged(img, inside, rng, (1, 2))


def warehouse(seed: int = 42) -> np.ndarray:
    rng = np.random.default_rng(seed)
    img, x, y = _grid(23.0, 30.0)
    x, y = x - 0.2, y - 0.2
    inside = (x > 0) & (x < 29.6) & (y > 0) & (y < 20.0)
    inside |= (x > 7.8) & (x < 21.8) & (y >= 20.0) & (y < 22.5)  # the loading bay
    for k in range(4):  # rack rows, 1.2 m deep, 2.8 m aisles, in two blocks
        y0 = 2.4 + 4.0 * k
        for x0 in (1.5, 16.8):
            inside &= ~((x > x0) & (x < x0 + 11.3) & (y > y0) & (y < y0 + 1.2))
    for cy in (5.2, 13.2):  # columns in the cross aisle (12.8 .. 16.8 m)
        inside &= ~((np.abs(x - 14.8) < 0.2) & (np.abs(y - cy) < 0.2))
    for bx, by in ((5.0, 18.0), (9.5, 18.4), (20.0, 17.8), (24.5, 18.2)):  # pallets
        inside &= ~((np.abs(x - bx) < 0.6) & (np.abs(y - by) < 0.5))
    for bx in np.arange(9.3, 21.8, 3.0):  # dock bumpers along the bay's back wall
        inside &= ~((np.abs(x - bx) < 0.15) & (y > 22.2))
    return _ragged(img, inside, rng, (1, 2))


def main(out: Path) -> list[Path]:
    out.mkdir(parents=True, exist_ok=True)
    return [
        _write(out, "plus", plus()),
        _write(out, "slam_arena", slam_arena()),
        _write(out, "office", office(), "start: {x: 1.0, y: 3.2, heading: 0.0}\n"),
        _write(out, "hex_pillars", hex_pillars()),
        _write(out, "padded", padded()),
        _write(out, "rotated_room", rotated_room()),
        _write(out, "dead_ends", dead_ends()),
        _write(out, "shop_floor", shop_floor()),
        _write(out, "warehouse", warehouse()),
        _write(out, "heldout_l_room", heldout_l_room()),
        _write(out, "heldout_ring", heldout_ring()),
    ]


if __name__ == "__main__":
    for p in main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).parent):
        print(p)
