"""Figure output shared by the commands (``--plot OUT.png``): checks first, writes atomically."""

from __future__ import annotations

from pathlib import Path

from wrprofile.errors import SetupError


def check_plot_target(path, n_points: int, what: str = "lateral shifts") -> None:
    """Refuse a ``--plot`` target matplotlib cannot write, before any computation."""
    from matplotlib.figure import Figure

    fmt = Path(path).suffix.lstrip(".").lower()
    formats = Figure().canvas.get_supported_filetypes()
    if fmt not in formats:
        raise SetupError(f"--plot {path}: unknown figure format {fmt!r}; use one of {', '.join(sorted(formats))}")
    if n_points < 3:
        raise SetupError(f"--plot needs at least 3 {what}, got {n_points}")


def save_figure(fig, path) -> None:
    """Render ``fig`` and write it atomically (format from the extension), then close it."""
    import io

    import matplotlib.pyplot as plt

    from wrprofile._atomic import atomic_write_bytes

    buf = io.BytesIO()
    fmt = Path(path).suffix.lstrip(".").lower() or "png"
    fig.savefig(buf, format=fmt, dpi=110)
    plt.close(fig)
    atomic_write_bytes(path, buf.getvalue())


def use_agg() -> None:
    """No screen needed: the commands only write files."""
    import matplotlib

    matplotlib.use("Agg")
