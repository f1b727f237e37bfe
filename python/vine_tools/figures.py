"""The one plotting module: draws a figure's data file (FIGURE.json, written by the C++ side,
plot/include/vine/plot/figure.hpp) into FIGURE.png and FIGURE.pdf with matplotlib.

    python -m vine_tools.figures FIGURE.json [MORE.json ...]
    python -m vine_tools.figures --check FIGURE.json [...]   # problems(), one a line; exit 1 if any

Schema: {"rows", "cols", "panel_size_in": [w, h], "title", "panels": [{"row", "col", "title",
"x_label", "y_label", "x_range", "y_range" ([min, max] or null), "equal_aspect", "log_x",
"log_y", "image_axes", "x_ticks" ([[position, label], ...]: a categorical axis), "series":
[{"kind": line | points | scatter | coloured_points | bars | span | vline | hline | text |
image, "x", "y", "values", "colours", "label", "colour", "dashed", "width", "size", "marker",
"vmin", "vmax", "text", "file", "colourbar_group"}]}]}. Labelled series go into the panel's
legend; a coloured_points series gets a colour bar named by its label (coloured_points of one
"colourbar_group" share one, beside the group's last panel); spans are shaded (a calibration
period), vlines mark instants (the tip passing the target); null values are gaps. An image
series draws the PNG "file" (a name beside the JSON: a camera frame) over x = [left, right],
y = [top, bottom] (the pixels' outer edges); image_axes panels are drawn as a camera sees, y
(image v) downwards, one unit per pixel on both axes, no grid over the picture.

The drawing keeps a figure readable whatever its data: log axes are labelled in plain numbers
(0.05, 0.1, 0.2 ...), a colour bar shows arrows where values lie beyond its range, counts
("number of ...") get whole-number ticks, the grid stays behind the data, and a title too
wide for its panel (or the figure) is set smaller, then wrapped. problems(spec) lists what
a reader would miss: a figure without a title, an axis without a unit ("[unit]", a count
"number of ...", or categorical ticks), a title that still does not fit, a picture that is not
beside the data, panels sharing a colour bar with different labels or ranges.
"""
import json
import os
import sys
import textwrap

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib import ticker  # noqa: E402

_MIN_TITLE_PT = 8.0


def _values(v):
    return np.array([np.nan if x is None else x for x in v], dtype=float)


def _extend(values, vmin, vmax):
    """The colour bar's arrows: which ends the values pass beyond (they are drawn in the end colours)."""
    finite = values[np.isfinite(values)]
    below, above = finite.size and finite.min() < vmin, finite.size and finite.max() > vmax
    return "both" if below and above else "min" if below else "max" if above else "neither"


def _plain_log_ticks(axis):
    """Log-axis ticks at 1, 2, 5 per decade written as plain numbers (0.05, 0.1, 0.2 ...)."""
    axis.set_major_locator(ticker.LogLocator(base=10.0, subs=(1.0, 2.0, 5.0)))
    axis.set_major_formatter(ticker.FuncFormatter(lambda v, _: f"{v:g}"))
    axis.set_minor_formatter(ticker.NullFormatter())


def _is_count(label):
    return label.lower().startswith("number of")


def _draw_image(ax, s, base_dir):
    picture = plt.imread(os.path.join(base_dir, s["file"]))   # floats in [0, 1]; 2-D if grey
    grey = dict(cmap="gray", vmin=0.0, vmax=1.0) if picture.ndim == 2 else {}
    ax.imshow(picture, extent=(s["x"][0], s["x"][1], s["y"][1], s["y"][0]), zorder=0, **grey)


def _draw_series(ax, s, figure, base_dir):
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
        values = _values(s["values"])
        mappable = ax.scatter(x, y, s=s["size"] ** 2, c=values, cmap="viridis", vmin=s["vmin"],
                              vmax=s["vmax"], edgecolors="none", rasterized=len(x) > 2000)
        if s.get("colourbar_group"):   # drawn once the group's panels are (_draw_shared_colourbars)
            figure.vine_groups.setdefault(s["colourbar_group"], []).append((ax, mappable, values, s.get("label", "")))
        else:
            ax.vine_colourbar = figure.colorbar(mappable, ax=ax, label=s.get("label", ""),
                                                extend=_extend(values, s["vmin"], s["vmax"]))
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
    elif kind == "image":
        _draw_image(ax, s, base_dir)
    else:
        raise ValueError(f"unknown series kind '{kind}'")


