"""Draw a network with matplotlib (no graphviz): inputs left, outputs right.

Hidden nodes sit in columns by their depth (longest path from an input,
recurrent back edges ignored). Edge width grows with |weight|, colour says the
sign (blue +, red -), disabled connections are dashed and grey, unused nodes
are drawn faded. A column of more than 12 nodes (the GA's 25-node layers) gets
smaller circles that do not touch (the drawing grows taller past 20 nodes) and
one activation label under it. Every node is an artist with SVG id
``node-<key>`` and every edge ``edge-<src>-<dst>``, so a test (or a user's
script) can find them.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..errors import UserError
from .genome_view import Graph

FORMATS = ("png", "svg", "pdf")
_MAX_WIDTH = 4.0  # points: edge width at the largest |weight|
_MIN_WIDTH = 0.4  # points
_DENSE = 150  # connections above which the widest edge gets thinner (so 750 edges leave the nodes visible)
_NODE_SIZE = 0.035  # node circle radius, axes units (the largest: crowded columns get smaller nodes)
_GAP = 0.16  # share of a column's node spacing left free between two circles
_CROWDED = 12  # nodes in a column above which it gets one activation label instead of one per node
_ROWS_PER_HEIGHT = 20  # nodes per unit of drawing height before the drawing grows taller
_FIG_W, _FIG_H = 8.0, 5.0  # in: the figure of a drawing one unit high
_PT_PER_UNIT = 0.77 * _FIG_H * 72  # points per axes unit (matplotlib's default axes height, height-limited)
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


def _columns(g: Graph) -> dict[int, list[int]]:
    """Node keys by column (depth), in the graph's order."""
    depth = _depths(g)
    cols: dict[int, list[int]] = {}
    for n in g.nodes:
        cols.setdefault(depth[n.key], []).append(n.key)
    return cols


def height(g: Graph) -> float:
    """The drawing's height in axes units: 1, or taller for a column of more than 20 nodes."""
    return max([1.0] + [len(keys) / _ROWS_PER_HEIGHT for keys in _columns(g).values()])


def node_radii(g: Graph) -> dict[int, float]:
    """Each node's circle radius, axes units: the default, or in a crowded column small enough that no
    two of its circles touch."""
    h = height(g)
    return {k: min(_NODE_SIZE, (1 - _GAP) / 2 * 0.8 * h / len(keys))
            for keys in _columns(g).values() for k in keys}


def layout(g: Graph) -> dict[int, tuple[float, float]]:
    """Node positions in [0, 1] x [0, height(g)]: x by column, y spread evenly within a column."""
    cols = _columns(g)
    last = max(cols, default=1) or 1
    h = height(g)
    pos = {}
    for d, keys in cols.items():
        for i, k in enumerate(keys):
            pos[k] = (0.08 + 0.84 * d / last, h * (0.9 - 0.8 * (i + 0.5) / len(keys)) if len(keys) > 1 else h / 2)
    return pos


