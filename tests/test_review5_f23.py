"""Review 5's F23, the rest of it: the GA network drawing, the inspect table's columns, the API's own error
wording, shipped configs by name from anywhere, the Ctrl-C line, --cluster checked before Dask. Each test
fails on the code before its fix; none evolves anything."""

from __future__ import annotations

import importlib.util
import pickle
import re
from pathlib import Path

import pytest

import swingbullet as sb
from swingbullet.cli import main
from swingbullet.errors import UserError
from swingbullet.evolution.run_config import config_dir, load_run_config
from swingbullet.inspection.drawing import draw_network
from swingbullet.inspection.genome_view import describe, format_table, graph_of
from swingbullet.inspection.source import Genome

from hardening_helpers import one_line_failure

NAMES = ["abs_theta", "abs_dtheta_step", "abs_theta_prev", "max_abs_theta"]  # the GA's seed inputs


def _mlp_doc(hidden: list[int]) -> dict:
    """A best.json document of a GA MLP (4 seed inputs, ``hidden`` sigmoid layers, 1 tanh output)."""
    sizes = [4, *hidden, 1]
    layers = [{"weights": [[0.1 * (i - j) + 0.05 for j in range(b)] for i in range(a)], "biases": [0.0] * b}
              for a, b in zip(sizes, sizes[1:])]
    return {"model": "pendulum", "algo": "ga", "generation": 0, "genome_key": 0, "seed": 1,
            "inputs": {"names": NAMES}, "outputs": {"names": ["stand_if_positive"]},
            "fitness": {"preset": "eq71", "total": 0.0, "terms": {}, "info": {}},
            "network": {"kind": "mlp", "sizes": sizes, "hidden_activation": "sigmoid", "output_activation": "tanh",
                        "layers": layers}}


def _circles(svg: str) -> dict[int, tuple[float, float, float, float]]:
    """Each node's circle as (xmin, xmax, ymin, ymax) in SVG points, from its path (id node-<key>)."""
    out = {}
    for key, body in re.findall(r'<g id="node-(-?\d+)">(.*?)</g>', svg, flags=re.S):
        d = re.search(r'd="([^"]+)"', body).group(1)
        nums = [float(v) for v in re.findall(r"-?\d+(?:\.\d+)?", d)]
        xs, ys = nums[0::2], nums[1::2]
        out[int(key)] = (min(xs), max(xs), min(ys), max(ys))
    return out


# 1: the GA's 2x25 MLP: no two circles overlap, one activation label per crowded layer
def test_drawing_of_a_wide_mlp_has_no_overlapping_nodes_and_one_label_per_layer(tmp_path):
    g = graph_of(_mlp_doc([25, 25]))
    svg_path = tmp_path / "net.svg"
    info = draw_network(g, svg_path)
    assert (info.nodes, info.edges) == (55, 4 * 25 + 25 * 25 + 25)
    svg = svg_path.read_text()
    circles = _circles(svg)
    assert sorted(circles) == sorted(n.key for n in g.nodes)
    for layer in (range(1, 26), range(26, 51)):  # hidden keys layer by layer from 1 (one output: key 0)
        boxes = sorted((circles[k] for k in layer), key=lambda b: b[2])
        for upper, lower in zip(boxes, boxes[1:]):
            assert upper[3] < lower[2], (upper, lower)  # the next circle starts below this one's bottom
    labels = re.findall(r"<!-- (.*?) -->", svg)  # matplotlib writes each text as a comment before its glyphs
    assert sum("sigmoid" in t for t in labels) == 2, [t for t in labels if "sigmoid" in t]
    assert "25 x sigmoid" in labels


def test_drawing_of_a_small_network_keeps_its_per_node_labels(tmp_path):
    g = graph_of(_mlp_doc([3, 2]))
    svg = (tmp_path / "net.svg")
    draw_network(g, svg)
    text = svg.read_text()
    labels = re.findall(r"<!-- (.*?) -->", text)
    assert labels.count("sigmoid") == 5  # one under each hidden node, as before
    circles = _circles(text)
    radii = {(b[1] - b[0]) / 2 for b in circles.values()}
    assert max(radii) - min(radii) < 0.5  # the default size for every node (points)


