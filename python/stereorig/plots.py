"""PNG pictures of a camera calibration: per-view errors, residual vectors, corner coverage, projection uncertainty.

Needs matplotlib (``pip install stereorig[plots]``), imported only when a plot is drawn. Figures are drawn on
matplotlib's Agg canvas directly, never through pyplot: no window, no global backend switch, safe in threads and
in a user's interactive session.
"""

from __future__ import annotations

import math
import os
from typing import TYPE_CHECKING, Any, List, Protocol, Sequence, Tuple

import numpy as np
import numpy.typing as npt

from stereorig._core import InvalidArgumentError
from stereorig.files import save_figure

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["CalibrationResultLike", "save_calibration_plots"]

FloatArray = npt.NDArray[np.float64]

_INLIER = "#1f77b4"
_WORST = "#d62728"
_REJECTED = "#d62728"


class CalibrationResultLike(Protocol):
    """What the plots read of a ``stereorig.CameraCalibration`` (any object with these attributes will do)."""

    @property
    def rms(self) -> float: ...
    @property
    def per_view_rms(self) -> npt.ArrayLike: ...
    @property
    def image_size(self) -> Tuple[int, int]: ...
    @property
    def image_points(self) -> Sequence[npt.ArrayLike]: ...
    @property
    def residuals(self) -> Sequence[npt.ArrayLike]: ...
    @property
    def inliers(self) -> Sequence[npt.ArrayLike]: ...
    @property
    def rejected(self) -> Sequence[Tuple[int, int, float]]: ...
    @property
    def view_names(self) -> Sequence[str]: ...
    def projection_uncertainty(self, pixels: Any) -> Any: ...


def _matplotlib() -> Tuple[Any, Any, Any]:
    """(Figure, FigureCanvasAgg, matplotlib.colors), or an ImportError saying how to install matplotlib."""
    try:
        from matplotlib import colors
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError as e:
        raise ImportError(
            "stereorig's calibration plots need matplotlib, which is not installed: pip install stereorig[plots]"
        ) from e
    return Figure, FigureCanvasAgg, colors


class _Data:
    """The result's arrays, checked for consistent shapes once."""

    def __init__(self, result: CalibrationResultLike) -> None:
        size = tuple(result.image_size)
        if len(size) != 2 or not all(int(v) == v and v > 0 for v in size):
            raise InvalidArgumentError(f"result.image_size: expected (width, height) in pixels, got {size!r}")
        self.width, self.height = int(size[0]), int(size[1])
        self.points = [np.asarray(p, dtype=np.float64).reshape(-1, 2) for p in result.image_points]
        self.residuals = [np.asarray(r, dtype=np.float64).reshape(-1, 2) for r in result.residuals]
        self.inliers = [np.asarray(m, dtype=bool).reshape(-1) for m in result.inliers]
        self.per_view_rms = np.asarray(result.per_view_rms, dtype=np.float64).reshape(-1)
        self.names = [str(n) for n in result.view_names]
        self.rms = float(result.rms)
        self.rejected = [(int(v), int(c), float(e)) for v, c, e in result.rejected]
        views = len(self.points)
        if views == 0:
            raise InvalidArgumentError("result.image_points: expected at least one view, got none")
        for name, seq in (("residuals", self.residuals), ("inliers", self.inliers), ("view_names", self.names)):
            if len(seq) != views:
                raise InvalidArgumentError(f"result.{name}: expected {views} views (as image_points), got {len(seq)}")
        if len(self.per_view_rms) != views:
            raise InvalidArgumentError(
                f"result.per_view_rms: expected {views} values (one per view), got {len(self.per_view_rms)}"
            )
        for i in range(views):
            n = len(self.points[i])
            if len(self.residuals[i]) != n or len(self.inliers[i]) != n:
                raise InvalidArgumentError(
                    f"result.residuals[{i}] / result.inliers[{i}]: expected {n} corners (as image_points[{i}]), "
                    f"got {len(self.residuals[i])} / {len(self.inliers[i])}"
                )
        self.views = views

    def all_points(self, inliers: bool) -> Tuple[FloatArray, FloatArray]:
        """(points, residuals) of all views, inliers or rejected corners only."""
        keep = [m if inliers else ~m for m in self.inliers]
        pts = np.concatenate([p[k] for p, k in zip(self.points, keep)]).reshape(-1, 2)
        res = np.concatenate([r[k] for r, k in zip(self.residuals, keep)]).reshape(-1, 2)
        return pts, res


