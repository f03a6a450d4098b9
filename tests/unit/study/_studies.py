"""Small studies shared by the study tests (paper arm: a mimic joint)."""

from __future__ import annotations

import numpy as np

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
    of order 1e-3..1e3) is the bound issue 13 sets, slack enough for a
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
