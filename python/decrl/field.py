"""The ball-pushing field drawn on a matplotlib axis, in the field frame (metres, x towards the
goal, origin at the centre), for the trajectory and hardware-in-the-loop figures."""
from __future__ import annotations

from decrl import constants


def draw_field(ax, length=None, width=None, goal_half_width=None):
    """Draws the field (length x width, a light green fill and its border) and the goal at
    +x (gold) on ax, sets equal aspect and limits just outside the field. Sizes default to the
    simulator's (sim/field.h)."""
    from matplotlib.patches import Rectangle
    length = constants.FIELD_LENGTH if length is None else length
    width = constants.FIELD_WIDTH if width is None else width
    ghw = constants.FIELD_GOAL_HALF_WIDTH if goal_half_width is None else goal_half_width
    ax.add_patch(Rectangle((-length / 2, -width / 2), length, width, fill=True,
                           color="#2e7d32", alpha=0.15))
    ax.plot([-length / 2, length / 2, length / 2, -length / 2, -length / 2],
            [-width / 2, -width / 2, width / 2, width / 2, -width / 2], "k-", lw=1)
    ax.plot([length / 2, length / 2], [-ghw, ghw], color="gold", lw=5, solid_capstyle="butt",
            label="goal")
    ax.set_aspect("equal")
    ax.set_xlim(-length / 2 - 0.05, length / 2 + 0.08)
    ax.set_ylim(-width / 2 - 0.05, width / 2 + 0.05)