def _nice_levels(lo: float, hi: float) -> List[float]:
    """1-2-5 values in [lo, hi] (at least two when the range allows)."""
    if not (math.isfinite(lo) and math.isfinite(hi)) or hi <= lo or hi <= 0:
        return []
    lo = max(lo, hi * 1e-4)
    levels = [
        m * 10.0**e
        for e in range(int(math.floor(math.log10(lo))) - 1, int(math.ceil(math.log10(hi))) + 1)
        for m in (1.0, 2.0, 5.0)
    ]
    inside = [v for v in levels if lo < v < hi]
    if len(inside) < 2:  # a narrow range: evenly spaced instead
        inside = [float(v) for v in np.linspace(lo, hi, 6)[1:-1]]
    return inside


def _nice_length(value: float) -> float:
    """A 1-2-5 number near value, for a legend arrow."""
    if not value > 0 or not math.isfinite(value):
        return 1.0
    e = math.floor(math.log10(value))
    m = value / 10.0**e
    return (1.0 if m < 1.5 else 2.0 if m < 3.5 else 5.0 if m < 7.5 else 10.0) * 10.0**e


def _image_axes(ax: "Axes", data: _Data) -> None:
    ax.set_xlim(-0.5, data.width - 0.5)
    ax.set_ylim(data.height - 0.5, -0.5)  # image rows grow downwards
    ax.set_aspect("equal")
    ax.set_xlabel("x [px]")
    ax.set_ylabel("y [px]")


def _convex_hull(points: FloatArray) -> FloatArray:
    """Corners of the convex hull of points (N, 2), counter-clockwise (Andrew's monotone chain)."""
    pts = sorted({(float(x), float(y)) for x, y in points})
    if len(pts) < 3:
        return np.asarray(pts, dtype=np.float64).reshape(-1, 2)

    def half(seq: List[Tuple[float, float]]) -> List[Tuple[float, float]]:
        out: List[Tuple[float, float]] = []
        for p in seq:
            while len(out) >= 2:
                (ax, ay), (bx, by) = out[-2], out[-1]
                if (bx - ax) * (p[1] - ay) - (by - ay) * (p[0] - ax) > 0:
                    break
                out.pop()
            out.append(p)
        return out

    lower, upper = half(pts), half(pts[::-1])
    return np.asarray(lower[:-1] + upper[:-1], dtype=np.float64)


def _save(fig: "Figure", canvas_type: Any, path: str) -> str:
    canvas_type(fig)
    save_figure(fig, path, dpi=100)
    return path


def _per_view_error(data: _Data, Figure: Any, Canvas: Any, path: str) -> str:
    rms = data.per_view_rms
    v = data.views
    fig = Figure(figsize=(min(16.0, max(8.0, 0.3 * v + 2.0)), 5.0), layout="constrained")
    ax = fig.add_subplot()
    finite = rms[np.isfinite(rms)]
    median = float(np.median(finite)) if finite.size else 0.0
    worst = np.isfinite(rms) & (rms > 1.5 * median)
    if finite.size:
        worst[int(np.nanargmax(np.where(np.isfinite(rms), rms, -np.inf)))] = True
    rejected_per_view = np.bincount([r[0] for r in data.rejected if 0 <= r[0] < v], minlength=v)
    x = np.arange(v)
    ax.bar(x[~worst], rms[~worst], color=_INLIER, label="view RMS")
    ax.bar(x[worst], rms[worst], color=_WORST, label="worst views (> 1.5 x median, and the largest)")
    ax.axhline(data.rms, color="k", linestyle="--", linewidth=1.0, label=f"overall RMS {data.rms:.3f} px")
    top = float(np.nanmax(rms)) if finite.size else 1.0
    for i in np.nonzero(rejected_per_view)[0]:
        ax.annotate(
            f"-{rejected_per_view[i]}",
            (float(x[i]), float(rms[i])),
            xytext=(0, 2),
            textcoords="offset points",
            ha="center",
            va="bottom",
            fontsize=8,
            color=_REJECTED,
        )
    ax.set_ylim(0.0, 1.3 * max(top, data.rms) if max(top, data.rms) > 0 else 1.0)  # room for the legend
    ax.set_xlim(-0.6, v - 0.4)
    if v <= 40:
        labels = [os.path.basename(n) or n for n in data.names]
        ax.set_xticks(x, labels, rotation=60, ha="right", fontsize=8)
    ax.set_xlabel("view")
    ax.set_ylabel("RMS reprojection error [px]")
    total_rejected = len(data.rejected)
    ax.set_title(
        f"Reprojection error per view\n{v} views, {total_rejected} corner{'s' if total_rejected != 1 else ''} "
        f"rejected" + (" (red numbers: rejected per view)" if total_rejected else ""),
        fontsize=11,
    )
    ax.legend(loc="upper left", fontsize=8, ncol=3)  # ncol: also matplotlib < 3.6
    return _save(fig, Canvas, path)


