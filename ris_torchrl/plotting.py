"""Matplotlib figures: UAV trajectories over the device and RIS positions, convergence curves."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import torch  # noqa: E402

from .envs.config import SystemConfig  # noqa: E402


def plot_trajectory(path: torch.Tensor, devices: torch.Tensor, config: SystemConfig, file: str | Path,
                    title: str = "UAV trajectory", uploads: torch.Tensor | None = None) -> Path:
    """Save the UAV path (T + 1, 2) over the devices (N, 2) and RIS positions; marks uploads (T,)."""
    fig, ax = plt.subplots(figsize=(5, 5))
    path, devices = path.cpu(), devices.cpu()
    ax.plot(path[:, 0], path[:, 1], "-", color="tab:blue", lw=1.2, label="UAV")
    ax.plot(*path[0], "o", color="tab:blue", ms=7, label="start")
    if uploads is not None:
        done = path[1:][uploads.cpu().bool()]
        ax.plot(done[:, 0], done[:, 1], ".", color="tab:green", ms=8, label="upload")
    ax.scatter(devices[:, 0], devices[:, 1], marker="^", color="tab:red", s=60, label="IoTD", zorder=3)
    for n, (x, y) in enumerate(devices.tolist()):
        ax.annotate(str(n), (x, y), textcoords="offset points", xytext=(4, 4), fontsize=8)
    ris = torch.tensor(config.ris_positions)
    ax.scatter(ris[:, 0], ris[:, 1], marker="s", color="black", s=70, label="RIS", zorder=3)
    ax.set(xlim=(0, config.x_max), ylim=(0, config.y_max), xlabel="x (m)", ylabel="y (m)", title=title,
           aspect="equal")
    ax.legend(loc="upper left", fontsize=8, framealpha=0.8)
    return _save(fig, file)


def plot_curves(x, curves: dict[str, list[float]], file: str | Path, xlabel: str = "generation") -> Path:
    """Save one panel per named curve against ``x``."""
    fig, axes = plt.subplots(1, len(curves), figsize=(4.2 * len(curves), 3.4), squeeze=False)
    for ax, (name, values) in zip(axes[0], curves.items()):
        ax.plot(x, values, "-", lw=1.4)
        ax.set(xlabel=xlabel, ylabel=name)
        ax.grid(alpha=0.3)
    return _save(fig, file)


def _save(fig, file) -> Path:
    file = Path(file)
    file.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(file, dpi=110)
    plt.close(fig)
    return file
