"""gearopt.ltca.body_coupling: the coupling of the teeth through the gear bodies in the slice model,
against the plane-strain 2-D FE referee on cases the rule was not fitted to, and its assembly."""

from __future__ import annotations

import copy
import math
from dataclasses import replace

import numpy as np
import pytest

from gearopt.config import parse_input, read_toml
from gearopt.geometry import operating_point, pair_geometry
from gearopt.ltca.body_coupling import (IN_PLANE_3D, BodyCoupling, body_coupling, body_flexibility,
                                        inplane_body_coupling)
from gearopt.ltca.flexibility import flexibility_model
from gearopt.toothform import tooth_form

from test_ltca import SEED

E, NU = 206e9, 0.3


def _spur(z, x, c_star=0.25):
    d = copy.deepcopy(read_toml(SEED))
    d["pinion"]["teeth"], d["gear"]["teeth"] = z, 2 * z
    d["pinion"]["profile_shift"] = x
    d["pair"]["helix_angle_deg"] = 0.0
    d["pair"]["tip_clearance_coefficient"] = c_star
    d["pinion"].pop("hand")
    d["gear"].pop("hand")
    return pair_geometry(parse_input(d))


@pytest.mark.parametrize("z, x, rho", [(30, 0.3, 0.3), (20, 0.2, 0.5)])
def test_inplane_rule_against_the_2d_fe_referee_it_was_not_fitted_to(z, x, rho):
    """The nearest neighbour's centreline response to a line load on the loaded tooth (plane strain,
    whole disc clamped at ri = ρ rf, ±3 teeth; mean over five roll distances of the active flank)
    against rigid twist + local term (per unit face width, spur: normal = transverse). Neither case
    is in the fit set of κ (module docstring): measured +0.4 % and +2.5 %."""
    from gearopt.fe.tooth2d import fe_neighbour_compliance

    g = _spur(z, x)
    f = tooth_form(g, 0)
    roll = np.linspace(g.roll_A, g.roll_E, 5)
    ri = rho * f.root_radius
    o = fe_neighbour_compliance(f, roll, youngs_modulus=E, poisson_ratio=NU, bore_radius=ri, neighbours=3)
    assert o.shape == (7, 5)
    # the referee itself: symmetric about the loaded tooth at mid flank, decaying with the distance,
    # and every neighbour well below the loaded tooth
    np.testing.assert_allclose(o[2, 2], o[4, 2], rtol=0.02)
    d1, d2, d3 = (0.5 * (o[3 - d] + o[3 + d]).mean() for d in (1, 2, 3))
    assert d1 > d2 > d3 > 0 and d1 < 0.7 * o[3].mean()
    tw, lo = inplane_body_coupling(z, f.base_radius, f.root_radius, ri, 1.0, 0.0, E, NU)
    assert (tw + lo) / d1 == pytest.approx(1.0, abs=0.04)
    # the rigid twist of the annulus alone is well below it: the local body deformation matters
    assert tw < 0.75 * d1
    # the local part follows the half-plane's logarithm: from d = 1 to 2 it drops by
    # 2(1 − ν²)/(π E) ln(sin(2π/z) / sin(π/z)), less where the body is shallow against the pitch
    # (z 20 at ρ 0.5, a body 1.6 pitches deep: 0.83 of it)
    drop = 2 * (1 - NU**2) / (math.pi * E) * math.log(math.sin(2 * math.pi / z) / math.sin(math.pi / z))
    assert 0.75 < (d1 - d2) / drop < 1.15
    # the model's cross term by tooth distance (BodyCoupling.cross_at, 2-D: no 3-D factor) against
    # the referee's teeth 2 and 3 pitches away (measured −0.5 / +0.9 % and −2.7 / −0.2 %)
    bc = BodyCoupling(cross=tw + lo, common=0.0, decay=((z, 2 * (1 - NU**2) / (math.pi * E)),))
    assert bc.cross_at(1) == pytest.approx(tw + lo, rel=1e-12) and bc.cross_at(0) == 0.0
    assert bc.cross_at(2) / d2 == pytest.approx(1.0, abs=0.04)
    assert bc.cross_at(3) / d3 == pytest.approx(1.0, abs=0.04)


def test_body_coupling_of_the_seed_pair_and_its_assembly():
    """Parts per gear, the dense F of body_flexibility (blocks kept, c_x + c_p between pairs, c_p
    added inside a pair, symmetric), and the switches: body_coupling = false and the iso6336 model
    have none."""
    inp = parse_input(read_toml(SEED))
    g = pair_geometry(inp)
    op = operating_point(inp, g)
    fm = flexibility_model(inp, g, op)
    bc = fm.body
    assert isinstance(bc, BodyCoupling) and len(bc.parts) == 2
    (tw1, lo1, pl1), (tw2, lo2, pl2) = bc.parts
    assert bc.cross == pytest.approx(IN_PLANE_3D * (tw1 + lo1 + tw2 + lo2), rel=1e-12)
    assert bc.common == pytest.approx(pl1 + pl2, rel=1e-12)
    # rigid twist by hand for the pinion: rb² cos²βb (1/ri² − 1/rf²) / (4π G b), ri = 0.3 rf
    s1 = fm.sections[0]
    G = E / (2 * (1 + NU))
    ri = 0.3 * s1.root_radius
    by_hand = (s1.base_radius**2 * math.cos(g.base_helix_angle) ** 2 * (1 / ri**2 - 1 / s1.root_radius**2)
               / (4 * math.pi * G * g.effective_face_width))
    assert tw1 == pytest.approx(by_hand, rel=1e-9)
    # the plate term grows as 1/b³ and vanishes in spur
    assert pl2 > pl1 > 0
    rng = np.random.default_rng(3)
    G_, nb, m = 2, 3, 4
    A = rng.uniform(size=(G_, nb, m, m))
    blocks = A @ np.swapaxes(A, -1, -2) * 1e-9
    F = body_flexibility(blocks, np.array([0, 1, 2]), bc)
    assert np.allclose(F, np.swapaxes(F, 1, 2))
    np.testing.assert_allclose(F[:, :m, :m], blocks[:, 0] + bc.common, rtol=1e-12)
    np.testing.assert_allclose(F[:, :m, m:2 * m], bc.cross + bc.common, rtol=1e-12)
    # teeth two pitches apart: the local term with the chord of two pitches (module docstring)
    c2 = bc.cross - sum(IN_PLANE_3D * math.cos(g.base_helix_angle) ** 2 / g.effective_face_width * 2 * (1 - NU**2)
                        / (math.pi * E) * math.log(math.sin(2 * math.pi / z) / math.sin(math.pi / z)) for z in g.teeth)
    np.testing.assert_allclose(F[:, :m, 2 * m:], c2 + bc.common, rtol=1e-12)
    assert 0 < c2 < bc.cross
    # truncated to the nearest neighbours (as an FE sector with n_side 1): teeth 0 and 2 uncoupled
    Ft = body_flexibility(blocks, np.array([0, 1, 2]), bc, max_distance=1)
    assert np.all(Ft[:, :m, 2 * m:] == 0.0)
    np.testing.assert_allclose(Ft[:, :2 * m, :2 * m], F[:, :2 * m, :2 * m], rtol=0, atol=0)
    off = replace(inp, ltca=replace(inp.ltca, body_coupling=False))
    assert flexibility_model(off, g, op).body is None
    assert flexibility_model(inp, g, op, body_coupling=False).body is None
    assert flexibility_model(inp, g, op, model="iso6336").body is None
    assert body_coupling(g, fm.sections) == bc