def _residuals(data: _Data, Figure: Any, Canvas: Any, path: str) -> str:
    fig = Figure(figsize=(8.0, 0.8 + 7.2 * data.height / data.width), layout="constrained")
    ax = fig.add_subplot()
    _image_axes(ax, data)
    pts, res = data.all_points(inliers=True)
    bad_pts, bad_res = data.all_points(inliers=False)
    norms = np.linalg.norm(res, axis=1)
    norms = norms[np.isfinite(norms)]
    typical = float(np.percentile(norms, 98)) if norms.size else 1.0
    typical = typical if typical > 0 else 1.0
    # The 98th-percentile residual is drawn 4 % of the image diagonal long.
    scale = 0.04 * math.hypot(data.width, data.height) / typical
    quiver_opts = dict(angles="xy", scale_units="xy", scale=1.0 / scale, width=0.0025)
    q = ax.quiver(pts[:, 0], pts[:, 1], res[:, 0], res[:, 1], color=_INLIER, **quiver_opts)
    if len(bad_pts):
        ax.quiver(bad_pts[:, 0], bad_pts[:, 1], bad_res[:, 0], bad_res[:, 1], color=_REJECTED, **quiver_opts)
        ax.plot(bad_pts[:, 0], bad_pts[:, 1], "x", color=_REJECTED, markersize=4, label=f"rejected ({len(bad_pts)})")
        ax.legend(loc="lower right", fontsize=8)
    key = _nice_length(typical)
    ax.quiverkey(q, 0.88, 1.03, key, f"{key:g} px", labelpos="E", coordinates="axes")
    ax.set_title(
        f"Residuals (projected - observed), arrows magnified x{scale:.0f}\n{len(pts)} corners, RMS {data.rms:.3f} px",
        fontsize=11,
    )
    return _save(fig, Canvas, path)


def _coverage(data: _Data, Figure: Any, Canvas: Any, path: str) -> str:
    fig = Figure(figsize=(8.0, 0.8 + 7.2 * data.height / data.width), layout="constrained")
    ax = fig.add_subplot()
    _image_axes(ax, data)
    pts, _ = data.all_points(inliers=True)
    nx = 32
    ny = max(1, int(round(nx * data.height / data.width)))
    edges_x = np.linspace(-0.5, data.width - 0.5, nx + 1)
    edges_y = np.linspace(-0.5, data.height - 0.5, ny + 1)
    counts, _, _ = np.histogram2d(pts[:, 1], pts[:, 0], bins=(edges_y, edges_x))
    im = ax.imshow(
        counts,
        extent=(-0.5, data.width - 0.5, data.height - 0.5, -0.5),
        cmap="viridis",
        interpolation="nearest",
        origin="upper",
        vmin=0,
    )
    for p, m in zip(data.points, data.inliers):  # each view's board outline
        hull = _convex_hull(p[m & np.all(np.isfinite(p), axis=1)])
        if len(hull) >= 3:
            closed = np.vstack([hull, hull[:1]])
            ax.plot(closed[:, 0], closed[:, 1], color="white", linewidth=0.6, alpha=0.6)
    cbar = fig.colorbar(im, ax=ax, shrink=0.8)
    cbar.set_label(f"corners per cell ({data.width / nx:.0f} x {data.height / ny:.0f} px)")
    empty = 100.0 * float(np.mean(counts == 0))
    ax.set_title(
        f"Corner coverage\n{len(pts)} corners in {data.views} views, {empty:.0f} % of cells empty", fontsize=11
    )
    return _save(fig, Canvas, path)


