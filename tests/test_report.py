"""ris-report on synthetic sweep directories: grouping, means, 95 % CIs, missing runs, figures."""

import csv
import json
import math
import subprocess
import sys

import pytest
import yaml
from omegaconf import OmegaConf
from scipy import stats

from ris_torchrl.report import expected_runs, main, report, summarize

AOI = {("b", 0): 10.0, ("b", 1): 14.0, ("a", 0): 30.0, ("a", 1): 33.0, ("a", 2): 39.0}


def write_sweep(root, aoi=AOI, incomplete=("b", 2), **report):
    """A sweep of algo b,a x seed range(3) with the runs of ``aoi`` finished and one started."""
    root.mkdir(parents=True, exist_ok=True)
    multirun = {
        "report": {"figures": ["bars", "convergence"], "x": "algo.name", **report},
        "hydra": {
            "sweeper": {"params": {"algo": "b,a", "seed": "range(3)"}},
            "overrides": {"task": ["+experiment=compare", "trainer.generations=10"]},
        },
    }
    (root / "multirun.yaml").write_text(yaml.safe_dump(multirun))
    for (algo, seed), value in aoi.items():
        run = write_run(root, algo, seed)
        (run / "summary.json").write_text(
            json.dumps(
                {"algo": algo, "aoi": value, "energy_per_slot": 100 + seed, "upload_rate": 0.1, "return": -value}
            )
        )
        rows = ["generation,eval_return,eval_aoi,eval_energy_per_slot,mean_fitness"]
        rows += [f"{g},{-value * g / 10},{value + 10 - g},{100 + g},-1" for g in (5, 10)]
        rows += ["11,,,,-1"]  # a generation without evaluation
        (run / "metrics.csv").write_text("\n".join(rows) + "\n")
    write_run(root, *incomplete)  # started, no summary.json yet
    return root


def write_run(root, algo, seed):
    run = root / f"algo={algo},seed={seed}"
    (run / ".hydra").mkdir(parents=True)
    (run / ".hydra" / "overrides.yaml").write_text(
        yaml.safe_dump([f"algo={algo}", f"seed={seed}", "+experiment=compare", "trainer.generations=10"])
    )
    (run / "config.yaml").write_text(yaml.safe_dump({"algo": {"name": algo}, "seed": seed}))
    return run


def test_summarize_ci_by_hand():
    out = summarize([30.0, 33.0, 39.0])  # mean 34, s^2 = (16 + 1 + 25) / 2 = 21
    assert out["mean"] == pytest.approx(34.0)
    assert out["std"] == pytest.approx(math.sqrt(21.0))
    assert out["ci95"] == pytest.approx(4.302653 * math.sqrt(21.0 / 3), rel=1e-5)  # t_{0.975, 2} from tables
    assert math.isnan(summarize([1.0])["ci95"])


def test_expected_runs_expand_params_and_task_overrides(tmp_path):
    runs = expected_runs(write_sweep(tmp_path))
    assert len(runs) == 6
    assert {(r["algo"], r["seed"]) for r in runs} == {(a, str(s)) for a in "ab" for s in range(3)}
    assert all(r["trainer.generations"] == "10" for r in runs)


def test_a_run_asked_with_an_interpolated_override_is_found_finished(tmp_path):
    """A task override that names another setting (``algo.init_from=/runs/s${seed}``, one source run
    per seed) is the run's own text, not the sweep config's value of ``seed``."""
    root = write_sweep(tmp_path)
    multirun = yaml.safe_load((root / "multirun.yaml").read_text())
    multirun["seed"] = 0  # the composed config's own seed, which the task override must not be resolved with
    multirun["hydra"]["overrides"]["task"].append("algo.init_from=/runs/s${seed}")
    (root / "multirun.yaml").write_text(yaml.safe_dump(multirun))
    for run in root.glob("algo=*"):
        overrides = yaml.safe_load((run / ".hydra" / "overrides.yaml").read_text())
        written = "algo.init_from=/runs/s$\\{seed\\}"  # as Hydra writes the run's own overrides
        (run / ".hydra" / "overrides.yaml").write_text(yaml.safe_dump([*overrides, written]))
    rows = report([root], tmp_path / "out")
    assert sum(row["n"] for row in rows) == 5
    assert "5 of 6 runs finished" in (tmp_path / "out" / "results.md").read_text()


