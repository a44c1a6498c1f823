"""A top-down map of a setting: objects (sound-makers ringed), robots at home, acting distances."""

from __future__ import annotations

import math
from pathlib import Path

from playmates_sim.bodies import RobotModel
from playmates_sim.settings import Setting

#: Display colours of the objects (matplotlib names).
SWATCH = {"green": "tab:green", "pink": "hotpink", "blue": "tab:blue", "orange": "tab:orange"}


def plot_setting(setting: Setting, models: dict[str, RobotModel], out: Path) -> Path:
    """Draw the layout of ``setting`` to ``out`` (PNG or SVG by suffix); return the path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle, Polygon

    fig, ax = plt.subplots(figsize=(7, 5))
    env = setting.environment
    first = next(iter(models.values()), None)
    for obj in setting.layout.objects:
        ax.add_patch(Circle((obj.x, obj.y), obj.radius, color=SWATCH.get(obj.colour, "grey"), alpha=0.9))
        if env.is_sound_maker(obj.id):
            ax.add_patch(Circle((obj.x, obj.y), obj.radius + 0.015, fill=False, lw=1.5, color="black", ls="--"))
        ax.annotate(obj.id, (obj.x, obj.y - obj.radius - 0.03), ha="center", va="top", fontsize=7)
    for name, home in setting.layout.homes.items():
        model = models.get(name)
        front = model.base_front if model else 0.09
        c, s = math.cos(home.yaw), math.sin(home.yaw)
        # The base as a square with a notch at its front, facing along its yaw.
        corners = [(front, 0.1), (front, -0.1), (-0.1, -0.1), (-0.1, 0.1)]
        pts = [(home.x + c * x - s * y, home.y + s * x + c * y) for x, y in corners]
        ax.add_patch(Polygon(pts, closed=True, color="dimgray", alpha=0.8))
        ax.annotate(name, (home.x, home.y), color="white", ha="center", va="center", fontsize=8)
    if first is not None and setting.layout.objects:
        obj = setting.layout.objects[0]
        home = setting.layout.homes.get(first.name)
        for value, nominal in zip(first.table.distance.values, first.table.distance.nominals):
            ax.add_patch(Circle((obj.x, obj.y), nominal + first.base_front, fill=False, lw=0.6, color="grey", ls=":"))
            if home is not None:
                yaw = math.atan2(obj.y - home.y, obj.x - home.x)
                r = nominal + first.base_front
                ax.annotate(value, (obj.x - r * math.cos(yaw), obj.y - r * math.sin(yaw)), fontsize=6, color="grey")
    ax.set_aspect("equal")
    ax.autoscale_view()
    xs = [o.x for o in setting.layout.objects] + [h.x for h in setting.layout.homes.values()]
    ys = [o.y for o in setting.layout.objects] + [h.y for h in setting.layout.homes.values()]
    ax.set_xlim(min(xs) - 0.25, max(xs) + 0.25)
    ax.set_ylim(min(ys) - 0.3, max(ys) + 0.3)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(f"{setting.name}: sound-makers ringed; dotted: where the base centre stands to act close, middle, far",
                 fontsize=9)
    ax.grid(alpha=0.3)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out
