"""A name tag above each robot of a side-by-side scene.

Several robots side by side (``ftc paper --html``'s ``all.html``) are
told apart by a label drawn in the scene above each one, facing the
camera, so that it stays with its robot when the page is resized or the
view turned. meshcat draws no text, so the label is a picture of it
(a PNG drawn by matplotlib) on a thin box.
"""

from __future__ import annotations

import io
import warnings
from dataclasses import dataclass

import meshcat.geometry as mg
import numpy as np

#: Height of a label, as a fraction of the robot's extent on screen.
HEIGHT_FRACTION = 0.2
#: Gap between the robot's top and the label's bottom, in label heights.
_GAP = 0.6
#: Pixel height the label's picture is drawn at.
_PIXELS = 96


@dataclass(frozen=True)
class Caption:
    """Where one label sits, in its robot's coordinates.

    Attributes:
        text: The label.
        center: Its centre, shape (3,), [m].
        right: The screen's horizontal, shape (3,).
        up: The screen's vertical, shape (3,).
        width: Its width [m].
        height: Its height [m].
        png: Its picture.
    """

    text: str
    center: np.ndarray
    right: np.ndarray
    up: np.ndarray
    width: float
    height: float
    png: bytes

    def corners(self) -> np.ndarray:
        """Return the four corners, shape (4, 3), [m]."""
        w, h = 0.5 * self.width, 0.5 * self.height
        return np.array(
            [
                self.center + sx * w * self.right + sy * h * self.up
                for sx in (-1, 1)
                for sy in (-1, 1)
            ]
        )


def place(text, cloud, right, up, max_width) -> Caption:
    """Return the label of a robot whose points are ``cloud``.

    Centred over the robot on screen, just above its highest point.

    Args:
        text: The label.
        cloud: Points the robot reaches, shape (P, 3), [m].
        right: The screen's horizontal (unit), shape (3,).
        up: The screen's vertical (unit), shape (3,).
        max_width: Widest the label may be [m] (the room between robots).
    """
    png, aspect = label_png(text)
    along_right, along_up = cloud @ right, cloud @ up
    height = HEIGHT_FRACTION * max(float(np.ptp(along_up)), 0.5)
    width = height * aspect
    if width > max_width:
        width, height = max_width, max_width / aspect
    view = np.cross(right, up)
    depth = float(np.mean(cloud @ view))
    center = (
        0.5 * (along_right.min() + along_right.max()) * right
        + (along_up.max() + (_GAP + 0.5) * height) * up
        + depth * view
    )
    return Caption(text, center, right, up, width, height, png)


def label_png(text: str) -> tuple[bytes, float]:
    """Return a PNG of ``text`` (white on a dark tag) and its aspect.

    The text is drawn as it is (no mathtext: ``$`` stays a dollar); a
    character the font lacks is drawn as its box, without the warning
    matplotlib gives for it (a label is not worth one).

    Returns:
        ``(png, width / height)``.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    dpi = 100.0
    fig = Figure(figsize=(1.0, _PIXELS / dpi), dpi=dpi)
    canvas = FigureCanvasAgg(fig)
    label = fig.text(
        0.5,
        0.5,
        text,
        ha="center",
        va="center",
        color="white",
        fontsize=0.45 * _PIXELS * 72 / dpi,
        fontweight="bold",
        parse_math=False,
        bbox={"boxstyle": "round,pad=0.3", "fc": "#191970", "ec": "white"},
    )
    buffer = io.BytesIO()
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", "Glyph .* missing from font")
        canvas.draw()
        box = label.get_bbox_patch().get_window_extent(canvas.get_renderer())
        width = max(box.width + 16.0, float(_PIXELS))
        fig.set_size_inches(width / dpi, _PIXELS / dpi)
        fig.savefig(buffer, format="png", dpi=dpi, transparent=True)
    return buffer.getvalue(), width / _PIXELS


def add(vis, path: str, caption: Caption) -> None:
    """Draw ``caption`` at ``path`` of ``vis`` (under its robot's node)."""
    texture = mg.ImageTexture(image=mg.PngImage(caption.png))
    material = mg.MeshBasicMaterial(map=texture, transparent=True)
    # A box 1 mm deep: meshcat has no plane; its front face carries the
    # picture upright, facing the camera.
    box = mg.Box([caption.width, caption.height, 1e-3])
    vis[path].set_object(box, material)
    T = np.eye(4)
    view = np.cross(caption.right, caption.up)
    T[:3, :3] = np.column_stack([caption.right, caption.up, view])
    T[:3, 3] = caption.center
    vis[path].set_transform(T)
