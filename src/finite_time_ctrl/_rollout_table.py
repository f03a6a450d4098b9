"""A rollout as a tidy table: one row per sample and joint (pandas).

The long layout is the one pandas, seaborn and SQL group and plot
without reshaping: ``df[df.joint == "joint2"].plot(x="t", y="e")``, or
``df.groupby("joint").e.agg(...)``; several rollouts stack with
``pandas.concat(..., keys=...)``. pandas is already a dependency (the
study tables); xarray would name the (time, joint) axes just as well but
would add a dependency for what a tidy frame and ``pivot`` already do.
"""

from __future__ import annotations

import numpy as np

#: Units of the columns (a prismatic joint's are m, m/s, m/s^2 and N).
UNITS = {
    "t": "s",
    "q": "rad",
    "q_d": "rad",
    "v": "rad/s",
    "v_d": "rad/s",
    "a_d": "rad/s^2",
    "tau": "N m",
    "e": "rad",
    "de": "rad/s",
    "saturated": "1",
}


def rollout_dataframe(rollout):
    """Return the tidy table of ``rollout`` (see ``Rollout.to_dataframe``)."""
    import pandas as pd

    n, nv = rollout.tau.shape
    names = list(rollout.settings.get("joint_names") or [])[:nv]
    names += [f"v{j}" for j in range(len(names), nv)]
    columns = {
        "t": np.repeat(rollout.t, nv),
        "joint": pd.Categorical(np.tile(names, n), categories=names),
    }
    euclidean = rollout.q.shape[1] == nv
    arrays = ["q", "q_d"] if euclidean else []
    arrays += ["v", "v_d", "a_d", "tau", "e", "de"]
    for name in arrays:
        columns[name] = np.asarray(getattr(rollout, name)).reshape(-1)
    if rollout.saturated is not None:
        columns["saturated"] = rollout.saturated.reshape(-1)
    df = pd.DataFrame(columns)
    df.attrs["units"] = {k: UNITS[k] for k in df.columns if k in UNITS}
    df.attrs["controller"] = rollout.controller_name
    df.attrs["robot"] = rollout.settings.get("robot")
    df.attrs["success"] = bool(rollout.success)
    if not euclidean:
        df.attrs["note"] = (
            "q and q_d are left out: the configuration has nq="
            f"{rollout.q.shape[1]} entries for nv={nv} joints (continuous "
            "joints store cos and sin); e is the error on the joints"
        )
    return df