def test_report_table_ci_and_missing(tmp_path):
    rows = report([write_sweep(tmp_path / "sweep")], tmp_path / "out")
    assert [row["algo.name"] for row in rows] == ["b", "a"]  # the sweep's order, not alphabetical
    b, a = rows
    assert (a["n"], b["n"]) == (3, 2)
    assert a["aoi_mean"] == pytest.approx(34.0)
    assert a["aoi_ci95"] == pytest.approx(4.302653 * math.sqrt(21.0 / 3), rel=1e-5)  # t_{0.975, 2}
    assert b["aoi_ci95"] == pytest.approx(12.706205 * math.sqrt(8.0 / 2), rel=1e-5)  # t_{0.975, 1}
    assert b["energy_per_slot_mean"] == pytest.approx(100.5)
    markdown = (tmp_path / "out" / "results.md").read_text()
    assert "5 of 6 runs finished" in markdown
    assert "algo=b seed=2 +experiment=compare trainer.generations=10" in markdown
    assert "34.00 ± " in markdown
    for name in ("bars.png", "bars.pdf", "convergence.png", "convergence.pdf", "results.csv"):
        assert (tmp_path / "out" / name).stat().st_size > 0
    # the return read off the curves at generation 10, -AoI there: a (-30, -33, -39) then b (-10, -14)
    convergence = (tmp_path / "out" / "convergence.md").read_text().splitlines()
    assert convergence[0] == "| algo.name | seeds | return at generation 10 |"
    assert convergence[2:4] == ["| b | 2 | -12 ± 25 |", "| a | 3 | -34 ± 11 |"]


def test_report_combines_sweeps_and_cli(tmp_path, capsys):
    first = write_sweep(tmp_path / "first")
    second = write_sweep(tmp_path / "second", aoi={("b", 2): 12.0}, incomplete=("a", 0))
    main([str(first), str(second), "--out", str(tmp_path / "out")])
    assert "6 of 6 runs finished" in capsys.readouterr().out  # b, seed 2 is in the second part
    assert "Missing runs" not in (tmp_path / "out" / "results.md").read_text()
    rows = list((tmp_path / "out" / "results.csv").read_text().splitlines())
    assert rows[0].startswith("algo.name,algo.label,n,")  # the label: the name, these configs have none
    assert rows[1].startswith("b,b,3,12.0,")  # b: seeds 0, 1 (first sweep) and 2 (second)


def test_report_writes_each_seed_and_welch_tests_against_the_reference(tmp_path):
    sweep = write_sweep(tmp_path / "sweep", reference={"algo.name": "b"})
    summary = sweep / "algo=a,seed=0" / "summary.json"
    summary.write_text(json.dumps({**json.loads(summary.read_text()), "commit": "abc1234", "date": "2026-12-01"}))
    report([sweep], tmp_path / "out")
    seeds = (tmp_path / "out" / "seeds.csv").read_text().splitlines()
    assert seeds[0] == "algo.name,seed,aoi,energy_per_slot,upload_rate,return,commit,date,directory"
    assert [row.split(",")[:3] for row in seeds[1:]] == [
        ["b", "0", "10.0"],
        ["b", "1", "14.0"],
        ["a", "0", "30.0"],
        ["a", "1", "33.0"],
        ["a", "2", "39.0"],
    ]
    assert seeds[3].split(",")[6:8] == ["abc1234", "2026-12-01"]
    assert seeds[1].split(",")[6] == "unknown"  # a run written before summaries named their commit
    for table in ("results.md", "tests.md", "convergence.md"):  # every table names where its runs come from
        assert "at commits abc1234, unknown." in (tmp_path / "out" / table).read_text(), table
    rows = list(csv.DictReader((tmp_path / "out" / "tests.csv").open()))
    assert {(row["algo.name"], row["metric"]) for row in rows} == {
        ("a", m) for m in ("aoi", "energy_per_slot", "upload_rate", "return")
    }
    aoi = next(row for row in rows if row["metric"] == "aoi")
    # a (30, 33, 39) against b (10, 14): difference 22, variances of the means 21/3 and 8/2
    se, df = math.sqrt(7 + 4), (7 + 4) ** 2 / (7**2 / 2 + 4**2 / 1)
    assert float(aoi["diff"]) == pytest.approx(22.0)
    assert float(aoi["df"]) == pytest.approx(df)
    half = float(aoi["high"]) - 22.0
    assert half == pytest.approx(22.0 - float(aoi["low"]))
    assert half / se == pytest.approx(3.1824, rel=0.02)  # t_{0.975} at about 3 degrees of freedom, from tables
    assert float(aoi["p"]) == pytest.approx(stats.ttest_ind([30, 33, 39], [10, 14], equal_var=False).pvalue)
    assert "| a | aoi | +22.00 |" in (tmp_path / "out" / "tests.md").read_text()


