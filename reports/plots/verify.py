"""Plot of decision verification (docs/methods.md 11): the trade-off between exceedance risk and lost opportunity."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from wxops.reports.style import PALETTE, add_caption, new_figure, styled

__all__ = ["tradeoff_figure"]


def tradeoff_figure(verification, caption: str = "") -> Figure:
    """``exceed_rate`` (GO into an exceedance) against ``lost_rate`` (NO-GO on a safe window) per swept value.

    ``verification`` is a :class:`wxops.activities.verify.Verification`; points with an
    undefined rate (no GO, or no safe window) are left out; the operation's own setting is marked.
    """
    c = verification.curve
    name = verification.swept
    x = c["lost_rate"].to_numpy(dtype=float)
    y = c["exceed_rate"].to_numpy(dtype=float)
    ok = np.isfinite(x) & np.isfinite(y)
    with styled():
        fig, ax = new_figure(1, 1, height_in=3.6)
        ax.plot(
            100 * x[ok], 100 * y[ok], "-o", color=PALETTE[0], ms=3.5, lw=1.2, label=f"swept {name}"
        )
        for xi, yi, v in zip(x[ok], y[ok], c[name].to_numpy()[ok]):
            ax.annotate(
                f"{v:g}",
                (100 * xi, 100 * yi),
                textcoords="offset points",
                xytext=(4, 3),
                fontsize=7,
            )
        if verification.exceed_rate is not None and verification.lost_rate is not None:
            ax.plot(
                [100 * verification.lost_rate],
                [100 * verification.exceed_rate],
                "s",
                color=PALETTE[1],
                ms=7,
                label="operation as configured",
            )
        ax.set_xlabel("lost opportunity: NO-GO on a safe window [% of safe windows]")
        ax.set_ylabel("risk: GO into an exceedance [% of GO]")
        ax.set_xlim(left=0)
        ax.set_ylim(bottom=0)
        ax.legend(loc="upper right", fontsize=8)
        add_caption(
            fig,
            caption
            or f"{verification.operation}: {verification.n_issues} archived issues, "
            f"rule {verification.rule}, T_R {verification.t_r_h:g} h",
        )
    return fig
