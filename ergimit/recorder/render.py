"""Drawing the cart-pole, its track and the HUD into a pygame surface (the recorder and the replay share it).

A `View` maps the plant's world (metres, y up, the pivot on the rail) into one rectangular panel of
the surface, sized so that the whole track and the pole's full circle fit. `draw_panel` paints one
state with its HUD: title, detail line, the success indicator (and the success set drawn as a green
wedge above the pivot), a mode banner, centred messages and a key hint.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pygame
import pygame.gfxdraw

from ..systems import CartPole

BACKGROUND = (22, 25, 31)
TEXT = (232, 235, 240)
DIM = (140, 147, 158)
TICKS = (52, 58, 68)
RAIL = (150, 157, 168)
WEDGE = (34, 64, 48)         # the success set, pole outside it
WEDGE_INSIDE = (48, 150, 88)  # the success set, pole inside it
INSIDE = (70, 200, 115)
NEGATIVE = (214, 72, 72)
PANEL_LINE = (60, 66, 78)


@dataclass(frozen=True)
class Palette:
    """Colours of one cart-pole: the recorded attempt, or a reconstruction beside it."""

    cart: tuple[int, int, int]
    pole: tuple[int, int, int]
    bob: tuple[int, int, int]


RECORDED = Palette(cart=(66, 133, 244), pole=(236, 214, 170), bob=(250, 160, 60))
RECONSTRUCTION = Palette(cart=(150, 110, 230), pole=(214, 200, 240), bob=(190, 140, 255))


@dataclass
class Hud:
    """What the panel says besides the cart-pole."""

    title: str                       # top left, large
    detail: str = ""                 # under the title
    inside: bool | None = None       # success indicator, top right (None: not shown)
    inside_time: float | None = None  # seconds inside the success set so far, under the indicator
    banner: str = ""                 # mode banner, centred under the title line (the what-not-to-do mode)
    message: tuple[str, ...] = ()    # centred lines over the scene (between attempts)
    hint: str = ""                   # bottom line: the keys
    progress: float | None = None    # share of the attempt's time gone, a bar along the panel's top


_FONTS: dict[int, pygame.font.Font] = {}


def font(size: int) -> pygame.font.Font:
    """pygame's default font at a pixel size (cached; initialises pygame.font on first use)."""
    if size not in _FONTS:
        if not pygame.font.get_init():
            pygame.font.init()
        _FONTS[size] = pygame.font.Font(None, size)
    return _FONTS[size]


class View:
    """World (m) to pixels in one panel: track centred, room for the pole upright and hanging."""

    def __init__(self, rect, plant: CartPole, hint: bool = True):
        self.rect = pygame.Rect(rect)
        self.plant = plant
        w, h = self.rect.size
        self.pad = max(4, round(0.02 * w))
        self.big = max(12, round(0.034 * w))
        self.small = max(12, round(0.026 * w))
        top = 2 * self.pad + self.big + self.small
        bottom = self.small + 2 * self.pad if hint else self.pad
        span_x = 2.0 * (plant.track_half_length + 0.6)
        span_y = 2.0 * plant.length + 0.7
        self.scale = min(0.96 * w / span_x, (h - top - bottom) / span_y)
        free = h - top - bottom - span_y * self.scale
        self.rail_y = self.rect.top + top + free / 2 + (plant.length + 0.35) * self.scale

    def point(self, x: float, y: float) -> tuple[float, float]:
        """Pixel of the world point (x, y); y up, 0 on the rail."""
        return self.rect.centerx + x * self.scale, self.rail_y - y * self.scale

    def world_x(self, px: float) -> float:
        """Track position (m) under a pixel column, clipped to the track."""
        x = (px - self.rect.centerx) / self.scale
        return float(np.clip(x, -self.plant.track_half_length, self.plant.track_half_length))


