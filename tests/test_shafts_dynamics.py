"""The shafts in the 8-DOF model (gearopt.shafts.modal): one-mass supports against closed forms, and
the 8-DOF model's modes against the coupled shaft–mesh model.

Closed forms (derived here):

[SS] A uniform Euler–Bernoulli beam of length l on two pinned supports, a force at mid-span: the
     static compliance l³/(48 E I); the modes sin(nπz/l), ω_n = (nπ/l)² √(E I/(ρ A)), modal mass
     ρ A l/2 for the unit mid-span amplitude (odd n). So the first mode carries
     (1/(½ρAl ω_1²)) / (l³/(48EI)) = 96/π⁴ = 98.55 % of the mid-span compliance and the one-mass
     support is k = 48EI/l³ with m = k/ω_1² = 48 ρ A l/π⁴ (0.4928 of the beam's mass).
[PM] The same beam, light against a point mass M at mid-span (no rotary inertia: the mode is
     symmetric): the first mode carries the whole compliance and m → M + 17/35 m_beam, Rayleigh's
     quotient with the static deflection shape (the classical effective mass of a pinned beam at
     mid-span: Thomson & Dahleh, Theory of Vibration with Applications, the Rayleigh method's
     effective mass of a simply supported beam, 17m/35).
"""

from __future__ import annotations

import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from gearopt.shafts import Bearing, MeshGeometry, ShaftModel, section_properties, system_models
from gearopt.shafts.modal import coupled_modes, gear_support, gear_supports, rigid_axial_mass

DATA = Path(__file__).resolve().parents[1] / "data"
PIN = 1e16  # a rigid bearing [N/m]
L, D = 1.0, 0.02  # a slender beam: l/d = 50 (Euler–Bernoulli within 0.1 % at the first mode)


def _beam(density, gear_mass=0.0):
    steel = SimpleNamespace(youngs_modulus=2.1e11, poisson_ratio=0.3, density=density)
    bearings = [Bearing(0.0, PIN, 0.0, 1e4), Bearing(L, PIN)]  # axially soft against EA/l = 6.6e7 N/m
    return ShaftModel.build([(L, D, 0.0)], bearings, L / 2, 0.0, 0.0, steel, gear_mass=gear_mass, shear=False,
                            max_element=L / 80), steel


def test_one_mass_support_of_a_pinned_beam_is_its_first_mode():
    """[SS]: k = 48EI/l³, m = 48ρAl/π⁴, the first mode's share 96/π⁴, its frequency (π/l)²√(EI/ρA)/2π."""
    m, st = _beam(7850.0)
    A, I, _ = section_properties(D)
    s = gear_support(m, "y")
    assert s.stiffness == pytest.approx(48 * st.youngs_modulus * I / L ** 3, rel=1e-6)
    assert s.compliance_share == pytest.approx(96 / math.pi ** 4, rel=1e-3)
    assert s.mass == pytest.approx(48 * st.density * A * L / math.pi ** 4, rel=2e-3)
    assert s.frequency == pytest.approx((math.pi / L) ** 2 * math.sqrt(st.youngs_modulus * I / (st.density * A))
                                        / (2 * math.pi), rel=1e-3)
    assert gear_support(m, "x").mass == s.mass and gear_support(m, "x").stiffness == s.stiffness  # planes alike
    # axially the beam moves as a rigid body on its soft axial bearing: the mass is the beam's
    sz = gear_support(m, "z")
    assert sz.mass == pytest.approx(st.density * A * L, rel=1e-4) and rigid_axial_mass(m) == pytest.approx(
        st.density * A * L, rel=1e-12)


def test_one_mass_support_of_a_point_mass_on_a_massless_beam():
    """[PM]: the blank's mass and 17/35 of the beam's (the beam 31 g against 3 kg)."""
    m, st = _beam(100.0, gear_mass=3.0)
    A, _, _ = section_properties(D)
    s = gear_support(m, "y")
    assert s.mass == pytest.approx(3.0 + 17 / 35 * st.density * A * L, rel=2e-4)
    assert s.compliance_share == pytest.approx(1.0, abs=1e-3)


@pytest.fixture(scope="module")
def pair():
    from gearopt.config import load_input
    from gearopt.dynamics.build import build_model
    from gearopt.geometry import operating_point, pair_geometry
    from gearopt.ltca.system import system_cycle

    inp = load_input(DATA / "pair_on_shafts.toml")
    geom = pair_geometry(inp)
    op = operating_point(inp, geom)
    sc = system_cycle(inp, geom, op, n_positions=8, n_points=8)
    return inp, geom, build_model(inp, geom, op, sc.ltca.excitation())


