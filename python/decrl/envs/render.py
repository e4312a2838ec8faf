"""Top-down drawings of the simulators as RGB arrays (NumPy only): the 3-D mountain car's
height map with the car and the goal corner, and the robot-and-ball field."""
import math

import numpy as np

_GRASS = np.array([40, 120, 50], np.uint8)
_LINE = np.array([235, 235, 235], np.uint8)
_BALL = np.array([250, 140, 20], np.uint8)
_ROBOT = np.array([30, 60, 200], np.uint8)
_HEAD = np.array([250, 250, 60], np.uint8)
_CAR = np.array([220, 30, 30], np.uint8)


def _disc(img, cx, cy, r, colour):
    """Fills the disc of radius r pixels around (cx, cy) (pixel coordinates)."""
    h, w = img.shape[:2]
    x0, x1 = max(int(cx - r), 0), min(int(cx + r) + 2, w)
    y0, y1 = max(int(cy - r), 0), min(int(cy + r) + 2, h)
    if x0 >= x1 or y0 >= y1:
        return
    yy, xx = np.mgrid[y0:y1, x0:x1]
    img[y0:y1, x0:x1][(xx - cx) ** 2 + (yy - cy) ** 2 <= r * r] = colour


def _square(img, cx, cy, half, theta, colour):
    """Fills the square of half-side `half` pixels centred at (cx, cy), turned by theta
    (counter-clockwise in the field frame, so clockwise on the image, whose y points down)."""
    h, w = img.shape[:2]
    reach = half * 1.5
    x0, x1 = max(int(cx - reach), 0), min(int(cx + reach) + 2, w)
    y0, y1 = max(int(cy - reach), 0), min(int(cy + reach) + 2, h)
    if x0 >= x1 or y0 >= y1:
        return
    yy, xx = np.mgrid[y0:y1, x0:x1]
    dx, dy = xx - cx, cy - yy
    c, s = math.cos(theta), math.sin(theta)
    u, v = c * dx + s * dy, -s * dx + c * dy
    img[y0:y1, x0:x1][(np.abs(u) <= half) & (np.abs(v) <= half)] = colour


class McarCanvas:
    """The height map sin(3x) + sin(3y) over the position box, drawn once; frames add the car."""

    def __init__(self, low, high, goal=0.5, size=200):
        self.low, self.high, self.size = low, high, size
        xs = np.linspace(low, high, size)
        hmap = np.sin(3 * xs)[None, :] + np.sin(3 * xs)[::-1, None]  # rows: y from the top
        shade = ((hmap + 2) / 4 * 160 + 60).astype(np.uint8)
        self.base = np.stack([shade // 2, shade, shade // 2], axis=-1)
        g = int(round((goal - low) / (high - low) * (size - 1)))
        self.base[: size - g, g:] = (self.base[: size - g, g:] * 0.5 + np.array([120, 100, 0])).astype(np.uint8)

    def frame(self, x, y):
        img = self.base.copy()
        k = (self.size - 1) / (self.high - self.low)
        _disc(img, (x - self.low) * k, (self.high - y) * k, 4, _CAR)
        return img


class FieldCanvas:
    """The field (lines, goal or success line, target) drawn once, at `ppm` pixels per metre;
    frames add the robot and the ball at their true poses."""

    def __init__(self, field, ppm=200):
        self.f, self.ppm = field, ppm
        w = int(round((field["x_max"] - field["x_min"]) * ppm)) + 1
        h = int(round(2 * field["y_half"] * ppm)) + 1
        img = np.empty((h, w, 3), np.uint8)
        img[:] = _GRASS
        img[0, :] = img[-1, :] = img[:, 0] = img[:, -1] = _LINE
        gx, _ = self.px(field["goal_x"], 0.0)
        _, gy0 = self.px(0.0, field["target"][1] + field["goal_half_width"])
        _, gy1 = self.px(0.0, field["target"][1] - field["goal_half_width"])
        gx = min(int(gx), w - 1)
        img[max(int(gy0), 0): min(int(gy1) + 1, h), max(gx - 1, 0): gx + 1] = _HEAD
        self.base = img

    def px(self, x, y):
        return (x - self.f["x_min"]) * self.ppm, (self.f["y_half"] - y) * self.ppm

    def frame(self, pose5):
        rx, ry, th, bx, by = pose5
        img = self.base.copy()
        cx, cy = self.px(rx, ry)
        r = self.f["robot_radius"] * self.ppm
        if self.f["robot_square"]:
            _square(img, cx, cy, r, th, _ROBOT)
        else:
            _disc(img, cx, cy, r, _ROBOT)
        _disc(img, cx + 0.7 * r * math.cos(th), cy - 0.7 * r * math.sin(th), max(r * 0.25, 1.5), _HEAD)
        bxp, byp = self.px(bx, by)
        _disc(img, bxp, byp, max(self.f["ball_radius"] * self.ppm, 2.0), _BALL)
        return img