def draw_panel(surface: pygame.Surface, view: View, state, hud: Hud, success: tuple[float, float],
               palette: Palette = RECORDED, marker: float | None = None) -> None:
    """Paint one cart-pole state [theta, theta_dot, x, x_dot] and its HUD into the view's panel.

    `success` = (theta, theta_dot) bounds of the success set; `marker` a track position to flag
    (the mouse target).
    """
    surface.fill(BACKGROUND, view.rect)
    _draw_track(surface, view)
    theta, x = float(state[0]), float(state[2])
    _draw_wedge(surface, view, x, success[0], WEDGE_INSIDE if hud.inside else WEDGE)
    if marker is not None:
        _draw_marker(surface, view, marker)
    _draw_cartpole(surface, view, x, theta, palette)
    _draw_hud(surface, view, hud)


def _draw_track(surface, view: View) -> None:
    """The rail with its end stops and a tick every metre."""
    half = view.plant.track_half_length
    s = view.scale
    for m in range(-int(half), int(half) + 1):
        px, py = view.point(m, 0.0)
        pygame.draw.line(surface, TICKS, (px, py + 0.22 * s), (px, py + 0.34 * s), max(1, round(0.02 * s)))
    left, y = view.point(-half, 0.0)
    right, _ = view.point(half, 0.0)
    pygame.draw.line(surface, RAIL, (left, y), (right, y), max(2, round(0.04 * s)))
    for end in (left, right):
        pygame.draw.line(surface, RAIL, (end, y - 0.25 * s), (end, y + 0.25 * s), max(3, round(0.07 * s)))


def _draw_wedge(surface, view: View, x: float, theta_max: float, colour) -> None:
    """The success set |theta| < theta_max as a sector of the pole's circle above the pivot."""
    angles = np.linspace(-theta_max, theta_max, 24)
    r = view.plant.length
    points = [view.point(x, 0.0)] + [view.point(x + r * np.sin(a), r * np.cos(a)) for a in angles]
    pygame.gfxdraw.filled_polygon(surface, points, colour)
    pygame.gfxdraw.aapolygon(surface, points, colour)


def _draw_marker(surface, view: View, x: float) -> None:
    """A small triangle under the rail where the mouse is pulling the cart."""
    px, py = view.point(x, 0.0)
    s = view.scale
    tip = py + 0.38 * s
    pts = [(px, tip), (px - 0.14 * s, tip + 0.22 * s), (px + 0.14 * s, tip + 0.22 * s)]
    pygame.gfxdraw.filled_polygon(surface, pts, DIM)
    pygame.gfxdraw.aapolygon(surface, pts, DIM)


def _draw_cartpole(surface, view: View, x: float, theta: float, palette: Palette) -> None:
    """Cart (rounded box on two wheels), pole as a thick anti-aliased bar, bob at its end."""
    s = view.scale
    cx, cy = view.point(x, 0.0)
    cart = pygame.Rect(0, 0, round(0.9 * s), round(0.36 * s))
    cart.center = (round(cx), round(cy))
    for wx in (-0.28, 0.28):
        pygame.gfxdraw.aacircle(surface, round(cx + wx * s), round(cy + 0.18 * s), max(2, round(0.08 * s)), RAIL)
        pygame.gfxdraw.filled_circle(surface, round(cx + wx * s), round(cy + 0.18 * s), max(2, round(0.08 * s)), RAIL)
    pygame.draw.rect(surface, palette.cart, cart, border_radius=max(2, round(0.08 * s)))
    l = view.plant.length
    tip = view.point(x + l * np.sin(theta), l * np.cos(theta))
    _thick_line(surface, (cx, cy), tip, max(3.0, 0.07 * s), palette.pole)
    r = max(3, round(0.13 * s))
    pygame.gfxdraw.aacircle(surface, round(tip[0]), round(tip[1]), r, palette.bob)
    pygame.gfxdraw.filled_circle(surface, round(tip[0]), round(tip[1]), r, palette.bob)
    pygame.gfxdraw.aacircle(surface, round(cx), round(cy), max(2, round(0.05 * s)), BACKGROUND)
    pygame.gfxdraw.filled_circle(surface, round(cx), round(cy), max(2, round(0.05 * s)), BACKGROUND)


