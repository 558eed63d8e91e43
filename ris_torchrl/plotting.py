"""Matplotlib figures: UAV trajectories over the device and RIS positions, convergence curves."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import torch

from .envs.config import SystemConfig


def plot_trajectory(
    path: torch.Tensor,
    devices: torch.Tensor,
    config: SystemConfig,
    file: str | Path,
    title: str = "UAV trajectory",
    uploads: torch.Tensor | None = None,
    ris: torch.Tensor | None = None,
) -> Path:
    """Save the UAV path (T + 1, 2) over the devices (N, 2) and the RISs (``ris`` (R, 3), default
    the config's); marks uploads (T,)."""
    marks = None if uploads is None else {"UAV": uploads}
    return plot_trajectories({"UAV": path}, devices, config, file, title, marks, ris=ris)


def plot_trajectories(
    paths: dict[str, torch.Tensor],
    devices: torch.Tensor,
    config: SystemConfig,
    file: str | Path,
    title: str = "UAV trajectories",
    uploads: dict[str, torch.Tensor] | None = None,
    pdf: bool = False,
    ris: torch.Tensor | None = None,
) -> Path:
    """Save named UAV paths (T + 1, 2) in m over the devices (N, 2) and the RISs (``ris`` (R, 3),
    default the config's), each path's uploads (T,) marked where given; ``pdf`` also writes the
    figure as PDF."""
    fig, ax = plt.subplots(figsize=(5, 5))
    devices = devices.cpu()
    for (name, path), color in zip(paths.items(), plt.rcParams["axes.prop_cycle"].by_key()["color"]):
        path = torch.as_tensor(path).cpu()
        ax.plot(path[:, 0], path[:, 1], "-", color=color, lw=1.2, label=name)
        ax.plot(*path[0], "o", color=color, ms=7)
        if uploads is not None and name in uploads:
            done = path[1:][torch.as_tensor(uploads[name]).cpu().bool()]
            ax.plot(done[:, 0], done[:, 1], ".", color=color, ms=8, mec="tab:green", mew=1.5)
    ax.scatter(devices[:, 0], devices[:, 1], marker="^", color="tab:red", s=60, label="IoTD", zorder=3)
    for n, (x, y) in enumerate(devices.tolist()):
        ax.annotate(str(n), (x, y), textcoords="offset points", xytext=(4, 4), fontsize=8)
    ris = torch.tensor(config.ris_positions) if ris is None else ris.cpu()
    ax.scatter(ris[:, 0], ris[:, 1], marker="s", color="black", s=70, label="RIS", zorder=3)
    ax.set(xlim=(0, config.x_max), ylim=(0, config.y_max), xlabel="x (m)", ylabel="y (m)", title=title, aspect="equal")
    ax.legend(loc="best", fontsize=8, framealpha=0.8)
    return save_figure(fig, file, pdf)


def plot_curves(
    x, curves: dict[str, list[float]], file: str | Path, xlabel: str = "generation", levels: dict | None = None
) -> Path:
    """Save one panel per named curve against ``x``; ``levels`` (name -> one value per panel, e.g.
    Greedy's return, AoI and energy) are drawn as dashed horizontal lines."""
    fig, axes = plt.subplots(1, len(curves), figsize=(4.2 * len(curves), 3.4), squeeze=False)
    for panel, (ax, (name, values)) in enumerate(zip(axes[0], curves.items())):
        ax.plot(x, values, "-", lw=1.4, label="this run")
        for index, (level, per_panel) in enumerate((levels or {}).items()):
            ax.axhline(per_panel[panel], ls="--", lw=1.1, color=f"C{index + 1}", label=level)
        ax.set(xlabel=xlabel, ylabel=name)
        ax.grid(alpha=0.3)
    if levels:
        axes[0][0].legend(fontsize=8)
    return save_figure(fig, file)


def save_figure(fig, file: str | Path, pdf: bool = False) -> Path:
    """Save ``fig`` as PNG at ``file`` (and as PDF beside it if ``pdf``) and close it."""
    file = Path(file)
    file.parent.mkdir(parents=True, exist_ok=True)
    if fig.get_layout_engine() is None:  # a figure with its own layout (constrained) keeps it
        fig.tight_layout()
    fig.savefig(file, dpi=100)
    if pdf:
        fig.savefig(file.with_suffix(".pdf"))
    plt.close(fig)
    return file
