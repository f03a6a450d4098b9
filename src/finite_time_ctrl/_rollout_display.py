"""A rollout in a notebook: the HTML of ``Rollout._repr_html_``.

One block: what ran (robot, controller and its gains, horizon, engine),
how it ended (status and message), a table of per-joint figures, and a
small plot of |e| per joint on a log axis. Every string from the rollout
is HTML-escaped (a controller's repr or a message may hold anything), and
the plot is an embedded PNG, so the block needs no script and no file.
"""

from __future__ import annotations

import base64
import html
import io
import math

import numpy as np

#: Most points per curve in the small plot (the transient stays visible).
_PLOT_POINTS = 1500


def rollout_html(rollout) -> str:
    """Return the HTML block that shows ``rollout`` in a notebook."""
    from .metrics import joint_metrics

    s = rollout.settings
    esc = html.escape
    ok = rollout.success
    colour = "#1a7f37" if ok else "#cf222e"
    status = "success" if ok else f"failed (status {rollout.status})"
    n = len(rollout)
    horizon = (
        f"t = {rollout.t[0]:g} &ndash; {rollout.t[-1]:g} s, "
        f"dt = {s.get('dt')} s, {n} samples"
        if n
        else "no samples"
    )
    rows = _joint_rows(rollout, joint_metrics(rollout) if n else [])
    plot = _error_plot(rollout) if n else ""
    return (
        "<div class='ftc-rollout' style='font: 13px/1.45 sans-serif'>"
        f"<b>Rollout</b> of <b>{esc(rollout.controller_name or '?')}</b> "
        f"on <b>{esc(str(s.get('robot') or '?'))}</b> "
        f"<span style='color:{colour}; font-weight:bold'>{status}</span>"
        f"<br>{horizon}; engine {esc(str(rollout.engine))}"
        f"<br><span style='color:{colour}'>{esc(rollout.message)}</span>"
        f"<br><code style='font-size:11px'>"
        f"{esc(str(s.get('controller_repr') or ''))}</code>"
        "<div style='display:flex; gap:16px; align-items:flex-start; "
        "flex-wrap:wrap; margin-top:6px'>"
        f"{rows}{plot}</div></div>"
    )


def _joint_rows(rollout, figures) -> str:
    esc = html.escape
    names = list(rollout.settings.get("joint_names") or [])
    saturated = any(f.saturation_fraction is not None for f in figures)
    head = [
        "joint",
        "final |e| [rad]",
        "RMS e [rad]",
        "settles to 1e-3 [s]",
        "peak |&tau;| [N m]",
    ]
    if saturated:
        head.append("clipped")
    pad = "padding:1px 8px"
    cells = "".join(f"<th style='{pad}'>{h}</th>" for h in head)
    body = []
    for j, f in enumerate(figures):
        name = names[j] if j < len(names) else f"v{j}"
        settle = f.settling_time.get("1e-3", math.nan)
        row = [
            esc(str(name)),
            f"{f.final_abs_e:.3g}",
            f"{f.rms_e:.3g}",
            "not settled" if math.isnan(settle) else f"{settle:.4g}",
            f"{f.peak_abs_tau:.4g}",
        ]
        if saturated:
            row.append(f"{100 * (f.saturation_fraction or 0.0):.1f} %")
        body.append(
            "<tr>"
            + "".join(f"<td style='{pad}'>{c}</td>" for c in row)
            + "</tr>"
        )
    return (
        "<table style='border-collapse:collapse; font-size:12px'>"
        f"<thead><tr>{cells}</tr></thead><tbody>{''.join(body)}</tbody>"
        "</table>"
    )


def _error_plot(rollout) -> str:
    from .tracking_figures import ERROR_FLOOR, new_figure

    every = max(1, len(rollout) // _PLOT_POINTS)
    t = rollout.t[::every]
    e = np.maximum(np.abs(rollout.e[::every]), ERROR_FLOOR)
    fig = new_figure(figsize=(3.6, 1.9), dpi=100)
    ax = fig.subplots()
    for j in range(e.shape[1]):
        ax.plot(t, e[:, j], lw=0.9, color=f"C{j % 10}")
    ax.set_yscale("log")
    ax.set_xlabel("t [s]", fontsize=8)
    ax.set_ylabel("|e| per joint", fontsize=8)
    ax.tick_params(labelsize=7)
    ax.grid(True, alpha=0.3)
    fig.tight_layout(pad=0.3)
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    data = base64.b64encode(buf.getvalue()).decode("ascii")
    return (
        f"<img alt='|e| per joint over time' "
        f"src='data:image/png;base64,{data}'>"
    )
