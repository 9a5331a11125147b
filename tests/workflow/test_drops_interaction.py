"""Two equal drops against their separation (fvkfem.studies.drops), reduced: d/R = 3
and 12 at refinement 0.3 (~15 CPU-s). References: the single centred drop on the same
sheet by the axisymmetric leading-order theory (closed-form tension field) and by the
same 2D tension-field solver."""

import pytest

from fvkfem.studies.drops import interaction_picture, scene_at, tension_field_interaction


@pytest.fixture(scope="module")
def table():
    return tension_field_interaction((3.0, 12.0), refinement=0.3)


def test_single_drop_by_two_methods_agree(table):
    """The 2D solver's centred drop against the axisymmetric theory (issue 17 item 2
    asks 1 % for the centred drop): T_I, L_I, L_O within 1 %."""
    a, b = table.single_tension_field, table.single_theory
    assert b["tau_bar_inf"] < 0.2297                          # wrinkled
    for k in ("T_I", "L_I", "L_O"):
        assert a[k] == pytest.approx(b[k], rel=0.01), k


def test_close_drops_shrink_each_others_zone_far_drops_tend_to_the_single_drop(table):
    """At d = 3 R the neighbour's tension takes part of each drop's compressed zone
    (L_O 21 % below the single drop's when written; asserted: > 10 %, against the drop
    centred on the sheet and against one drop alone at the same place); at d = 12 R the
    zone is within 6 % of the centred drop's and at least 4x closer to it than at 3 R;
    against the drop alone at the same place (which removes the sheet's part: 0.6 %
    for a drop 6 R off the centre of the clamped disc) it is 3.0 % short when written
    (asserted: < 4 % and 4x less than at 3 R). That remainder is the other drop's far
    field: it raises the clamped sheet's isotropic background tension by
    ΔA = T∞ − T_pre (4.5 % of T∞ here; fvkfem.studies.drops.background_rise, from the
    axisymmetric theory), which does not fade with d on a finite clamped sheet. The drop
    alone with its pretension raised by ΔA (a second computation, same solver) gives the
    pair's L_O at d = 12 R to 0.53 % when written (asserted: < 1.5 % and 3x closer than
    the plain lone drop); at d = 3 R it does not (> 10 %): there the zones interact.
    T_I moves by < 2 % at both. The mirror-image drops agree to 1 %."""
    close, far = table.rows
    single = table.single_tension_field
    dev_close = close.L_O / single["L_O"] - 1.0
    dev_far = far.L_O / single["L_O"] - 1.0
    assert dev_close < -0.10 and close.L_O / close.alone["L_O"] - 1.0 < -0.10
    assert abs(dev_far) < 0.06 and abs(dev_far) < 0.25 * abs(dev_close)
    alone_close = close.L_O / close.alone["L_O"] - 1.0
    alone_far = far.L_O / far.alone["L_O"] - 1.0
    assert abs(alone_far) < 0.04 and abs(alone_far) < 0.25 * abs(alone_close)
    loaded_far = far.L_O / far.alone_loaded["L_O"] - 1.0
    loaded_close = close.L_O / close.alone_loaded["L_O"] - 1.0
    assert abs(loaded_far) < 0.015 and abs(loaded_far) < abs(alone_far) / 3.0
    assert loaded_close < -0.10
    for r in (close, far):
        assert r.T_I == pytest.approx(single["T_I"], rel=0.02)
        assert r.asymmetry < 0.01
        assert r.L_I == pytest.approx(single["L_I"], rel=0.03)


def test_interaction_picture_and_bad_separation(table, tmp_path):
    assert interaction_picture(table, tmp_path / "i.png").stat().st_size > 0
    with pytest.raises(ValueError, match="overlap"):
        scene_at(1.5)
