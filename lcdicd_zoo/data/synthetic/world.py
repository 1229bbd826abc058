"""The world: frame sizes and shared styles common to every place of one config."""

from __future__ import annotations

from dataclasses import dataclass

from lcdicd_zoo.data.synthetic.config import SyntheticConfig
from lcdicd_zoo.data.synthetic.styles import BuildingStyle, TreeStyle, make_palette


@dataclass(frozen=True)
class World:
    """Derived constants shared by every place of one config."""

    cfg: SyntheticConfig
    w: int  # output image size
    h: int
    wc: int  # canonical canvas size (canvas_scale times the output size)
    hc: int
    u: float  # the unit of every scene size: the canvas height in px
    building_styles: tuple[BuildingStyle, ...]
    tree_styles: tuple[TreeStyle, ...]

    @property
    def visible_x(self) -> tuple[float, float]:
        """The canvas columns an unjittered camera sees (the output width, centred)."""
        m = (self.wc - self.w) / 2.0
        return m, self.wc - m


def make_world(cfg: SyntheticConfig) -> World:
    w, h = cfg.image_width, cfg.image_height
    wc, hc = int(round(w * cfg.canvas_scale)), int(round(h * cfg.canvas_scale))
    bs, ts = make_palette(cfg)
    return World(cfg, w, h, wc, hc, float(hc), bs, ts)
