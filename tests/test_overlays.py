"""The twitch-study overlays (issue 6): each resolves, changes exactly what it
names, and a switched-off feedback really is off."""

import numpy as np
import pytest

from myofiber import engine, motors
from myofiber import excitation as ex
from myofiber import params as P

CHANGES = {
    "ryr_shorten2007": {"gamma": 0.2, "kmR": 1000.0},
    "no_ru_feedback": {"ru_feedback": False},
    "no_thick_feedback": {"thick_feedback": False},
    "paper_literal_kb": {"kb1": 0.05, "kb2": 0.15},
}


@pytest.mark.parametrize("overlay", sorted(CHANGES))
def test_overlay_changes_exactly_what_it_names(paper, overlay):
    ps = P.resolve("paper", [overlay])
    changed = {k: ps.values[k] for k in ps.values if ps.values[k] != paper.values[k]}
    assert changed == CHANGES[overlay]


def test_no_thick_feedback_makes_srx_rates_tension_independent(paper):
    on, off = paper.to_record(), P.resolve("paper", ["no_thick_feedback"]).to_record()
    for f in (0.0, 50.0, 300.0):
        assert motors.srx_on_rate(f, off) == motors.srx_on_rate(0.0, off) == paper.k01
        assert motors.srx_off_rate(f, off) == paper.k10
    assert motors.srx_on_rate(300.0, on) == pytest.approx(paper.k01 * np.exp(300.0 / 40.0))
    assert motors.srx_off_rate(300.0, on) == pytest.approx(paper.k10 * np.exp(-300.0 / 40.0))


def _clamp(ps, seed=3):
    y0 = ex.rest_state(ps)
    res = engine.run_phase(ps, y0, 0.0, 0.15, np.empty(0), np.inf, "length", 0.0, seed)
    return y0, res


def test_no_ru_feedback_holds_A_at_its_resting_value(paper):
    ps = P.resolve("paper", ["no_ru_feedback"])
    y0, res = _clamp(ps)
    assert res.n_attached.max() > ps.Na  # motors did attach
    assert res.y_exc_end[ex.A] == y0[ex.A] == pytest.approx(ps.Tn_tot * ps.Na / ps.N_sites)
    # with the feedback on, A follows the attached motors
    y0, res = _clamp(paper)
    assert res.y_exc_end[ex.A] == pytest.approx(paper.Tn_tot * res.n_attached[-1] / paper.N_sites)
    assert res.y_exc_end[ex.A] != y0[ex.A]
