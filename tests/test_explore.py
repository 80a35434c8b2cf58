"""ws.explore: the sliders' callbacks redraw Figure 4 and
the direction map at the sliders' values, without a browser.  Reference: eq
(13) and the speed's omega written in NumPy (tests/reference.py)."""
import dataclasses

import numpy as np
import pytest

pytest.importorskip("ipywidgets")
matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg")

import wheelset as ws  # noqa: E402
from reference import amplitudes, table2  # noqa: E402

# not in the sanitizer pass: the explorer's widgets (Python callbacks)
pytestmark = pytest.mark.no_sanitizer


def _a_max_line(ax):
    (line,) = [ln for ln in ax.get_lines() if ln.get_label() == r"$A_{\max}$"]
    return line.get_xdata(), line.get_ydata()


def _check(ex, p):
    qt = table2(*p.values())
    w, am = _a_max_line(ex.figure.axes[0])
    ref = amplitudes(qt, w)[2]
    ok = np.isfinite(ref)
    np.testing.assert_allclose(am[ok], 1e3 * ref[ok], rtol=1e-12)    # mm
    # the speed's line at omega = v sqrt(h / (b r))
    marks = [ln.get_xdata()[0] for ln in ex.figure.axes[0].get_lines()
             if len(ln.get_xdata()) == 2 and ln.get_xdata()[0] == ln.get_xdata()[1]]
    assert np.any(np.isclose(marks, p.v * np.sqrt(p.h / (p.b * p.r)), rtol=1e-12))
    assert ex.figure.axes[1].get_title() == f"limit directions at v = {p.v:.4g} m/s"


def test_sliders_redraw_at_their_values():
    p = ws.Wheelset.default()
    ex = ws.explore(p)
    _check(ex, p)
    ex.speed.value = 47.5
    ex.conicity.value = 0.2
    ex.friction.value = 0.5 * p.C
    q = dataclasses.replace(p, v=47.5, h=0.2, C=0.5 * p.C)
    assert ex.params == q
    _check(ex, q)
    assert p == ws.Wheelset.default()             # the caller's wheelset is untouched


def test_bad_input():
    with pytest.raises(TypeError, match="p"):
        ws.explore("default")
    with pytest.raises(ValueError, match="v_range"):
        ws.explore(ws.Wheelset.default(), v_range=(40.0, 20.0))
    with pytest.raises(ValueError, match="h_range"):
        ws.explore(ws.Wheelset.default(), h_range=(0.2, 0.5))     # h = 0.1 outside
