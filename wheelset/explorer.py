"""An explorer for Jupyter: sliders for the speed, the conicity and the
friction force that redraw the poster's Figure 4 and the direction map.

Needs ipywidgets (``pip install 'wheelset[explore]'``) and matplotlib; in a
notebook ``ws.explore(p)`` shows it (with ``%matplotlib widget`` the figure
updates in place, otherwise it is redrawn below the sliders).
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, Callable, Optional

from . import _args, plot
from .params import Wheelset


@dataclass
class Explorer:
    """The parts of :func:`explore`'s explorer.

    Parameters
    ----------
    widget : ipywidgets.VBox
        The box to display: the sliders above the figure.
    speed, conicity, friction : ipywidgets.FloatSlider
        The sliders of ``v`` [m/s], ``h`` [-] and ``C`` [N].
    figure : matplotlib.figure.Figure
        Figure 4 (left) and the direction map (right).
    params : Wheelset
        The wheelset drawn now (the sliders' values).
    redraw : callable
        Redraws the figure at the sliders' values; the sliders call it.
    """

    widget: Any
    speed: Any
    conicity: Any
    friction: Any
    figure: Any
    params: Wheelset
    redraw: Callable[..., None]

    def _ipython_display_(self) -> None:   # a notebook shows the widget
        from IPython.display import display

        display(self.widget)


def explore(p: Optional[Wheelset] = None, *, v_range: tuple = (1.0, 120.0),
            h_range: tuple = (0.02, 0.5), C_range: Optional[tuple] = None) -> Explorer:
    """Explore Figure 4 and the direction map with sliders for speed, conicity and friction.

    Figure 4 is ``A_max(omega)`` (eq 13) with the speed marked; the direction
    map classifies the limit directions on the rolling plane (eqs 10-12);
    both are drawn at the sliders' values.  The figure is redrawn on every
    change of a slider (the callbacks need no browser: setting
    ``slider.value`` redraws).

    Parameters
    ----------
    p : Wheelset, optional
        The wheelset whose ``v``, ``h`` and ``C`` the sliders start from
        (default :meth:`Wheelset.default`); it is not modified.
    v_range, h_range : tuple of float
        The sliders' bounds of the speed [m/s] and the conicity [-].
    C_range : tuple of float, optional
        The bounds of the friction force [N] (default: a tenth to twice
        ``p.C``).  ``p``'s values must lie inside all three.

    Returns
    -------
    Explorer
        Display it (the last expression of a notebook cell) to show it.
    """
    import ipywidgets as widgets
    import matplotlib.pyplot as plt

    p = Wheelset.default() if p is None else _args.wheelset(p)
    C_range = (0.1 * p.C, 2.0 * p.C) if C_range is None else C_range
    ranges = {}
    for name, rng, value in (("v_range", v_range, p.v), ("h_range", h_range, p.h),
                             ("C_range", C_range, p.C)):
        lo, hi = (_args.positive_float(x, name) for x in rng)
        if not lo < hi or not lo <= value <= hi:
            raise ValueError(f"{name} must be (low, high) with low < high holding the "
                             f"wheelset's value {value!r}, got {rng!r}")
        ranges[name] = (lo, hi)

    def slider(desc: str, value: float, rng: tuple, step: float) -> Any:
        return widgets.FloatSlider(value=value, min=rng[0], max=rng[1], step=step,
                                   description=desc, continuous_update=False,
                                   readout_format=".4g")

    speed = slider("v [m/s]", p.v, ranges["v_range"], 0.5)
    conicity = slider("h [-]", p.h, ranges["h_range"], 0.005)
    friction = slider("C [N]", p.C, ranges["C_range"], 100.0)
    fig, axes = plt.subplots(1, 2, figsize=(12.0, 4.8), constrained_layout=True)
    out = widgets.Output()

    def redraw(change: Any = None) -> None:
        q = dataclasses.replace(ex.params, v=speed.value, h=conicity.value, C=friction.value)
        ex.params = q
        for ax in axes:
            ax.clear()
        n = q.normalized()
        plot.amplitude_limit_curves(n, axes[0], wheelset=q, speeds=(q.v,),
                                    title=f"Figure 4 at v = {q.v:.4g} m/s, h = {q.h:.3g}, "
                                          f"C = {q.C:.4g} N")
        plot.direction_map(n, axes[1])
        axes[1].set_title(f"limit directions at v = {q.v:.4g} m/s", fontsize=10)
        fig.canvas.draw_idle()
        if change is not None and not _interactive_backend():
            out.clear_output(wait=True)
            with out:
                from IPython.display import display

                display(fig)

    ex = Explorer(widget=widgets.VBox([widgets.HBox([speed, conicity, friction]), out]),
                  speed=speed, conicity=conicity, friction=friction, figure=fig, params=p,
                  redraw=redraw)
    for s in (speed, conicity, friction):
        s.observe(redraw, names="value")
    redraw()
    with out:
        if not _interactive_backend():
            from IPython.display import display

            display(fig)
    return ex


def _interactive_backend() -> bool:
    import matplotlib

    return "widget" in matplotlib.get_backend().lower() or "ipympl" in \
        matplotlib.get_backend().lower()


__all__ = ["Explorer", "explore"]
