"""Writes small_flat.pgm and small_flat.yaml: an 8 m x 6 m flat at 5 cm per cell (ROS map_server format).

Rooms: a bedroom (upper left) and a bathroom (lower left) off a living room (upper right), which
opens onto the kitchen (lower right) through a door; 10 cm walls, 80 cm doors, a table in the
living room and a kitchen counter.  Occupied cells are black (0), free cells white (254); a band of
unknown grey (205) surrounds the flat, as map_server's maps have.  Run from this folder:
``python make_small_flat.py``.
"""
from pathlib import Path

import numpy as np

RES = 0.05          # m per cell
SIZE = (8.0, 6.0)   # m, the flat's outer walls
BORDER = 0.25       # m of unknown around the flat

# occupied boxes (x0, x1, y0, y1) in m, in the flat's frame (outer corner at the origin)
WALLS = [
    (0.0, 8.0, 0.0, 0.1), (0.0, 8.0, 5.9, 6.0), (0.0, 0.1, 0.0, 6.0), (7.9, 8.0, 0.0, 6.0),  # outer walls
    (2.95, 3.05, 0.0, 1.0), (2.95, 3.05, 1.8, 4.0), (2.95, 3.05, 4.8, 6.0),  # x = 3 wall, two doors
    (0.0, 3.0, 2.95, 3.05),  # bedroom / bathroom
    (3.0, 5.5, 2.45, 2.55), (6.3, 8.0, 2.45, 2.55),  # living room / kitchen, door at x 5.5-6.3
    (5.0, 6.0, 4.0, 4.8),    # table
    (6.5, 7.9, 0.1, 0.7),    # kitchen counter
]
KITCHEN_DOOR = (5.5, 0.8)  # m: its left edge and width
_KITCHEN_WALL_RIGHT = 9    # WALLS' index of the living room / kitchen wall right of the door


def walls(door_width: float = KITCHEN_DOOR[1]) -> list:
    """``WALLS`` with the living room / kitchen door ``door_width`` m wide (its left edge kept)."""
    out = list(WALLS)
    x0, x1, y0, y1 = out[_KITCHEN_WALL_RIGHT]
    out[_KITCHEN_WALL_RIGHT] = (KITCHEN_DOOR[0] + door_width, x1, y0, y1)
    return out


def image(boxes) -> np.ndarray:
    """The map's cells (rows from the top): unknown around the flat, free inside, ``boxes`` occupied."""
    nx, ny = int(round((SIZE[0] + 2 * BORDER) / RES)), int(round((SIZE[1] + 2 * BORDER) / RES))
    img = np.full((ny, nx), 205, dtype=np.uint8)  # unknown
    b = int(round(BORDER / RES))
    img[b:ny - b, b:nx - b] = 254  # free inside the flat
    for x0, x1, y0, y1 in boxes:
        c0, c1 = b + int(round(x0 / RES)), b + int(round(x1 / RES))
        r0, r1 = ny - b - int(round(y1 / RES)), ny - b - int(round(y0 / RES))  # row 0 is the top
        img[r0:r1, c0:c1] = 0
    return img


def write_map(folder, name: str, img: np.ndarray, comment: str | None = None) -> None:
    """``folder/name.pgm`` (binary PGM, with a ``# comment`` line if given) and ``folder/name.yaml``
    (map_server's metadata: ``RES``, the origin at the unknown band's corner)."""
    folder = Path(folder)
    ny, nx = img.shape
    comment_line = "" if comment is None else f"# {comment}\n"
    with open(folder / f"{name}.pgm", "wb") as f:
        f.write(f"P5\n{comment_line}{nx} {ny}\n255\n".encode())
        f.write(img.tobytes())
    (folder / f"{name}.yaml").write_text(
        f"image: {name}.pgm\n"
        f"resolution: {RES}\n"
        f"origin: [{-BORDER}, {-BORDER}, 0.0]\n"
        "negate: 0\n"
        "occupied_thresh: 0.65\n"
        "free_thresh: 0.196\n")


def main():
    write_map(Path(__file__).resolve().parent, "small_flat", image(WALLS), f"small flat, {RES} m per cell")


if __name__ == "__main__":
    main()