def test_the_8dof_supports_carry_the_shafts_modal_masses(pair):
    """With [shafts] each support is the shaft's static stiffness and modal mass: the 8-DOF model's
    x modes (coupled to the rest by friction only) are the shafts' dominant lateral modes, which are
    the shaft models' first lateral modes on this pair."""
    from gearopt.dynamics import model as dm
    from gearopt.dynamics.linear import modes

    inp, geom, model = pair
    p = model.params()
    for i, sm in enumerate(system_models(inp, geom)):
        sx, sy, sz = gear_supports(sm)
        assert tuple(p[dm.P_KS + 3 * i:dm.P_KS + 3 * i + 3]) == (sx.stiffness, sy.stiffness, sz.stiffness)
        assert tuple(p[dm.P_MS + 3 * i:dm.P_MS + 3 * i + 3]) == (sx.mass, sy.mass, sz.mass)
        assert sx.frequency == pytest.approx(sm.lateral_frequencies(1)[0], rel=1e-7)
        assert model.support_sources[i] == "shafts"
    assert model.support_note.count("m modal") == 2 and "assumed" not in model.support_note
    ma = modes(model)
    x_modes = [f for f, s in zip(ma.frequencies, ma.shapes.T) if np.argmax(np.abs(s) * np.sqrt(model.masses))
               in (dm.X1, dm.X2)]
    want = sorted(sm.lateral_frequencies(1)[0] for sm in system_models(inp, geom))
    assert sorted(x_modes) == pytest.approx(want, rel=1e-6)


def test_the_8dof_modes_against_the_coupled_shaft_model(pair):
    """The referee (both shafts in full, the 8-DOF model's mesh): the 8-DOF model's support modes within
    1 % of the coupled model's (measured: ≤ 0.23 %), its mesh mode within 9 % (measured +5.1 % with the
    blanks clamped at 0.3 r_f, +7.1 % with gearopt.blank's default shaft seats, whose stiffer mesh lifts
    the mode, +7.3 % on the [shafts] seats with only the bodies outside them on the beams, +8.2 % with
    the default FE model's mesh stiffness since issue 23, 3957 against 3657 Hz: the shafts' higher
    modes, which one mass per direction cannot hold, matter more the stiffer the mesh); the supports condensed with the blank's
    (the whole gear's) mass instead put the support modes 19–43 % and the mesh mode 23 % high."""
    import dataclasses

    from gearopt.dynamics import model as dm
    from gearopt.dynamics.linear import modes

    inp, geom, model = pair
    p = model.params()
    ref = coupled_modes(system_models(inp, geom), MeshGeometry.of(geom), model.mean_stiffness,
                        (p[dm.P_I1], p[dm.P_I2]))
    ma = modes(model)
    support = ma.frequencies[ma.mesh_strain_shares < 0.5]
    mesh = float(ma.frequencies[np.argmax(ma.mesh_strain_shares)])
    mesh_ref = float(ref.frequencies[np.argmax(ref.mesh_strain_shares)])
    for f in support:
        assert np.min(np.abs(ref.frequencies / f - 1)) < 0.01, f
    assert abs(mesh / mesh_ref - 1) < 0.09
    blank = p.copy()  # the previous condensation: the shafts' stiffness on the blanks' masses
    blank[dm.P_MS:dm.P_MS + 3], blank[dm.P_MS + 3:dm.P_MS + 6] = p[dm.P_M1], p[dm.P_M2]
    old = modes(dataclasses.replace(model, p=blank))
    assert float(old.frequencies[np.argmax(old.mesh_strain_shares)]) / mesh_ref - 1 > 0.15


def test_the_coupled_model_without_a_mesh_has_the_shafts_modes(pair):
    """Two routes to the same modes: with a vanishing mesh stiffness the coupled model's lateral modes
    are each shaft model's own (ShaftModel.lateral_frequencies, both planes), its axial ones each
    shaft's axial mode."""
    inp, geom, _ = pair
    models = system_models(inp, geom)
    ref = coupled_modes(models, MeshGeometry.of(geom), 1e-3, (1.0, 1.0), contact="face")
    want = sorted([f for m in models for f in m.lateral_frequencies(3) for _plane in "xy"]
                  + [gear_support(m, "z").frequency for m in models])
    got = np.sort(ref.frequencies[ref.frequencies < max(want) * 1.001])
    assert got == pytest.approx(want, rel=1e-6)
