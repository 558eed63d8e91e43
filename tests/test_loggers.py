"""ris-train's loggers: each backend gets its settings and writes under the run directory."""

import pytest

from ris_torchrl.run_directory import make_logger
from ris_torchrl.schemas import LoggerSettings


def config(backend, **settings):
    return LoggerSettings(backend=backend, project="ris-test", **settings)


def test_wandb_logger_gets_project_and_mode(tmp_path, monkeypatch):
    pytest.importorskip("wandb")
    monkeypatch.setenv("WANDB_SILENT", "true")
    logger = make_logger(config("wandb", mode="offline"), "ipdqn", tmp_path)
    try:
        logger.log_metrics({"eval_aoi": 12.5}, step=1)
        run = logger.experiment
        assert run.project == "ris-test"
        assert run.settings.mode == "offline"
    finally:
        logger.experiment.finish()
    assert list((tmp_path / "logs").rglob("*.wandb")), "no W&B run file under the run directory"


def test_csv_logger_writes_under_the_run_directory(tmp_path):
    logger = make_logger(config("csv"), "ipdqn", tmp_path)
    logger.log_metrics({"eval_aoi": 12.5, "loss_value": 0.25}, step=3)
    files = {path.name for path in (tmp_path / "logs").rglob("*.csv")}
    assert {"eval_aoi.csv", "loss_value.csv"} <= files
