"""The one plotting module: draws a figure's data file (FIGURE.json, written by the C++ side,
plot/include/vine/plot/figure.hpp) into FIGURE.png and FIGURE.pdf with matplotlib.

    python -m vine_tools.figures FIGURE.json [MORE.json ...]

Schema: {"rows", "cols", "panel_size_in": [w, h], "title", "panels": [{"row", "col", "title",
"x_label", "y_label", "x_range", "y_range" ([min, max] or null), "equal_aspect", "log_x",
"log_y", "series": [{"kind": line | points | scatter | coloured_points | bars | span | vline |
hline | text, "x", "y", "values", "colours", "label", "colour", "dashed", "width", "size",
"marker", "vmin", "vmax", "text"}]}]}. Labelled series go into the panel's legend; a
coloured_points series gets a colour bar named by its label; spans are shaded (a calibration
period), vlines mark instants (the tip passing the target); null values are gaps.
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def _values(v):
    return np.array([np.nan if x is None else x for x in v], dtype=float)


def _draw_series(ax, s, figure):
    kind, label = s["kind"], s.get("label") or None
    x, y = _values(s.get("x", [])), _values(s.get("y", []))
    if kind == "line":
        ax.plot(x, y, color=s["colour"], lw=s["width"], ls="--" if s["dashed"] else "-", label=label)
    elif kind == "points":
        ax.scatter(x, y, s=s["size"] ** 2, c=s["colour"], marker=s["marker"], label=label, zorder=3,
                   edgecolors="none" if s["marker"] not in ("x", "+") else None)
    elif kind == "scatter":   # the older per-point calls: colours per point
        ax.scatter(x, y, s=max(s["size"], 1.0) ** 2 / 2.0, c=s.get("colours"), marker="o", edgecolors="none",
                   rasterized=len(x) > 2000)
    elif kind == "coloured_points":
        mappable = ax.scatter(x, y, s=s["size"] ** 2, c=_values(s["values"]), cmap="viridis", vmin=s["vmin"],
                              vmax=s["vmax"], edgecolors="none", rasterized=len(x) > 2000)
        figure.colorbar(mappable, ax=ax, label=s.get("label", ""))
    elif kind == "bars":
        ax.bar(x, y, width=s["width"], align="edge", color=s["colour"], label=label)
    elif kind == "span":
        ax.axvspan(x[0], x[1], color="0.88", zorder=0, label=label)
    elif kind == "vline":
        ax.axvline(x[0], color=s["colour"], lw=1.2, ls=":", label=label)
    elif kind == "hline":
        ax.axhline(y[0], color=s["colour"], lw=1.0, ls="--", label=label)
    elif kind == "text":
        ax.annotate(s["text"], (x[0], y[0]), color=s["colour"], fontsize=8)
    else:
        raise ValueError(f"unknown series kind '{kind}'")


def _draw_panel(ax, p, figure):
    for s in p["series"]:
        _draw_series(ax, s, figure)
    if p.get("log_x"):
        ax.set_xscale("log")
    if p.get("log_y"):
        ax.set_yscale("log")
    if p.get("x_range"):
        ax.set_xlim(*p["x_range"])
    if p.get("y_range"):
        ax.set_ylim(*p["y_range"])
    if p.get("equal_aspect"):
        ax.set_aspect("equal", adjustable="datalim")
    ax.set_title(p.get("title", ""), fontsize=10, wrap=True)
    ax.set_xlabel(p.get("x_label", ""))
    ax.set_ylabel(p.get("y_label", ""))
    ax.grid(True, color="0.92", lw=0.6)
    if any(s.get("label") and s["kind"] != "coloured_points" for s in p["series"]):
        ax.legend(fontsize=8, framealpha=0.85)


def draw(json_path):
    """Draws one figure's data file; returns the files written (PNG, PDF)."""
    with open(json_path) as f:
        spec = json.load(f)
    rows, cols = spec["rows"], spec["cols"]
    width, height = spec.get("panel_size_in", [6.4, 5.2])
    figure, axes = plt.subplots(rows, cols, figsize=(width * cols, height * rows), squeeze=False,
                                layout="constrained")
    used = set()
    for p in spec["panels"]:
        _draw_panel(axes[p["row"]][p["col"]], p, figure)
        used.add((p["row"], p["col"]))
    for r in range(rows):
        for c in range(cols):
            if (r, c) not in used:
                axes[r][c].set_visible(False)
    if spec.get("title"):
        figure.suptitle(spec["title"])
    stem = os.path.splitext(json_path)[0]
    written = []
    for ext in ("png", "pdf"):
        out = f"{stem}.{ext}"
        tmp = f"{stem}.tmp.{ext}"
        figure.savefig(tmp, dpi=110)
        os.replace(tmp, out)
        written.append(out)
    plt.close(figure)
    return written


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if not argv:
        print("usage: python -m vine_tools.figures FIGURE.json [...]", file=sys.stderr)
        return 2
    for path in argv:
        try:
            draw(path)
        except (OSError, ValueError, KeyError, TypeError) as error:
            print(f"vine_tools.figures: {path}: {error}", file=sys.stderr)
            return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