def _uncertainty(result: CalibrationResultLike, data: _Data, Figure: Any, Canvas: Any, colors: Any, path: str) -> str:
    nx = 64
    ny = max(2, int(round(nx * data.height / data.width)))
    xs = np.linspace(0.0, data.width - 1.0, nx)
    ys = np.linspace(0.0, data.height - 1.0, ny)
    gx, gy = np.meshgrid(xs, ys)
    grid = np.stack([gx.ravel(), gy.ravel()], axis=1)
    values = np.asarray(result.projection_uncertainty(grid), dtype=np.float64)
    if values.size != len(grid):
        raise InvalidArgumentError(
            f"result.projection_uncertainty: expected {len(grid)} values for {len(grid)} pixels, got {values.size}"
        )
    sigma = values.reshape(ny, nx)
    ok = np.isfinite(sigma) & (sigma >= 0)
    masked = np.ma.masked_array(sigma, mask=~ok)
    fig = Figure(figsize=(8.0, 0.8 + 7.2 * data.height / data.width), layout="constrained")
    ax = fig.add_subplot()
    _image_axes(ax, data)
    lo = float(sigma[ok].min()) if ok.any() else 0.0
    hi = float(sigma[ok].max()) if ok.any() else 1.0
    # A log scale when the range is wide (the edges of the image are typically 10-50x worse than the centre).
    norm = colors.LogNorm(vmin=lo, vmax=hi) if lo > 0 and hi / lo > 4 else colors.Normalize(vmin=lo, vmax=hi)
    im = ax.imshow(
        masked,
        extent=(-0.5, data.width - 0.5, data.height - 0.5, -0.5),
        cmap="magma",
        norm=norm,
        interpolation="bilinear",
        origin="upper",
    )
    levels = _nice_levels(lo, hi)
    if levels:
        cs = ax.contour(gx, gy, masked, levels=levels, colors="white", linewidths=0.8)
        ax.clabel(cs, fmt=lambda v: f"{v:g} px", fontsize=8)
    pts, _ = data.all_points(inliers=True)
    ax.plot(pts[:, 0], pts[:, 1], ".", color="cyan", markersize=0.8, alpha=0.5)
    cbar = fig.colorbar(im, ax=ax, shrink=0.8, format="%g")
    cbar.ax.yaxis.set_minor_formatter(cbar.ax.yaxis.get_major_formatter())  # plain numbers on a log scale too
    cbar.set_label("1-sigma projection uncertainty [px]")
    centre = np.asarray(
        result.projection_uncertainty(np.array([[(data.width - 1) / 2.0, (data.height - 1) / 2.0]])), dtype=np.float64
    ).reshape(-1)
    centre_text = f"{float(centre[0]):.3g} px at the centre, " if centre.size == 1 else ""
    ax.set_title(
        f"Projection uncertainty (1 sigma)\n{centre_text}{hi:.3g} px at worst on this grid"
        + ("" if ok.all() else f" ({int((~ok).sum())} grid points undefined)"),
        fontsize=11,
    )
    return _save(fig, Canvas, path)


def save_calibration_plots(result: CalibrationResultLike, out_dir: str | os.PathLike[str]) -> List[str]:
    """Write per_view_error.png, residuals.png, coverage.png and uncertainty.png into out_dir (created if needed).

    result: a ``stereorig.CameraCalibration`` (or anything with its attributes, see ``CalibrationResultLike``).
    Returns the paths written, in that order. Raises ImportError without matplotlib.
    """
    Figure, Canvas, colors = _matplotlib()
    data = _Data(result)
    out = os.fspath(out_dir)
    os.makedirs(out, exist_ok=True)
    return [
        _per_view_error(data, Figure, Canvas, os.path.join(out, "per_view_error.png")),
        _residuals(data, Figure, Canvas, os.path.join(out, "residuals.png")),
        _coverage(data, Figure, Canvas, os.path.join(out, "coverage.png")),
        _uncertainty(result, data, Figure, Canvas, colors, os.path.join(out, "uncertainty.png")),
    ]
