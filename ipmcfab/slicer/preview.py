"""A picture of the toolpaths that a person can check at a glance (``slice --preview``).

A few layers side by side (first, two in between, last): outer loops, inner loops, gap fill and
infill in different colours, travel dashed, lifted travel dotted.
"""

from __future__ import annotations

import io
from collections.abc import Sequence

import numpy as np

from ipmcfab.slicer.paths import LayerPaths

__all__ = ["preview_png", "preview_layers", "ROLE_COLOURS", "MASK_COLOUR"]

ROLE_COLOURS = {
    "external_perimeter": "#1f4e9c",
    "perimeter": "#5b9bd5",
    "gap_fill": "#2ca02c",
    "solid_infill": "#e07b00",
    "infill": "#f2b35e",
}


def preview_layers(count: int, n_layers: int) -> list[int]:
    """Indices of ``count`` layers spread from first to last of ``n_layers``."""
    if n_layers <= 0:
        return []
    return sorted({int(round(v)) for v in np.linspace(0, n_layers - 1, min(count, n_layers))})


#: Colour of the mask tool's (T1) beads in a two-tool preview, every role alike.
MASK_COLOUR = "#d62728"


def preview_png(
    layers: Sequence[LayerPaths],
    title: str,
    count: int = 4,
    tools: Sequence[Sequence[int]] | None = None,
) -> bytes:
    """Render ``count`` layers of ``layers`` as one PNG; returns the file's bytes.

    tools : per layer, the tool of each path (two-tool prints): T0's beads keep the role
    colours, T1's (the mask) are drawn in :data:`MASK_COLOUR`.
    """
    # matplotlib takes a third of a second to import: only a slice that asks for a picture
    # should pay for it.
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection

    chosen = preview_layers(count, len(layers))
    fig, axes = plt.subplots(1, max(1, len(chosen)), figsize=(4.2 * max(1, len(chosen)), 4.6))
    axes = np.atleast_1d(axes)
    for ax, index in zip(axes, chosen, strict=False):
        layer = layers[index]
        of = list(tools[index]) if tools is not None else [0] * len(layer.paths)
        groups = [(0, role, colour) for role, colour in ROLE_COLOURS.items()]
        if tools is not None:
            groups += [(1, role, MASK_COLOUR) for role in ROLE_COLOURS]
        for tool, role, colour in groups:
            mine = [p for p, t in zip(layer.paths, of, strict=True) if p.role == role and t == tool]
            segs = [np.stack([p.points[:-1], p.points[1:]], axis=1) for p in mine]
            if segs:
                widths = np.concatenate([p.widths for p in mine])
                ax.add_collection(
                    LineCollection(
                        list(np.concatenate(segs)),
                        colors=colour,
                        linewidths=0.4 + widths,
                        label=role,
                    )
                )
        # One collection per line style: hundreds of separate lines cost a fifth of the time.
        for lifted, style in ((False, "--"), (True, ":")):
            routes = [
                route
                for route, hop in zip(layer.travels, layer.hops, strict=True)
                if hop == lifted and len(route) > 1
            ]
            if routes:
                ax.add_collection(
                    LineCollection(routes, colors="0.45", linewidths=0.5, linestyles=style)
                )
        ax.autoscale()
        ax.set_aspect("equal")
        ax.set_title(f"layer {index + 1}/{len(layers)}, z = {layer.top_z_mm:.2f} mm", fontsize=9)
        ax.set_xlabel("x (mm)")
        ax.set_ylabel("y (mm)")
    handles = [
        plt.Line2D([], [], color=c, lw=2, label=r.replace("_", " "))
        for r, c in ROLE_COLOURS.items()
    ]
    if tools is not None:
        handles.append(plt.Line2D([], [], color=MASK_COLOUR, lw=2, label="mask (T1)"))
    handles.append(plt.Line2D([], [], color="0.45", lw=1, ls="--", label="travel"))
    handles.append(plt.Line2D([], [], color="0.45", lw=1, ls=":", label="lifted travel"))
    fig.legend(handles=handles, loc="lower center", ncol=len(handles), fontsize=8, frameon=False)
    fig.suptitle(title, fontsize=10)
    # Fixed margins: tight_layout measured every tick label and took a third of the time.
    fig.subplots_adjust(left=0.06, right=0.99, bottom=0.2, top=0.86, wspace=0.3)
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=110)
    plt.close(fig)
    return buffer.getvalue()