def test_every_group_is_tested_against_the_reference_not_only_the_first(tmp_path):
    aoi = {**AOI, ("c", 0): 20.0, ("c", 1): 22.0}
    sweep = write_sweep(tmp_path / "sweep", aoi=aoi, reference={"algo.name": "b"})
    report([sweep], tmp_path / "out")
    rows = list(csv.DictReader((tmp_path / "out" / "tests.csv").open()))
    assert sorted({row["algo.name"] for row in rows}) == ["a", "c"]
    assert all(row["reference"] == "b" for row in rows)


def test_a_run_directory_joins_a_report_as_the_run_another_experiment_asked_for(tmp_path):
    """The same settings asked by two experiments are one run: a run of another sweep, given by
    its directory, fills the run the first sweep lacks, and counts once."""
    first = write_sweep(tmp_path / "first")  # b, seed 2 started only
    other = write_sweep(tmp_path / "other", aoi={("b", 2): 12.0}, incomplete=("a", 0))
    for overrides in (other / "algo=b,seed=2" / ".hydra" / "overrides.yaml",):
        overrides.write_text(overrides.read_text().replace("+experiment=compare", "+experiment=beat_greedy"))
    rows = report([first, other / "algo=b,seed=2"], tmp_path / "out")
    assert "6 of 6 runs finished" in (tmp_path / "out" / "results.md").read_text()
    assert [(row["algo.name"], row["n"]) for row in rows] == [("b", 3), ("a", 3)]


def test_a_sweep_of_another_method_at_the_same_seed_asks_for_runs_of_its_own(tmp_path):
    """Two sweeps of one experiment, the first over ``seed`` (its method from the experiment),
    the second ``algo=c seed=0 threads=1``: three runs asked, three finished (the second's run is
    not the first's seed 0, which sets fewer keys), each in its own row."""

    def sweep(root, params, task, runs):
        root.mkdir()
        multirun = {"report": {"x": "algo.name"}, "hydra": {"sweeper": {"params": params}, "overrides": {"task": task}}}
        (root / "multirun.yaml").write_text(yaml.safe_dump(multirun))
        for name, overrides, algo in runs:
            run = root / name
            (run / ".hydra").mkdir(parents=True)
            (run / ".hydra" / "overrides.yaml").write_text(yaml.safe_dump(overrides))
            (run / "config.yaml").write_text(yaml.safe_dump({"algo": {"name": algo}, "seed": 0}))
            summary = {"algo": algo, "aoi": 10.0, "energy_per_slot": 100.0, "upload_rate": 0.1, "return": -10.0}
            (run / "summary.json").write_text(json.dumps(summary))
        return root

    seeds = sweep(
        tmp_path / "seeds",
        {"seed": "range(2)"},
        ["+experiment=gap"],
        [(f"seed={s}", [f"seed={s}", "+experiment=gap"], "a") for s in (0, 1)],
    )
    other = sweep(
        tmp_path / "other",
        {"algo": "c"},
        ["+experiment=gap", "seed=0", "threads=1"],
        [("algo=c", ["algo=c", "+experiment=gap", "seed=0", "threads=1"], "c")],
    )
    rows = report([seeds, other], tmp_path / "out")
    assert "3 of 3 runs finished" in (tmp_path / "out" / "results.md").read_text()
    assert sorted((row["algo.name"], row["n"]) for row in rows) == [("a", 2), ("c", 1)]