def _draw_shared_colourbars(figure):
    """One colour bar per colourbar_group, beside all of its panels (the last one's title may reach over it)."""
    for members in figure.vine_groups.values():
        axes = [ax for ax, _, _, _ in members]
        _, mappable, _, label = members[-1]
        values = np.concatenate([v for _, _, v, _ in members])
        vmin, vmax = mappable.get_clim()
        axes[-1].vine_colourbar = figure.colorbar(mappable, ax=axes, label=label, extend=_extend(values, vmin, vmax))


def _draw_panel(ax, p, figure, base_dir):
    for s in p["series"]:
        _draw_series(ax, s, figure, base_dir)
    if p.get("log_x"):
        ax.set_xscale("log")
        _plain_log_ticks(ax.xaxis)
    if p.get("log_y"):
        ax.set_yscale("log")
        _plain_log_ticks(ax.yaxis)
    if _is_count(p.get("y_label", "")):
        ax.yaxis.set_major_locator(ticker.MaxNLocator(integer=True))
    if p.get("x_ticks"):
        ax.set_xticks([t[0] for t in p["x_ticks"]], [t[1] for t in p["x_ticks"]])
    if p.get("x_range"):
        ax.set_xlim(*p["x_range"])
    if p.get("y_range"):
        ax.set_ylim(*p["y_range"])
    if p.get("image_axes"):
        ax.invert_yaxis()                          # image v grows downwards
        ax.set_aspect("equal", adjustable="box")   # the box over exactly the image
    elif p.get("equal_aspect"):
        ax.set_aspect("equal", adjustable="datalim")
    ax.set_title(p.get("title", ""), fontsize=10, wrap=True)
    ax.set_xlabel(p.get("x_label", ""))
    ax.set_ylabel(p.get("y_label", ""))
    if not p.get("image_axes"):
        ax.set_axisbelow(True)   # the grid behind bars and points
        ax.grid(True, color="0.92", lw=0.6)
    if any(s.get("label") and s["kind"] != "coloured_points" for s in p["series"]):
        ax.legend(fontsize=8, framealpha=0.85)


def _fit(text_artist, width_px, renderer):
    """Sets a title smaller (down to 8 pt), then wraps it, until it is at most width_px wide."""
    text = text_artist.get_text()
    if not text:
        return
    while text_artist.get_window_extent(renderer).width > width_px and text_artist.get_fontsize() > _MIN_TITLE_PT:
        text_artist.set_fontsize(max(_MIN_TITLE_PT, text_artist.get_fontsize() - 1.0))
    characters = len(text)
    while text_artist.get_window_extent(renderer).width > width_px and characters > 10:
        characters = max(10, int(0.9 * characters * width_px / text_artist.get_window_extent(renderer).width))
        text_artist.set_text("\n".join(textwrap.wrap(text, characters)))


def _panel_width_px(ax):
    """The panel's width with its colour bar, if any (a title may reach over the bar)."""
    box = ax.get_window_extent()
    bar = getattr(ax, "vine_colourbar", None)
    return (max(box.x1, bar.ax.get_window_extent().x1) if bar else box.x1) - box.x0


def _fit_titles(figure, axes):
    figure.draw_without_rendering()   # lays out (constrained) so the panels' sizes are known
    renderer = figure.canvas.get_renderer()
    for ax in axes:
        _fit(ax.title, _panel_width_px(ax), renderer)
    if figure._suptitle is not None:
        _fit(figure._suptitle, 0.98 * figure.bbox.width, renderer)


def _overflowing_titles(figure, axes):
    """Titles still wider than their panel or beyond the figure's edges (after _fit_titles)."""
    figure.draw_without_rendering()
    renderer = figure.canvas.get_renderer()
    bad = []
    for ax in axes:
        box = ax.title.get_window_extent(renderer)
        if ax.title.get_text() and (box.width > _panel_width_px(ax) + 1 or box.x0 < -1
                                    or box.x1 > figure.bbox.width + 1):
            bad.append(ax.title.get_text())
    if figure._suptitle is not None:
        box = figure._suptitle.get_window_extent(renderer)
        if box.x0 < -1 or box.x1 > figure.bbox.width + 1:
            bad.append(figure._suptitle.get_text())
    return bad


