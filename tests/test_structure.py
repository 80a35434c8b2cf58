"""The thin Python layer: its new C-backed helpers against NumPy formulas, and
the shape of the package (no import cycle, no function-level imports of its
own modules, one table of statuses).

References: the NumPy formulas of tests/reference.py and differences; the
modules' source read with ast.
"""
import ast
import dataclasses
import pathlib

import numpy as np
import pytest

import wheelset as ws
from reference import random_normalized, random_wheelset, rolling_solution, slip, to_z

# not in the sanitizer pass: reads the source
pytestmark = pytest.mark.no_sanitizer

PKG = pathlib.Path(ws.__file__).parent


def test_rolling_level_is_conserved_and_matches_numpy(rng):
    for _ in range(5):
        qt = random_normalized(rng)
        q = ws.Normalized(*qt)
        x, y = rng.normal(size=(2, 500))
        lv = ws.rolling_level(q, x, y)
        np.testing.assert_allclose(lv, np.sqrt((qt[1] * x) ** 2 + y ** 2), rtol=1e-15)
        # conserved along the exact rolling solution (7)
        xt, yt = rolling_solution(qt, x, y, 0.7)
        np.testing.assert_allclose(ws.rolling_level(q, xt, yt), lv, rtol=1e-13)
    assert ws.rolling_level(q, 0.0, 0.25) == 0.25
    assert np.isnan(ws.rolling_level(q, np.nan, 1.0))


def test_slip_gradient_against_differences(rng):
    for _ in range(5):
        qt = random_normalized(rng)
        q = ws.Normalized(*qt)
        x, y = rng.normal(size=(2, 200))
        gx, gy = ws.slip_gradient(q, x, y)
        h = 1e-6
        fx = (slip(qt, x + h, y) - slip(qt, x - h, y)) / (2 * h)
        fy = (slip(qt, x, y + h) - slip(qt, x, y - h)) / (2 * h)
        scale = np.abs(fx).max() + np.abs(fy).max()
        np.testing.assert_allclose(gx, fx, atol=1e-8 * scale)
        np.testing.assert_allclose(gy, fy, atol=1e-8 * scale)