def test_report_refuses_a_reference_outside_its_keys(tmp_path):
    with pytest.raises(ValueError, match="report.reference has 'env.z_min': allowed the report's keys algo.name"):
        report(
            [
                write_sweep(tmp_path / "sweep", reference={"env.z_min": 3}),
            ],
            tmp_path / "out",
        )


def test_redraw_draws_the_table_figures_and_tests_from_results_csv_alone(tmp_path, monkeypatch):
    """``ris-report --redraw``: a written report's bars drawn again from its results.csv (the runs
    gone), with the same rows as the report drew them from the runs, and its Welch tests against
    the experiment's reference (compare: ipdqn) the same as the report computed from the runs."""
    import shutil

    import ris_torchrl.report.figures as figures

    drawn = []
    bars = figures.bars
    monkeypatch.setattr(figures, "bars", lambda rows, *args: drawn.append(rows) or bars(rows, *args))
    aoi = {("ipdqn", 0): 10.0, ("ipdqn", 1): 14.0, ("a", 0): 30.0, ("a", 1): 33.0, ("a", 2): 39.0}
    sweep = write_sweep(tmp_path / "sweep", aoi=aoi, incomplete=("ipdqn", 2), reference={"algo.name": "ipdqn"})
    out = tmp_path / "compare"
    report([sweep], out)
    from_runs = list(csv.DictReader((out / "tests.csv").open()))
    shutil.rmtree(sweep)
    for name in ("bars.png", "tests.csv", "tests.md"):
        (out / name).unlink()
    main(["--redraw", str(out)])  # the experiment named by the directory
    assert (out / "bars.png").stat().st_size > 0
    assert drawn[1] == drawn[0]
    from_table = list(csv.DictReader((out / "tests.csv").open()))
    assert len(from_table) == len(from_runs) == 4  # a against ipdqn, each metric
    for ours, theirs in zip(from_table, from_runs):
        assert ours["metric"] == theirs["metric"]
        for column in ("diff", "low", "high", "p", "df"):
            assert float(ours[column]) == pytest.approx(float(theirs[column]), nan_ok=True), column
    aoi_row = next(row for row in from_table if row["metric"] == "aoi")
    assert float(aoi_row["p"]) == pytest.approx(stats.ttest_ind([30, 33, 39], [10, 14], equal_var=False).pvalue)
    tested = (out / "tests.md").read_text()
    assert "Tested from results.csv" in tested
    origin = next(line for line in (out / "results.md").read_text().splitlines() if "Runs of " in line)
    assert origin.split("Runs of ")[1] in tested  # the runs' dates and commits, kept from the table
    with pytest.raises(SystemExit):
        main(["--redraw", str(out), "--experiment", "no_such_experiment"])


def test_report_names_a_missing_sweep(tmp_path):
    with pytest.raises(SystemExit):
        main([str(tmp_path / "nothing")])


def test_trajectory_distances_to_the_ris_and_to_the_scheduled_device(tmp_path):
    from ris_torchrl.report.runs import Run
    from ris_torchrl.report.tables import trajectory_table

    run, old = tmp_path / "run", tmp_path / "old"
    run.mkdir()
    old.mkdir()
    (run / "trajectory.csv").write_text(
        "slot,x,y,device,device_x,device_y,uploaded\n0,200,200,-1,,,0\n1,200,100,3,200,130,1\n2,0,200,1,40,230,0\n"
    )
    (old / "trajectory.csv").write_text("slot,x,y,device,uploaded\n0,200,200,-1,0\n1,200,100,3,1\n2,0,200,1,0\n")
    runs = [Run(run, {}, None, {}), Run(run, {}, None, {})]
    # RIS at (200, 200) and (0, 0): distances 0, 100, 200 to the nearest -> mean 100;
    # to the scheduled device: 30 m (offset (0, 30)) and 50 m (offset (40, 30)) -> mean 40
    (row,) = trajectory_table({("ipdqn",): runs}, ["algo.name"], [[200.0, 200.0, 20.0], [0.0, 0.0, 20.0]])
    assert row["ris_distance_mean"] == pytest.approx(100.0)
    assert row["device_distance_mean"] == pytest.approx(40.0)
    assert row["n"] == 2 and row["ris_distance_ci95"] == pytest.approx(0.0)
    (row,) = trajectory_table({("ipdqn",): [Run(old, {}, None, {})]}, ["algo.name"], [[200.0, 200.0, 20.0]])
    assert math.isnan(row["device_distance_mean"])  # written before the device columns existed


