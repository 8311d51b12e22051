"""What every app's run plots share: a time-series panel and saving a figure (headless Agg)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def save(fig, path: Path) -> Path:
    """Lay out, write at 110 dpi, close; returns ``path``."""
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def panel(ax, t, series, ylabel: str, legend_size: int = 8) -> None:
    """Plot ``series`` (``(y, label, style)`` tuples) against ``t`` with a grid, and a legend
    when there is more than one."""
    for y, label, style in series:
        ax.plot(t, y, style, lw=0.8, label=label)
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    if len(series) > 1:
        ax.legend(fontsize=legend_size, loc="best")
