"""Draw a network with matplotlib (no graphviz): inputs left, outputs right.

Hidden nodes sit in columns by their depth (longest path from an input,
recurrent back edges ignored). Edge width grows with |weight|, colour says the
sign (blue +, red -), disabled connections are dashed and grey, unused nodes
are drawn faded. Every node is an artist with SVG id ``node-<key>`` and every
edge ``edge-<src>-<dst>``, so a test (or a user's script) can find them.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..errors import UserError
from .genome_view import Graph

FORMATS = ("png", "svg", "pdf")
_MAX_WIDTH = 4.0  # points: edge width at the largest |weight|
_MIN_WIDTH = 0.4  # points
_NODE_SIZE = 0.035  # node circle radius, axes units
_COLOURS = {"input": "#dbe9f6", "hidden": "#eeeeee", "output": "#fde0c5"}


@dataclass(frozen=True)
class DrawingInfo:
    """What was drawn: the file and its node and edge counts."""
    path: Path
    nodes: int
    edges: int


def _depths(g: Graph) -> dict[int, int]:
    depth = {n.key: 0 for n in g.nodes}
    inputs = {n.key for n in g.nodes if n.kind == "input"}
    for _ in range(len(g.nodes)):  # longest path by relaxation; bounded so cycles cannot loop
        changed = False
        for c in g.connections:
            if c.dst in inputs or c.src == c.dst or c.dst not in depth or c.src not in depth:
                continue
            if depth[c.src] + 1 > depth[c.dst] and depth[c.src] + 1 < len(g.nodes):
                depth[c.dst] = depth[c.src] + 1
                changed = True
        if not changed:
            break
    hidden = [depth[n.key] for n in g.nodes if n.kind == "hidden"]
    last = max(hidden, default=0) + 1
    for n in g.nodes:
        if n.kind == "output":
            depth[n.key] = last
        elif n.kind == "hidden":
            depth[n.key] = min(max(depth[n.key], 1), last - 1)
    return depth


def layout(g: Graph) -> dict[int, tuple[float, float]]:
    """Node positions in [0, 1]^2: x by column, y spread evenly within a column."""
    depth = _depths(g)
    last = max(depth.values(), default=1) or 1
    cols: dict[int, list[int]] = {}
    for n in g.nodes:
        cols.setdefault(depth[n.key], []).append(n.key)
    pos = {}
    for d, keys in cols.items():
        for i, k in enumerate(keys):
            pos[k] = (0.08 + 0.84 * d / last, 0.9 - 0.8 * (i + 0.5) / len(keys) if len(keys) > 1 else 0.5)
    return pos


def draw_network(g: Graph, path: str | Path, title: str = "") -> DrawingInfo:
    """Write the drawing of ``g`` to ``path`` (.png, .svg or .pdf)."""
    path = Path(path)
    fmt = path.suffix.lower().lstrip(".")
    if fmt not in FORMATS:
        raise UserError(f"cannot draw to {path}: the file name must end in {', '.join('.' + f for f in FORMATS)}")
    if path.parent and not path.parent.is_dir():
        raise UserError(f"cannot draw to {path}: directory {path.parent} does not exist")
    from ..mpl import pyplot
    plt = pyplot()
    from matplotlib.patches import Circle, FancyArrowPatch

    pos = layout(g)
    wmax = max((abs(c.weight) for c in g.connections), default=1.0) or 1.0
    fig, ax = plt.subplots(figsize=(8, 5))
    edges = 0
    for c in g.connections:
        if c.src not in pos or c.dst not in pos:
            continue
        width = _MIN_WIDTH + (_MAX_WIDTH - _MIN_WIDTH) * abs(c.weight) / wmax
        colour = "#999999" if not c.enabled else ("#1f5fbf" if c.weight >= 0 else "#c0392b")
        alpha = 0.9 if c.enabled and c.used else 0.35
        (x0, y0), (x1, y1) = pos[c.src], pos[c.dst]
        if c.src == c.dst:  # self loop of a recurrent node
            arrow = FancyArrowPatch((x0 - 0.01, y0 + _NODE_SIZE), (x0 + 0.01, y0 + _NODE_SIZE),
                                    connectionstyle="arc3,rad=-2.5", arrowstyle="-|>", mutation_scale=8)
        else:
            rad = 0.3 if x1 <= x0 else 0.0  # back edges of recurrent networks curve
            arrow = FancyArrowPatch((x0, y0), (x1, y1), connectionstyle=f"arc3,rad={rad}", arrowstyle="-|>",
                                    mutation_scale=8, shrinkA=12, shrinkB=12)
        arrow.set(linewidth=width, color=colour, alpha=alpha, linestyle="--" if not c.enabled else "-",
                  gid=f"edge-{c.src}-{c.dst}")
        ax.add_patch(arrow)
        edges += 1
    for n in g.nodes:
        x, y = pos[n.key]
        circ = Circle((x, y), _NODE_SIZE, facecolor=_COLOURS[n.kind], edgecolor="black",
                      alpha=1.0 if n.used else 0.4, linewidth=1.0, gid=f"node-{n.key}", zorder=3)
        ax.add_patch(circ)
        label = n.name if n.kind != "hidden" else f"{n.key}"
        sub = "" if n.kind == "input" else f"\n{n.activation}"
        ha, dx = {"input": ("right", -0.05), "output": ("left", 0.05)}.get(n.kind, ("center", 0.0))
        if n.kind == "hidden":
            ax.text(x, y, label, ha="center", va="center", fontsize=7, zorder=4)
            ax.text(x, y - 0.055, n.activation, ha="center", va="top", fontsize=6, color="#555555")
        else:
            ax.text(x + dx, y, label + sub, ha=ha, va="center", fontsize=8)
    ax.set_xlim(-0.12, 1.12)
    ax.set_ylim(0.0, 1.0)
    ax.set_aspect("equal")
    ax.axis("off")
    ax.set_title(title or f"{g.meta.get('algo', '')} {g.meta.get('model', '')} network ({g.kind})"
                 + (", pruned" if g.meta.get("pruned") else ""), fontsize=10)
    ax.text(0.5, 0.02, "edge width ~ |weight|; blue +, red -, dashed: disabled; faded: reaches no output",
            ha="center", fontsize=7, color="#555555", transform=ax.transAxes)
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)
    return DrawingInfo(path, len(g.nodes), edges)