def test_line_styles_colour_by_the_last_varying_key_dash_by_the_first():
    from ris_torchrl.report.figures import line_styles

    grid = [(actor, "ipdqn", critic) for actor in (1, 2) for critic in (10, 20, 30)]
    styles = line_styles(grid)
    assert [s["color"] for s in styles] == ["C0", "C1", "C2"] * 2
    assert [s["linestyle"] for s in styles] == ["-"] * 3 + ["--"] * 3
    assert line_styles([("a", 0), ("b", 0)]) == [{"color": "C0"}, {"color": "C1"}]


def test_report_imports_neither_torch_nor_matplotlib():
    """``ris-report --help`` answers at once: the report's modules load torch and matplotlib on use."""
    code = "import sys, ris_torchrl.report; print('torch' in sys.modules, 'matplotlib' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]


def test_figures_speak_in_words(tmp_path, monkeypatch):
    """Axes name quantities, not config paths; methods carry their names of the results tables."""
    import ris_torchrl.report.figures as figures

    drawn = {}
    monkeypatch.setattr(figures, "save_figure", lambda fig, file, pdf=False: drawn.setdefault(file.name, fig))
    rows = [{"algo.name": "ipdqn", "env.omega": omega, "n": 1} for omega in (5.0, 50.0)]
    for row, value in zip(rows, (20.0, 15.0)):
        row.update({f"{m}_{s}": value for m in ("aoi", "energy_per_slot") for s in ("mean", "ci95")})
    figures.bars([{**rows[0], "algo.name": "greedy"}, rows[0]], ["algo.name"], "algo.name", tmp_path)
    ax = drawn["bars.png"].axes[0]
    assert ax.get_xlabel() == "method" and [t.get_text() for t in ax.get_xticklabels()] == ["Greedy", "AO-IPDQN"]
    figures.pareto(rows, ["algo.name", "env.omega"], "env.omega", tmp_path)
    ax = drawn["pareto.png"].axes[0]
    assert ax.get_title() == "point labels: energy weight omega (J)" and ax.get_xlabel() == "UAV energy per slot (J)"
    assert "AO-IPDQN" in ax.get_legend_handles_labels()[1]
    figures.sweep(rows, ["algo.name", "env.omega"], "env.omega", tmp_path, xlabel="omega")
    assert drawn["sweep.png"].axes[0].get_xlabel() == "omega"  # the experiment's own xlabel first


def test_heldout_statistics_pair_each_layout_and_count_only_the_held_out_ones():
    """Three held-out layouts (differences 30, 10, -5), a suite scenario named like a layout
    (``layout1``, which must not count) and a shifted set of two: mean 35/3, its interval
    t_{0.975,2} s / sqrt(3), 2 wins; the shifted set's statistics over its own instances."""
    from scipy import stats

    from ris_torchrl.report.heldout import layout_statistics

    def row(name, held_out, policy, greedy, part=None):
        return {
            "scenario": name,
            "part": part or ("held-out layouts" if held_out else "suite"),
            "policy_return_mean": policy,
            "greedy_return_mean": greedy,
            "difference_mean": policy - greedy,
        }

    rows = [
        row("layout1000", True, -100, -130),
        row("layout1001", True, -200, -210),
        row("layout1002", True, -305, -300),
    ]
    rows.append(row("layout1", False, 0, -1000))
    rows += [row("clustered2000", False, -50, -40, "clustered"), row("clustered2001", False, -50, -70, "clustered")]
    clustered = layout_statistics(rows, "clustered")  # a shifted set: its own two instances only
    assert (clustered["layouts"], clustered["wins"], clustered["difference_mean"]) == (2, 1, 5.0)
    result = layout_statistics(rows)
    differences = [30.0, 10.0, -5.0]
    assert result["layouts"] == 3 and result["wins"] == 2
    assert result["difference_mean"] == pytest.approx(35 / 3)
    std = math.sqrt(sum((d - 35 / 3) ** 2 for d in differences) / 2)
    assert result["difference_ci95"] == pytest.approx(4.302653 * std / math.sqrt(3), rel=1e-5)
    assert result["p_value"] == pytest.approx(stats.ttest_1samp(differences, 0.0).pvalue)
    assert result["policy_return"] == pytest.approx(-605 / 3) and result["greedy_return"] == pytest.approx(-640 / 3)


