"""The one figure style of ergimit: call `use_style()` before plotting and `savefig(fig, path)` to write it.

    from ergimit.figures.style import use_style, savefig, COLORS
    plt = use_style()
    fig, ax = plt.subplots()
    ...
    savefig(fig, "results/figures/fig2")     # writes fig2.png and fig2.pdf, closes the figure

`savefig` renders with the Agg backend (the PDF keeps the layout computed for the PNG) and strips the
software and date stamps, so the same figure always gives the same bytes (PNG and PDF), and writes
atomically (a partial file never looks complete).
"""

from __future__ import annotations

import io
from pathlib import Path

STYLE = Path(__file__).with_name("ergimit.mplstyle")
FORMATS = ("png", "pdf")
METADATA = {"png": {"Software": None}, "pdf": {"Creator": None, "Producer": None, "CreationDate": None}}

# colours of the study's groups (demonstrations, the definitions, the success set)
COLORS = {"demo_pos": "#2A6FBB", "demo_neg": "#C0392B", "demos": "0.35", "posonly": "#E07B00",
          "negonly": "#7B4FA0", "posneg": "#C9A200", "expert": "#1B7F3B", "success": "#2E9E44"}


def use_style():
    """Select the Agg backend and the ergimit style; returns matplotlib.pyplot."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.style.use(str(STYLE))
    return plt


def savefig(fig, path: str | Path, formats=FORMATS) -> list[Path]:
    """Write `fig` as <path>.png and <path>.pdf (a .png/.pdf suffix of `path` is replaced), then close it."""
    import matplotlib.pyplot as plt

    stem = Path(path)
    if stem.suffix in tuple(f".{f}" for f in FORMATS):
        stem = stem.with_suffix("")
    written = []
    for i, fmt in enumerate(formats):
        if i == 1 and fig.get_layout_engine() is not None:
            fig.set_layout_engine("none")  # keep the layout the first format computed: the same page, half the cost
        buf = io.BytesIO()
        fig.savefig(buf, format=fmt, metadata=METADATA.get(fmt))
        target = stem.with_name(f"{stem.name}.{fmt}")
        target.parent.mkdir(parents=True, exist_ok=True)
        tmp = target.with_name(f".{target.name}.tmp")
        tmp.write_bytes(buf.getvalue())
        tmp.replace(target)
        written.append(target)
    plt.close(fig)
    return written