def _unitless(label, categorical):
    return not categorical and not label.rstrip().endswith("]") and not _is_count(label)


def missing_images(spec, base_dir):
    """The image series whose PNG is not beside the figure's data (the figure cannot be drawn)."""
    return [f"image '{s['file']}' is not in {base_dir}" for p in spec["panels"] for s in p["series"]
            if s["kind"] == "image" and not os.path.isfile(os.path.join(base_dir, s["file"]))]


def problems(spec, overflowing=()):
    """What a reader would miss in a figure's data (and, given, the titles that do not fit)."""
    found = []
    if not spec.get("title") and not all(p.get("title") for p in spec["panels"]):
        found.append("no title (figure or every panel)")
    for p in spec["panels"]:
        where = p.get("title") or f"panel ({p['row']}, {p['col']})"
        if _unitless(p.get("x_label", ""), bool(p.get("x_ticks"))):
            found.append(f"{where}: x axis '{p.get('x_label', '')}' has no unit")
        if _unitless(p.get("y_label", ""), False):
            found.append(f"{where}: y axis '{p.get('y_label', '')}' has no unit")
    groups = {}
    for p in spec["panels"]:
        for s in p["series"]:
            if s["kind"] == "coloured_points" and s.get("colourbar_group"):
                groups.setdefault(s["colourbar_group"], set()).add((s.get("label", ""), s["vmin"], s["vmax"]))
    found += [f"colour bar group '{g}' mixes labels or ranges: {sorted(kinds)}" for g, kinds in groups.items()
              if len(kinds) > 1]
    found += [f"title does not fit: '{t}'" for t in overflowing]
    return found


def _figure_of(spec, base_dir="."):
    rows, cols = spec["rows"], spec["cols"]
    width, height = spec.get("panel_size_in", [6.4, 5.2])
    figure, axes = plt.subplots(rows, cols, figsize=(width * cols, height * rows), squeeze=False,
                                layout="constrained")
    used = set()
    figure.vine_groups = {}   # colourbar_group -> [(axes, mappable, values, label)]
    for p in spec["panels"]:
        _draw_panel(axes[p["row"]][p["col"]], p, figure, base_dir)
        used.add((p["row"], p["col"]))
    _draw_shared_colourbars(figure)
    for r in range(rows):
        for c in range(cols):
            if (r, c) not in used:
                axes[r][c].set_visible(False)
    if spec.get("title"):
        figure.suptitle(spec["title"])
    drawn = [axes[r][c] for r, c in sorted(used)]
    _fit_titles(figure, drawn)
    return figure, drawn


def check(json_path):
    """problems() of a figure's data file, with the titles that do not fit once drawn."""
    with open(json_path) as f:
        spec = json.load(f)
    base_dir = os.path.dirname(os.path.abspath(json_path))
    missing = missing_images(spec, base_dir)
    if missing:
        return problems(spec) + missing
    figure, drawn = _figure_of(spec, base_dir)
    try:
        return problems(spec, _overflowing_titles(figure, drawn))
    finally:
        plt.close(figure)


def draw(json_path):
    """Draws one figure's data file; returns the files written (PNG, PDF)."""
    with open(json_path) as f:
        spec = json.load(f)
    figure, _ = _figure_of(spec, os.path.dirname(os.path.abspath(json_path)))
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
    checking = bool(argv) and argv[0] == "--check"
    paths = argv[1:] if checking else argv
    if not paths:
        print("usage: python -m vine_tools.figures [--check] FIGURE.json [...]", file=sys.stderr)
        return 2
    found = 0
    for path in paths:
        try:
            if not checking:
                draw(path)
                continue
            for problem in check(path):
                print(f"{path}: {problem}")
                found += 1
        except (OSError, ValueError, KeyError, TypeError) as error:
            print(f"vine_tools.figures: {path}: {error}", file=sys.stderr)
            return 2
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