def test_status_counts_a_budget_for_learners_only():
    """``ris-report --status``'s learner test: by the class ``algo.method`` names; configs written
    before methods were named by class by their ``algo.kind``; an empty or unimportable one counts."""
    from ris_torchrl.report.status import config_learns

    def config(**algo):
        return OmegaConf.create({"algo": algo} if algo else {})

    assert config_learns(config(method="ris_torchrl.loops.OffPolicyMethod"))
    assert not config_learns(config(method="ris_torchrl.policies.GreedyPolicy"))
    assert not config_learns(config(name="greedy", kind="heuristic"))
    assert config_learns(config(name="ipdqn", kind="pdqn"))
    assert config_learns(config(method="my_project.NotOnThisPath"))
    assert config_learns(config())


def test_the_gap_table_measures_every_method_from_the_best_return_any_of_them_reached(tmp_path):
    """Two held-out layouts and a suite scenario; method a (two runs), b (one) and a planner over a
    trained run of a (named by that run's method): best-known return = the best mean, gap in %
    of it, AoI over the bound (5.4 for ten devices, 10.025 for twenty), best-known counts."""
    from ris_torchrl.report.gap import gap_rows, method_summaries, write_gap
    from ris_torchrl.report.runs import Run

    test = {"layouts": 2, "first_layout": 1000, "scenarios": ["devices20"]}

    def run(name, results, **algo):
        directory = tmp_path / f"{name}{len(list(tmp_path.iterdir()))}"
        directory.mkdir()
        config = OmegaConf.create({"algo": {"name": name, **algo}, "env": {"n_devices": 10}, "test": test})
        (directory / "config.yaml").write_text(OmegaConf.to_yaml(config))
        entry = lambda ret, aoi, ms: {"policy": {"return": ret, "aoi": aoi, "energy_per_slot": 1.0, "decision_ms": ms}}  # noqa: E731
        (directory / "test.json").write_text(json.dumps({k: entry(*v) for k, v in results.items()}))
        return Run(directory, {}, config, {})

    a0 = run("a", {"layout1000": (-100, 10.8, 1.0), "layout1001": (-200, 5.4, 1.0), "devices20": (-400, 20.05, 1.0)})
    a1 = run("a", {"layout1000": (-110, 10.8, 3.0), "layout1001": (-200, 5.4, 3.0), "devices20": (-400, 20.05, 3.0)})
    b = run("b", {"layout1000": (-90, 16.2, 0.1), "layout1001": (-250, 5.4, 0.1), "devices20": (-300, 10.025, 0.1)})
    planner = run(
        "rollout",
        {"layout1000": (-95, 5.4, 50.0), "layout1001": (-190, 5.4, 50.0)},
        base=str(a0.directory),
        horizon=120,
        samples=4,
    )
    rows = gap_rows([a0, a1, b, planner])
    cell = {(row["scenario"], row["method"]): row for row in rows}
    name = "rollout over a (horizon 120, 4 samples)"
    assert cell["layout1000", "a"]["return"] == -105 and cell["layout1000", "a"]["best_known_return"] == -90
    assert cell["layout1000", "a"]["gap_percent"] == pytest.approx(100 * 15 / 90)
    assert cell["layout1001", name]["gap_percent"] == 0.0 and cell["layout1001", "b"]["gap_percent"] == pytest.approx(
        100 * 60 / 190
    )
    assert cell["layout1000", "b"]["aoi_over_bound"] == pytest.approx(3.0)
    assert cell["devices20", "b"]["aoi_over_bound"] == pytest.approx(1.0) and ("devices20", name) not in cell
    summaries = {s["method"]: s for s in method_summaries(rows)}
    assert [s["method"] for s in method_summaries(rows)] == [name, "a", "b"]  # by mean gap over the layouts
    assert summaries[name]["best_known_on"] == 1 and summaries["b"]["best_known_on"] == 1
    assert summaries["a"]["layout_gap_percent"] == pytest.approx((100 * 15 / 90 + 100 * 10 / 190) / 2)
    assert (
        summaries["a"]["suite_gap_percent"] == pytest.approx(100 * 100 / 300) and summaries["a"]["decision_ms"] == 2.0
    )
    assert summaries["a"]["runs"] == 2 and summaries[name]["worst_layout_gap_percent"] == pytest.approx(100 * 5 / 90)
    write_gap(rows, tmp_path / "out")
    assert "| rollout over a (horizon 120, 4 samples) | 1 |" in (tmp_path / "out" / "gap.md").read_text()
    assert summaries["a"]["shifted_gap_percent"] == {}  # no shifted set in this test set


