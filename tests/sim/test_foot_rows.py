"""The qp controller's foot rows are the conditions their names say (no solve needed)."""

from types import SimpleNamespace

import numpy as np

from getup.sim.foot_qp import NV, PREVIEW_SLACK, ROW_SLACK, ROWS, SLACK, FootQp, QpSettings

H0, A0F, A0B, MU = 0.08, 0.2, 0.058, 0.9


def _ctrl(preview=0):
    ctrl = SimpleNamespace(settings=QpSettings(preview=preview), mu=MU, h0=H0, a0f=A0F,
                           a0b=A0B, nrow=len(ROWS) * (1 + preview))
    ctrl.coefficients = lambda: FootQp.coefficients(ctrl)
    return ctrl


def _values(ctrl, ft0, fn0, u1):
    """Each row's value c . (ft0, fn0, u_1) - base: >= 0 where the row holds."""
    C, base = ctrl.coefficients()
    return dict(zip(ROWS, C @ np.array([ft0, fn0, u1]) - base))


def test_each_row_is_zero_on_its_own_boundary():
    ctrl, s = _ctrl(), QpSettings()
    fn0, phi = 300.0, s.friction * MU
    assert _values(ctrl, 0.0, s.fn_min, 0.0)["fn_min"] == 0.0
    assert np.isclose(_values(ctrl, phi * fn0, fn0, 0.0)["friction_ahead"], 0.0)
    assert np.isclose(_values(ctrl, -phi * fn0, fn0, 0.0)["friction_behind"], 0.0)
    ft0 = 20.0
    toe = (A0F - s.cop_margin) * fn0 + H0 * ft0  # u_1 with x_p = (u_1 - h0 ft0) / fn0 at the toe
    heel = -(A0B - s.cop_margin) * fn0 + H0 * ft0
    assert np.isclose(_values(ctrl, ft0, fn0, toe)["cop_toe"], 0.0)
    assert np.isclose(_values(ctrl, ft0, fn0, heel)["cop_heel"], 0.0)
    inside = _values(ctrl, 0.0, fn0, 0.01 * fn0)  # x_p = 1 cm, no friction used
    assert all(v > 0 for v in inside.values())
    beyond = _values(ctrl, ft0, fn0, toe + 1.0)
    assert beyond["cop_toe"] < 0 < beyond["cop_heel"]


def test_this_steps_rows_and_the_previews_have_their_named_slacks():
    ctrl = _ctrl(preview=2)
    A = FootQp._slack_pattern(ctrl)
    assert A.shape == (15, NV) and not A[:, :5].any()
    for row, slack in enumerate(ROW_SLACK):
        assert A[row, SLACK][slack] == 1.0 and A[row, SLACK].sum() == 1.0
        assert not A[row, PREVIEW_SLACK].any()
        for step in (1, 2):
            assert A[5 * step + row, PREVIEW_SLACK][slack] == 1.0
            assert not A[5 * step + row, SLACK].any()