def _thick_line(surface, a, b, width: float, colour) -> None:
    """An anti-aliased bar of `width` pixels from a to b."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    d = b - a
    n = np.array([-d[1], d[0]]) / max(np.hypot(*d), 1e-9) * width / 2
    pts = [tuple(a + n), tuple(b + n), tuple(b - n), tuple(a - n)]
    pygame.gfxdraw.filled_polygon(surface, pts, colour)
    pygame.gfxdraw.aapolygon(surface, pts, colour)


def _text(surface, text: str, size: int, colour, **where) -> pygame.Rect:
    """Blit anti-aliased text placed by a pygame.Rect attribute (topleft=..., midtop=...)."""
    img = font(size).render(text, True, colour)
    rect = img.get_rect(**where)
    surface.blit(img, rect)
    return rect


def _pill(surface, text: str, size: int, fg, bg, anchor: str, at) -> pygame.Rect:
    """Text on a rounded, filled label whose `anchor` point (a pygame.Rect attribute) sits at `at`."""
    img = font(size).render(text, True, fg)
    rect = img.get_rect().inflate(size, size // 2)
    setattr(rect, anchor, at)
    pygame.draw.rect(surface, bg, rect, border_radius=rect.height // 2)
    surface.blit(img, img.get_rect(center=rect.center))
    return rect


def _draw_hud(surface, view: View, hud: Hud) -> None:
    r, pad = view.rect, view.pad
    if hud.progress is not None:
        bar = pygame.Rect(r.left, r.top, r.width, max(3, pad // 3))
        pygame.draw.rect(surface, TICKS, bar)
        bar.width = round(r.width * min(max(hud.progress, 0.0), 1.0))
        pygame.draw.rect(surface, DIM, bar)
    title = _text(surface, hud.title, view.big, TEXT, topleft=(r.left + pad, r.top + pad))
    below = title.bottom + pad // 3
    if hud.detail:
        _text(surface, hud.detail, view.small, DIM, topleft=(title.left, below))
    if hud.inside is not None:
        fg, bg = (BACKGROUND, INSIDE) if hud.inside else (DIM, TICKS)
        pill = _pill(surface, "INSIDE" if hud.inside else "outside", view.small, fg, bg,
                     "topright", (r.right - pad, r.top + pad))
        if hud.inside_time is not None:
            _text(surface, f"inside {hud.inside_time:4.1f} s", view.small, DIM,
                  topright=(pill.right, pill.bottom + pad // 3))
    if hud.banner:
        _pill(surface, hud.banner, view.small, TEXT, NEGATIVE, "midtop", (r.centerx, below))
    if hud.message:
        _draw_message(surface, view, hud.message)
    if hud.hint:
        _text(surface, hud.hint, view.small, DIM, midbottom=(r.centerx, r.bottom - pad))


def _draw_message(surface, view: View, lines: tuple[str, ...]) -> None:
    """Centred lines on a dark box above the rail (where the upright pole would be)."""
    imgs = [font(view.big if i == 0 else view.small).render(t, True, TEXT if i == 0 else DIM)
            for i, t in enumerate(lines)]
    gap = view.pad // 2
    height = sum(i.get_height() for i in imgs) + gap * (len(imgs) - 1)
    width = max(i.get_width() for i in imgs)
    box = pygame.Rect(0, 0, width + 4 * view.pad, height + 2 * view.pad)
    box.center = (view.rect.centerx, round(view.rail_y - 0.55 * view.plant.length * view.scale))
    pygame.draw.rect(surface, BACKGROUND, box, border_radius=view.pad)
    pygame.draw.rect(surface, PANEL_LINE, box, width=2, border_radius=view.pad)
    y = box.top + view.pad
    for img in imgs:
        surface.blit(img, img.get_rect(midtop=(box.centerx, y)))
        y += img.get_height() + gap