def test_the_gap_table_names_an_ensemble_by_its_runs(tmp_path):
    """A method over a list of trained runs (``algo=symmetric algo.base=[...]``) is named by their
    count and methods; one over a single run by that run's method."""
    from ris_torchrl.report.gap import method_name
    from ris_torchrl.report.runs import Run

    def run(name, **algo):
        directory = tmp_path / f"{name}{len(list(tmp_path.iterdir()))}"
        directory.mkdir()
        config = OmegaConf.create({"algo": {"name": name, **algo}})
        (directory / "config.yaml").write_text(OmegaConf.to_yaml(config))
        return Run(directory, {}, config, {})

    a, b = run("a"), run("b")
    gone = str(tmp_path / "sweep_x" / "seed0")
    ensemble = run("symmetric", base=[str(a.directory), str(b.directory), str(a.directory), gone])
    assert method_name(ensemble) == "symmetric over 4 runs (a, b, the runs of sweep_x)"
    assert method_name(run("symmetric", base=str(b.directory))) == "symmetric over b"


def test_the_gap_table_gathers_the_runs_trained_on_each_test_layout_in_one_row(tmp_path):
    """``+experiment=gap_tuned``: one run a layout, each trained and tested on its own layout,
    share one row named by their start and budget; the table holds every run's scenarios (the
    first run's test set has one layout only)."""
    from ris_torchrl.report.gap import gap_rows, method_summaries, write_gap
    from ris_torchrl.report.runs import Run

    def run(name, layouts, results, env=None, **algo):
        directory = tmp_path / f"{name}{len(list(tmp_path.iterdir()))}"
        directory.mkdir()
        test = {"layouts": layouts, "first_layout": 1000 if env is None else env["layout_seed"], "scenarios": []}
        env = {"n_devices": 10, **(env or {})}
        config = OmegaConf.create(
            {"algo": {"name": name, **algo}, "env": env, "test": test, "trainer": {"generations": 20}}
        )
        (directory / "config.yaml").write_text(OmegaConf.to_yaml(config))
        entry = lambda ret: {"policy": {"return": ret, "aoi": 10.0, "energy_per_slot": 1.0, "decision_ms": 1.0}}  # noqa: E731
        (directory / "test.json").write_text(json.dumps({k: entry(r) for k, r in results.items()}))
        return Run(directory, {}, config, {})

    base = run("generalist", 2, {"layout1000": -100, "layout1001": -200})
    start = str(base.directory)
    tuned = [
        run("generalist", 1, {f"layout{seed}": ret}, {"resample_layout": False, "layout_seed": seed}, init_from=start)
        for seed, ret in ((1001, -190), (1000, -105))
    ]
    rows = gap_rows([*tuned, base])
    name = "generalist fine-tuned 20 generations on each test layout"
    assert [row["scenario"] for row in rows if row["method"] == name] == ["layout1001", "layout1000"]
    summaries = {s["method"]: s for s in method_summaries(rows)}
    assert summaries[name]["best_known_on"] == 1 and summaries[name]["layouts"] == 2
    assert summaries["generalist"]["layouts"] == 2 and summaries["generalist"]["best_known_on"] == 1
    assert summaries[name]["layout_gap_percent"] == pytest.approx(100 * 5 / 100 / 2)
    write_gap(rows, tmp_path / "out")  # no suite scenario: a dash, not nan
    assert f"| {name} | 1 | 2.50 | 5.00 | 1 of 2 | 1.85 | - | 1 |" in (tmp_path / "out" / "gap.md").read_text()