def _column_label(nodes: list) -> str:
    """One crowded column's activations: ``25 x sigmoid``, or one ``name xN`` line per activation."""
    tally: dict[str, int] = {}
    for n in nodes:
        tally[n.activation] = tally.get(n.activation, 0) + 1
    if len(tally) == 1:
        return f"{len(nodes)} x {nodes[0].activation}"
    return "\n".join(f"{k} x{v}" for k, v in sorted(tally.items()))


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
    h = height(g)
    radii = node_radii(g)
    cols = _columns(g)
    by_key = {n.key: n for n in g.nodes}
    crowded = {k for keys in cols.values() if len(keys) > _CROWDED for k in keys}
    wmax = max((abs(c.weight) for c in g.connections), default=1.0) or 1.0
    widest = max(1.5, _MAX_WIDTH * min(1.0, (_DENSE / max(1, len(g.connections))) ** 0.5))  # dense: thinner
    fig, ax = plt.subplots(figsize=(_FIG_W, _FIG_H * h))
    edges = 0
    for c in g.connections:
        if c.src not in pos or c.dst not in pos:
            continue
        width = _MIN_WIDTH + (widest - _MIN_WIDTH) * abs(c.weight) / wmax
        colour = "#999999" if not c.enabled else ("#1f5fbf" if c.weight >= 0 else "#c0392b")
        alpha = 0.9 if c.enabled and c.used else 0.35
        (x0, y0), (x1, y1) = pos[c.src], pos[c.dst]
        head = max(4.0, 8.0 * radii[c.dst] / _NODE_SIZE)  # points: smaller heads onto smaller nodes
        if c.src == c.dst:  # self loop of a recurrent node
            arrow = FancyArrowPatch((x0 - 0.01, y0 + radii[c.src]), (x0 + 0.01, y0 + radii[c.src]),
                                    connectionstyle="arc3,rad=-2.5", arrowstyle="-|>", mutation_scale=head)
        else:
            rad = 0.3 if x1 <= x0 else 0.0  # back edges of recurrent networks curve
            arrow = FancyArrowPatch((x0, y0), (x1, y1), connectionstyle=f"arc3,rad={rad}", arrowstyle="-|>",
                                    mutation_scale=head, shrinkA=1.15 * radii[c.src] * _PT_PER_UNIT,
                                    shrinkB=1.15 * radii[c.dst] * _PT_PER_UNIT)  # points: end at the circles
        arrow.set(linewidth=width, color=colour, alpha=alpha, linestyle="--" if not c.enabled else "-",
                  gid=f"edge-{c.src}-{c.dst}")
        ax.add_patch(arrow)
        edges += 1
    for n in g.nodes:
        x, y = pos[n.key]
        r = radii[n.key]
        circ = Circle((x, y), r, facecolor=_COLOURS[n.kind], edgecolor="black",
                      alpha=1.0 if n.used else 0.4, linewidth=1.0 if r > _NODE_SIZE / 2 else 0.6,
                      gid=f"node-{n.key}", zorder=3)
        ax.add_patch(circ)
        label = n.name if n.kind != "hidden" else f"{n.key}"
        sub = "" if n.kind == "input" or n.key in crowded else f"\n{n.activation}"
        ha, dx = {"input": ("right", -r - 0.015), "output": ("left", r + 0.015)}.get(n.kind, ("center", 0.0))
        if n.kind == "hidden":  # the key inside the circle, as large as fits (7 pt at most)
            size = max(3.5, min(7.0, 2 * r * _PT_PER_UNIT / (0.65 * max(2, len(label)))))
            ax.text(x, y, label, ha="center", va="center", fontsize=size, zorder=4)
            if n.key not in crowded:
                ax.text(x, y - r - 0.02, n.activation, ha="center", va="top", fontsize=6, color="#555555")
        else:
            ax.text(x + dx, y, label + sub, ha=ha, va="center", fontsize=8)
    for keys in cols.values():  # a crowded column: its activations once, under it
        if len(keys) > _CROWDED:
            x, y = pos[keys[-1]]
            ax.text(x, y - radii[keys[-1]] - 0.015, _column_label([by_key[k] for k in keys]), ha="center", va="top",
                    fontsize=7, color="#555555")
    ax.set_xlim(-0.12, 1.12)
    ax.set_ylim(0.0, h)
    ax.set_aspect("equal")
    ax.axis("off")
    ax.set_title(title or f"{g.meta.get('algo', '')} {g.meta.get('model', '')} network ({g.kind})"
                 + (", pruned" if g.meta.get("pruned") else ""), fontsize=10)
    ax.text(0.5, 0.02, "edge width ~ |weight|; blue +, red -, dashed: disabled; faded: reaches no output",
            ha="center", fontsize=7, color="#555555", transform=ax.transAxes)
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)
    return DrawingInfo(path, len(g.nodes), edges)
