"""Small studies shared by the study tests (paper arm: a mimic joint)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from finite_time_ctrl.robot_names import find_robot
from finite_time_ctrl.study import Factor, Study

#: Numeric columns compared member by member.
NUMERIC = (
    "settling_time_1e-2",
    "settling_time_1e-3",
    "settling_time_1e-4",
    "final_abs_e",
    "final_abs_de",
    "rms_e",
    "rms_tau",
    "peak_abs_tau",
    "t_peak_abs_tau",
    "tau0",
    "tau_rms_second_difference",
)


def small_study(t_final=0.2, seeds=2, kp=(40.0, 80.0)):
    """2 a1 x 2 Kp x 2 payloads x seeds members on the paper's 2-DOF arm.

    The paper's arm has a mimic rotor, which Pinocchio 4.1 cannot pickle:
    every executor but the in-process one must rebuild it from its recipe.
    """
    return Study(
        robot="paper_2dof",
        controllers={"fidc": {"Kp": 50.0, "Kd": 25.0, "a1": 0.5}},
        factors=(
            Factor("gain.a1", values=(0.4, 0.6)),
            Factor("gain.Kp", values=kp),
            Factor("plant.payload_mass", values=(0.0, 0.5)),
            Factor("initial.offset", normal=(0.05, 0.02)),
        ),
        trajectory={"kind": "paper"},
        t_final=t_final,
        dt=1e-3,
        seeds=seeds,
        seed=13,
    )


def assert_same_table(a, b, atol=1e-12):
    """Assert two study tables agree member by member and joint by joint.

    Every executor runs the same chunks through the same operations, so
    the numbers should agree to the last bit; 1e-12 (absolute, on metrics
    of order 1e-3..1e3) is the studies' bound, slack enough for a
    worker whose libm rounds a transcendental differently.
    """
    assert len(a) == len(b)
    key = ["member", "joint"]
    a = a.sort_values(key, ignore_index=True)
    b = b.sort_values(key, ignore_index=True)
    for col in ("member", "joint", "controller", "point", "seed", "status"):
        assert a[col].tolist() == b[col].tolist(), col
    assert a["success"].tolist() == b["success"].tolist()
    assert a["message"].tolist() == b["message"].tolist()
    factor_cols = [c for c in a.columns if "." in c and c in b.columns]
    for col in (*factor_cols, *NUMERIC):
        x, y = a[col].to_numpy(float), b[col].to_numpy(float)
        np.testing.assert_array_equal(np.isnan(x), np.isnan(y), err_msg=col)
        ok = ~np.isnan(x)
        np.testing.assert_allclose(
            x[ok], y[ok], rtol=0, atol=atol, err_msg=col
        )


#: The paper arm's URDF, which urdf_study copies and edits.
PAPER_URDF = find_robot("paper_2dof").urdf
#: A one-triangle mesh, enough for a URDF to name an existing file.
TRIANGLE_STL = b"""solid tip
facet normal 0 0 1
outer loop
vertex 0 0 0
vertex 0.01 0 0
vertex 0 0.01 0
endloop
endfacet
endsolid tip
"""


def urdf_study(urdf, *, mass=1.0, mesh=False, **kwargs):
    """A small study of a copy of the paper's arm written at ``urdf``.

    Args:
        urdf: Where the URDF is written (its folder is created).
        mass: Link 2's mass [kg] (1.0 in the paper's arm).
        mesh: Give link 2 a visual mesh, ``package://<folder>/meshes/
            tip.stl``, found through ``package_dirs`` (the folder's
            parent), and write that mesh.
        **kwargs: Overrides of the Study's arguments.
    """
    urdf = Path(urdf)
    urdf.parent.mkdir(parents=True, exist_ok=True)
    text = PAPER_URDF.read_text()
    old = '<mass value="1.0"/>\n      <inertia ixx="0.08390876188872992"'
    assert text.count(old) == 1
    text = text.replace(old, old.replace("1.0", repr(float(mass))))
    options = {}
    if mesh:
        (urdf.parent / "meshes").mkdir(exist_ok=True)
        (urdf.parent / "meshes" / "tip.stl").write_bytes(TRIANGLE_STL)
        name = f"package://{urdf.parent.name}/meshes/tip.stl"
        visual = (
            f'<visual><geometry><mesh filename="{name}"/></geometry>'
            "</visual>\n  </link>\n\n  <!-- Transmission rotor"
        )
        text = text.replace("</link>\n\n  <!-- Transmission rotor", visual)
        assert name in text
        options = {"package_dirs": [str(urdf.parent.parent)]}
    urdf.write_text(text)
    args = dict(
        robot=str(urdf),
        robot_options=options,
        controllers={"idc": {"Kp": 50.0, "Kd": 25.0}},
        factors=(Factor("gain.Kp", values=(40.0, 80.0)),),
        trajectory={"kind": "paper"},
        t_final=0.2,
        dt=1e-3,
        seeds=2,
        seed=5,
    )
    return Study(**{**args, **kwargs})