def test_to_physical_state_inverts_eq_2(rng):
    for _ in range(5):
        pv = random_wheelset(rng)
        p = ws.Wheelset(*pv)
        s = rng.normal(size=(300, 4)) * [1e-2, 1e-2, 1e-1, 1e-1]
        z = to_z(pv, s)                    # the NumPy formula of eq (2)
        back = ws.to_physical_state(p, z)
        np.testing.assert_allclose(back, s, rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(ws.to_normalized_state(p, back), z, rtol=1e-12, atol=1e-15)
    # a rolling state at rest on Sigma: u_x = u_y = 0
    p = ws.Wheelset.default()
    s0 = ws.to_physical_state(p, [0.0, 0.0, 0.0, 0.01])
    np.testing.assert_allclose(to_z(p.values(), s0), [0, 0, 0, 0.01], atol=1e-18)
    with pytest.raises(ValueError, match="z"):
        ws.to_physical_state(p, np.zeros(3))


def test_slip_ellipse_lies_on_eq_12(rng):
    for _ in range(5):
        qt = random_normalized(rng)
        x, y = ws.slip_ellipse(ws.Normalized(*qt), 101)
        assert x.shape == y.shape == (101,)
        S = slip(qt, x, y) / (qt[5] * qt[2]) ** 2
        np.testing.assert_allclose(S, 0.0, atol=1e-12)


def test_rolling_matrix_against_the_exact_flow(rng):
    qt = random_normalized(rng)
    q = np.array(ws.Normalized(*qt).values())   # the core takes the 8 of Normalized
    for t in (0.0, 0.3, 2.0):
        M = ws._core.rolling_matrix(q, t)
        for e in np.eye(2):
            np.testing.assert_allclose(M @ e, rolling_solution(qt, e[0], e[1], t), atol=1e-15)


def test_status_messages_are_one_table():
    n = ws._core.NSTATUS
    msgs = {ws._core.status_message(k) for k in range(n)}
    assert len(msgs) == n and "unknown status" not in msgs   # a sentence for each code
    assert ws._core.status_message(n) == ws._core.status_message(-1) == "unknown status"
    from wheelset.simulate import failure_reason

    assert failure_reason(ws._core.EMAXSTEPS) == ws._core.status_message(ws._core.EMAXSTEPS)
    assert "max_steps" in failure_reason(ws._core.EMAXSTEPS)
    with pytest.raises(ws.SimulationError, match="max_steps"):
        ws.simulate(ws.Normalized(1.5, 3.0, 1.5, 1.6, 1.0, 1.0), [0.5, 0.3, 0, 0.96], 5.0,
                    max_steps=3)
    with pytest.raises(ws.SimulationError, match="max_steps"):
        ws.simulate_creep(ws.Wheelset.default(), [4e-3, 0, 0, 0], 1.0, max_steps=2)


def _package_imports():
    """module -> (own modules imported at the top level, own imports inside functions)."""
    graph, inner = {}, {}
    for path in PKG.glob("*.py"):
        mod = path.stem
        tree = ast.parse(path.read_text())
        top, nested = set(), []
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and node.level == 1:
                names = [node.module] if node.module else [a.name for a in node.names]
                names = [n.split(".")[0] for n in names]
                if node in tree.body:
                    top.update(names)
                else:
                    nested.extend(names)
        graph[mod], inner[mod] = top, nested
    return graph, inner


def test_no_import_cycle_and_no_function_level_imports_of_own_modules():
    graph, inner = _package_imports()
    assert not {m: n for m, n in inner.items() if n}, "function-level imports of own modules"
    # depth-first search for a cycle (the package's __init__ imports everything)
    state = {}

    def visit(m, path):
        if state.get(m) == 1:
            raise AssertionError(f"import cycle: {' -> '.join(path + [m])}")
        if state.get(m) == 2 or m not in graph:
            return
        state[m] = 1
        for n in sorted(graph[m]):
            if n != "_core":
                visit(n, path + [m])
        state[m] = 2

    for m in graph:
        visit(m, [])


def test_no_module_imports_private_helpers_of_another():
    for path in PKG.glob("*.py"):
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and node.level == 1 and node.module:
                bad = [a.name for a in node.names if a.name.startswith("_")]
                assert not bad, f"{path.name} imports {bad} from .{node.module}"


def test_enums_come_from_the_core():
    assert ws.Mode.ROLL == ws._core.MODE_ROLL and ws.Mode.SLIP == ws._core.MODE_SLIP
    assert ws.EventKind.STICK == ws._core.EVENT_STICK
    assert ws.EventKind.CROSS == ws._core.EVENT_CROSS
    from wheelset.simulate import EVENT_DTYPE

    tr = ws.simulate(ws.Normalized(2.0, 3.0, 4.0, 2.0, 1.5, 1.0), [0.5, 0.3, 0.0, 0.686], 5.0)
    assert tr.events.dtype == EVENT_DTYPE
    assert tr.events.dtype.names == ("t", "kind", "x", "y", "phi")
    assert tr.events.dtype.itemsize == 33
    # the events the binding wrote read back as what the simulation logged
    assert set(np.unique(tr.events["kind"])) <= {1, 2, 3}
    assert np.all(np.diff(tr.events["t"]) > 0)


def test_plot_names_do_not_shadow_public_functions():
    pytest.importorskip("matplotlib")
    from wheelset import plot

    public = set(ws.__all__) | {"stability", "analysis", "fields", "directions"}
    own = {n for n, v in vars(plot).items() if callable(v) and not n.startswith("_")
           and getattr(v, "__module__", "") == "wheelset.plot"}
    assert own and not own & public, own & public


def test_examples_in_one_module():
    from wheelset import coulomb_orbits, examples

    assert coulomb_orbits.EXAMPLE is examples.SLIP_ROLL_EXAMPLE
    assert ws.regime(examples.REGIME_EXAMPLES[1]) == 1
    assert ws.regime(examples.REGIME_EXAMPLES[2]) == 2
    assert ws.regime(examples.REGIME_EXAMPLES[3]) == 3
    inside, outside = examples.example_points(examples.LARGE_ETA_EXAMPLE)
    qt = examples.LARGE_ETA_EXAMPLE.values()
    assert slip(qt, *inside) < 0 < slip(qt, *outside)
    d = ws.limit_directions(examples.LARGE_ETA_EXAMPLE, *inside)
    assert d.count == 4
    assert dataclasses.is_dataclass(examples.SLIP_ROLL_EXAMPLE)
