"""Runs the P-DQN tutorial in a short form so that it cannot rot."""

import math
import runpy
from pathlib import Path

TUTORIAL = Path(__file__).parents[1] / "docs" / "tutorials" / "pdqn_custom_env.py"


def test_tutorial_runs():
    tutorial = runpy.run_path(str(TUTORIAL))
    result = tutorial["main"](320, learning_starts=160, updates_per_batch=4, eval_episodes=1)
    assert result["updates"] == 6 * 4  # batches 5 to 10 of 32 frames, once 160 are stored
    assert math.isfinite(result["eval_return"])