# 2: the table's columns as wide as their longest entry; "1 output"
def test_inspect_table_columns_line_up_with_long_names(tmp_path):
    doc = _mlp_doc([2])
    info = describe(Genome(doc, tmp_path / "best.json", "best.json", None))
    text = format_table(info)
    assert ", 1 output; " in text and "1 outputs" not in text
    lines = text.splitlines()
    head = next(i for i, line in enumerate(lines) if line.lstrip().startswith("key  kind"))
    rows = lines[head:head + 1 + len(info["nodes"])]
    col = lines[head].index("activation")
    for row, n in zip(rows[1:], info["nodes"]):
        assert row.index(n["activation"], len(n["name"])) == col, row  # abs_dtheta_step no longer pushes it
    chead = next(i for i, line in enumerate(lines) if line.startswith("from "))
    crows = lines[chead:chead + 1 + len(info["connections"])]
    at = crows[0].index("enabled")
    assert all(r[at:at + 3] == "yes" for r in crows[1:]), crows
    to = crows[0].index("to ")
    assert all(r[to - 2:to] == "  " and r[to] != " " for r in crows[1:]), crows


# 3: the Python API's errors in the API's words; the command line's in its own
def test_api_errors_use_keyword_arguments_and_the_cli_keeps_its_options(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    Path("runs/api").mkdir(parents=True)
    Path("runs/api/run.json").write_text("{}")  # a run's file: a new run there is refused before it starts
    with pytest.raises(UserError) as exc:
        sb.evolve(out="runs/api", workers=1)
    said = str(exc.value)
    assert "out='runs/api' already holds a run (run.json): pass resume=True to continue it" in said
    assert "--" not in said
    again = pickle.loads(pickle.dumps(exc.value))  # a worker's error reaches the parent with both wordings
    assert str(again) == said and again.cli == exc.value.cli
    with pytest.raises(UserError, match=r"resume=True: 'runs/none' holds no run to resume.*drop resume=True"):
        sb.evolve(out="runs/none", resume=True)
    for call in (lambda: sb.load_run("runs/nope"), lambda: sb.replay("runs/nope.json")):
        with pytest.raises(UserError) as exc:
            call()
        assert "--trust-pickle" not in str(exc.value) and "not found" in str(exc.value)
    with pytest.raises(UserError, match=r"trust_pickle=True"):
        sb.replay("runs/nope.json")
    with pytest.raises(UserError, match=r"model='standing' does not match"):
        sb.evolve(out="runs/x", config=config_dir() / "ga_pendulum.ini", model="standing")
    one_line_failure(capsys, ["evolve", "--out", "runs/api"],
                     match="--out runs/api already holds a run (run.json): add --resume to continue it")
    one_line_failure(capsys, ["inspect", "runs/nope"], match="(with --trust-pickle) a checkpoint")


# 4: a shipped config by its bare name (or neat_configs/NAME) from outside a source checkout
def test_bare_shipped_config_name_resolves_outside_a_checkout(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    shipped = config_dir() / "ga_pendulum.ini"
    for given in ("ga_pendulum.ini", "neat_configs/ga_pendulum.ini", Path("neat_configs/ga_pendulum.ini")):
        assert load_run_config(given).path == str(shipped)
    line = one_line_failure(capsys, ["evolve", "--config", "neat_configs/ga_pendulum.ini", "--model", "standing",
                                     "--out", str(tmp_path / "o")], match="--model standing does not match")
    assert str(shipped) in line  # the message names the file that was read
    from swingbullet.runs import new_run_config
    rc, _ = new_run_config("ga_pendulum.ini", population=4)  # the population path reads the file itself
    assert rc.ga.population_size == 4
    local = tmp_path / "ga_pendulum.ini"  # a file that exists always wins
    local.write_text(shipped.read_text().replace("generations = 30", "generations = 7"))
    rc = load_run_config("ga_pendulum.ini")
    assert rc.path == "ga_pendulum.ini" and rc.generations == 7
    with pytest.raises(UserError, match="not found"):
        load_run_config("elsewhere/ga_pendulum.ini")  # only a bare name or neat_configs/NAME is looked up
    with pytest.raises(UserError, match="not found"):
        load_run_config("no_such_config.ini")


# 5: Ctrl-C says how to continue where --resume can
def test_ctrl_c_says_repeat_with_resume(tmp_path, monkeypatch, capsys):
    import swingbullet.sweep.run as sweep_run

    def interrupted(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(sweep_run, "evolve", interrupted)  # inside the first run, after sweep.json is written
    out = tmp_path / "s"
    argv = ["sweep", "--grid", "GA.crossover_method=average", "--set", "GA.population_size=4", "--set",
            "swingbullet.episode=1", "--generations", "1", "--seeds", "1", "--workers", "1", "--out", str(out)]
    assert main(argv) == 130
    err = capsys.readouterr().err
    assert err.strip().splitlines()[-1] == "swingbullet: interrupted (repeat the command with --resume to continue)"
    assert (out / "sweep.json").is_file() and "Traceback" not in err
    import swingbullet.api as api
    monkeypatch.setattr(api, "evolve", interrupted)  # before anything is written: nothing to resume
    assert main(["evolve", "--out", str(tmp_path / "e")]) == 130
    assert capsys.readouterr().err.strip().splitlines()[-1] == "swingbullet: interrupted"


# 6: --cluster's address checked before Dask is looked for
@pytest.mark.parametrize("command", ["sweep", "evolve"])
def test_cluster_address_checked_before_dask(command, tmp_path, monkeypatch, capsys):
    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a, **k: None if name == "distributed" else real(name, *a, **k))
    out = tmp_path / "o"
    extra = ["--grid", "GA.crossover_method=average"] if command == "sweep" else []
    line = one_line_failure(capsys, [command, *extra, "--cluster", "bogus", "--out", str(out)],
                            match="--cluster 'bogus' is not a Dask scheduler address: give tcp://HOST:PORT")
    assert "Dask, which is not installed" not in line
    assert not out.exists()
    one_line_failure(capsys, [command, *extra, "--cluster", "tcp://127.0.0.1:8786", "--out", str(out)],
                     match="swingbullet[dask]")  # a real address: then Dask is needed
    assert not out.exists()


# the sweep.png part of F23 left over: an all-zero sweep got a -0.04..0.04 axis
def test_sweep_plot_of_an_all_zero_sweep_has_a_readable_axis(tmp_path, monkeypatch):
    import argparse
    import warnings
    from matplotlib.figure import Figure
    from swingbullet.commands.sweep import _plan
    from swingbullet.sweep.summary import plot
    figs = []
    monkeypatch.setattr(Figure, "savefig", lambda self, *a, **k: figs.append(self))
    args = argparse.Namespace(seeds=2, seed_start=1, workers=1, config=None, algo="ga", model="pendulum",
                              grid=["GA.crossover_method=average,uniform"], set=[], generations=2, out=tmp_path)
    plan = _plan(args)
    rows = [{"cell": c.name, "seed": s, "generation": g, "best_so_far": 0.0}
            for c, _, _ in plan.cells for s in (1, 2) for g in (0, 1)]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        plot(plan, rows, tmp_path / "sweep.png")
    (ax,) = figs[0].axes
    assert ax.get_ylim() == (-0.05, 1.0) and ax.get_xlim() == (-0.5, 1.5)  # generations 0 and 1
    assert [t.get_text() for t in ax.texts] == ["every run's best fitness so far is 0"]
    figs.clear()
    rows[-1]["best_so_far"] = 12.5  # any fitness: matplotlib's own limits, no note
    plot(plan, rows, tmp_path / "sweep.png")
    (ax,) = figs[0].axes
    assert ax.get_ylim()[1] > 12 and len(ax.texts) == 0


def test_sweep_plot_title_fits_in_the_figure(tmp_path, monkeypatch):
    """The README's full grid (eq. 71 in the y label, 8 cells in the legend beside the axes): the y label was
    taller than the axes and its end covered the title's first letter ("weep: GA pendulum ...")."""
    import argparse
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from swingbullet.commands.sweep import _plan
    from swingbullet.sweep.summary import plot
    figs = []
    monkeypatch.setattr(Figure, "savefig", lambda self, *a, **k: figs.append(self))
    args = argparse.Namespace(seeds=9, seed_start=1, workers=1, config=None, algo="ga", model="pendulum",
                              grid=["GA.random_enabled=true,false", "GA.elitist_enabled=true,false",
                                    "GA.crossover_method=uniform,average"], set=[], generations=30, out=tmp_path)
    plan = _plan(args)
    rows = [{"cell": c.name, "seed": s, "generation": g, "best_so_far": 100.0 * (g + s + k)}
            for k, (c, _, _) in enumerate(plan.cells) for s in (1, 2) for g in range(30)]
    plot(plan, rows, tmp_path / "sweep.png")
    fig = figs[0]
    renderer = FigureCanvasAgg(fig).get_renderer()
    (ax,) = fig.axes
    texts = [t for t in (ax.title, ax._left_title, ax.xaxis.label, ax.yaxis.label, ax.get_legend()) if
             getattr(t, "get_text", lambda: "legend")()]
    boxes = [t.get_window_extent(renderer) for t in texts]
    for box in boxes:  # inside the figure
        assert box.x0 >= 0 and box.x1 <= fig.bbox.width and box.y0 >= 0 and box.y1 <= fig.bbox.height, box
    for i, a in enumerate(boxes):  # and apart
        for b in boxes[i + 1:]:
            assert not a.overlaps(b), (a, b)