def test_the_gap_table_summarises_each_shifted_test_set(tmp_path):
    """With test.shifted, each shifted set's mean gap gets a column of its own (and an entry in
    gap.json), from that set's instances only."""
    from ris_torchrl.report.gap import gap_rows, method_summaries, write_gap
    from ris_torchrl.report.runs import Run

    test = {"layouts": 1, "first_layout": 1000, "scenarios": [], "shifted": ["clustered", "mixed"]}

    def run(name, returns):
        directory = tmp_path / name
        directory.mkdir()
        config = OmegaConf.create({"algo": {"name": name}, "env": {"n_devices": 10}, "test": test})
        (directory / "config.yaml").write_text(OmegaConf.to_yaml(config))
        entry = lambda ret: {"policy": {"return": ret, "aoi": 10.0, "energy_per_slot": 1.0, "decision_ms": 1.0}}  # noqa: E731
        scenarios = ("layout1000", "clustered2000", "mixed3000")
        (directory / "test.json").write_text(json.dumps({k: entry(r) for k, r in zip(scenarios, returns)}))
        return Run(directory, {}, config, {})

    rows = gap_rows([run("a", (-100, -200, -300)), run("b", (-110, -100, -200))])
    summaries = {s["method"]: s for s in method_summaries(rows)}
    assert summaries["a"]["shifted_gap_percent"] == {"clustered": pytest.approx(100.0), "mixed": pytest.approx(50.0)}
    assert summaries["b"]["shifted_gap_percent"] == {"clustered": 0.0, "mixed": 0.0}
    assert summaries["a"]["layout_gap_percent"] == 0.0 and summaries["b"]["layout_gap_percent"] == pytest.approx(10.0)
    write_gap(rows, tmp_path / "out")
    table = (tmp_path / "out" / "gap.md").read_text()
    assert "| clustered: mean gap (%) | mixed: mean gap (%) |" in table and "| 100.00 | 50.00 |" in table


def test_a_specialist_written_before_a_setting_existed_still_joins_its_scenario(tmp_path):
    """The held-out table's specialist column: a run of another sweep whose env is a test
    scenario's joins that scenario even when its config lacks settings added after it (here
    ``layout``, read at its default), and no other scenario."""
    from ris_torchrl.report.heldout import heldout_rows
    from ris_torchrl.report.runs import Run

    env = {"resample_layout": True, "layout": "uniform", "layout_seed": 0}
    tested = tmp_path / "generalist"
    tested.mkdir()
    levels = {"return": -3000.0, "aoi": 15.0, "energy_per_slot": 220.0}
    results = {f"layout{seed}": {"policy": levels, "greedy": levels} for seed in (1000, 1001)}
    (tested / "test.json").write_text(json.dumps(results))
    config = OmegaConf.create({"env": env, "test": {"layouts": 2, "first_layout": 1000, "scenarios": []}})
    older = OmegaConf.create({"env": {"resample_layout": False, "resample_ris": False, "layout_seed": 1001}})
    runs = [Run(tested, {}, config, {}), Run(tmp_path / "specialist", {}, older, {"return": -2900.0})]
    rows = {row["scenario"]: row for row in heldout_rows(runs)}
    assert rows["layout1001"]["specialist_return"] == -2900.0 and rows["layout1001"]["specialists"] == 1
    assert math.isnan(rows["layout1000"]["specialist_return"])
