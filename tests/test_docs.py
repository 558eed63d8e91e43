"""The documentation site builds in strict mode, and every tutorial script runs in a short form.

``mkdocs build --strict`` fails on a broken link or anchor, a missing page, an unresolved
cross-reference or a missing file; the tutorial pages quote their scripts (checked equal to the
files), so running the scripts here keeps the code shown in the docs working.
"""

from __future__ import annotations

import csv
import json
import math
import os
import re
import runpy
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import torch
import yaml
from omegaconf import OmegaConf

ROOT = Path(__file__).parents[1]
DOCS = ROOT / "docs"
TUTORIALS = DOCS / "tutorials"


@pytest.fixture(autouse=True)
def one_thread():
    threads = torch.get_num_threads()
    torch.set_num_threads(1)  # small networks: one thread avoids oversubscribing the CPU
    yield
    torch.set_num_threads(threads)


def load(name: str) -> dict:
    return runpy.run_path(str(TUTORIALS / name))


@pytest.mark.e2e  # the whole site (about 6 s)
def test_mkdocs_build_strict(tmp_path):
    pytest.importorskip("mkdocs", reason="mkdocs is not installed (pip install -e '.[docs]')")
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "mkdocs",
            "build",
            "--strict",
            "--config-file",
            str(ROOT / "mkdocs.yml"),
            "--site-dir",
            str(tmp_path / "site"),
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
        env={**os.environ, "NO_MKDOCS_2_WARNING": "1"},
    )
    assert result.returncode == 0, result.stdout + result.stderr
    assert (tmp_path / "site" / "api" / "collectors" / "index.html").is_file()


@pytest.mark.e2e
@pytest.mark.skipif(shutil.which("chromium") is None, reason="needs Debian's chromium (apt-get install chromium)")
def test_the_system_model_renders_its_maths_in_headless_chromium(tmp_path):
    """The built site in headless Chromium: KaTeX (the site's own copy, offline) renders every
    formula of the system model page, none fails, and the screenshot is written."""
    pytest.importorskip("mkdocs", reason="mkdocs is not installed (pip install -e '.[docs]')")
    site = tmp_path / "site"
    build = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(site)],
        cwd=ROOT,
        capture_output=True,
        env={**os.environ, "NO_MKDOCS_2_WARNING": "1"},
    )
    assert build.returncode == 0
    marked = (site / "system-model" / "index.html").read_text().count('class="arithmatex"')
    result = runpy.run_path(str(ROOT / "tools" / "docs_screenshot.py"))["render"](
        site, "system-model", tmp_path / "system-model.png"
    )
    assert marked >= 40 and result["formulas"] == marked and result["errors"] == 0, (marked, result)
    assert (tmp_path / "system-model.png").stat().st_size > 50_000


def test_every_tutorial_script_is_quoted_by_a_page():
    pages = "\n".join(page.read_text() for page in DOCS.rglob("*.md"))
    for script in TUTORIALS.rglob("*.py"):
        name = script.relative_to(TUTORIALS).as_posix()
        assert f"<!-- include: docs/tutorials/{name} -->" in pages, f"no page quotes {name} whole"


def test_the_pages_read_the_same_on_github_and_in_mkdocs():
    """No include line and no admonition on any page (GitHub's renderer shows neither), and every
    quoted report or script block (tools/inline_reports.py) holds its file as the file is now."""
    inlined = runpy.run_path(str(ROOT / "tools" / "inline_reports.py"))["inlined"]
    for page in [ROOT / "README.md", *DOCS.rglob("*.md")]:
        text = page.read_text()
        lines = text.splitlines()
        assert not [line for line in lines if line.lstrip().startswith('--8<-- "')], page
        assert not [line for line in lines if re.match(r"\s*(!!!|\?\?\?) ", line)], page
        assert inlined(text) == text, f"{page}: a quoted block differs from its file (python tools/inline_reports.py)"


@pytest.mark.e2e
def test_train_cli(tmp_path):
    tutorial = load("train_cli.py")
    result = tutorial["main"](tmp_path / "run", generations=2, quick=True)
    run_dir = result["run_dir"]
    for name in tutorial["RUN_FILES"]:
        assert (run_dir / name).exists(), name
        assert f"`{name}" in (DOCS / "getting-started.md").read_text(), f"getting-started omits {name}"
    assert (run_dir / "fitness.png").is_file()
    rows = result["metrics"]
    assert [row["generation"] for row in rows] == [1.0, 2.0]
    assert math.isfinite(rows[-1]["eval_aoi"])  # the last generation is always evaluated
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["algo"] == "ipdqn" and summary["episodes"] == 2
    assert summary["aoi"] == pytest.approx(rows[-1]["eval_aoi"])


@pytest.mark.e2e
def test_custom_scenario(tmp_path):
    result = load("custom_scenario.py")["main"](tmp_path, quick=True)
    assert result["same"], (result["cli"], result["python"])  # the CLI and SystemConfig routes agree
    assert set(result["compare"]) == {"default", "custom", "no_ris"}
    assert all((tmp_path / f"greedy_{name}.png").is_file() for name in result["compare"])


@pytest.mark.e2e
def test_deploy_layout(tmp_path):
    """Train once, then the same policy on 12 devices of a given layout through ris-eval and
    through Python: the same numbers, beside Greedy's on that layout."""
    tutorial = load("deploy_layout.py")
    result = tutorial["main"](tmp_path, quick=True)
    assert {k: result["cli"][k] for k in ("aoi", "return")} == {k: result["python"][k] for k in ("aoi", "return")}
    assert set(result["levels"]) == {"greedy", "random"}
    trained = OmegaConf.load(tmp_path / "generalist" / "config.yaml")
    assert trained.env.n_devices == 10 and len(tutorial["LAYOUT"]) == 12 and trained.algo.name == "generalist"


@pytest.mark.e2e  # a sweep of two seeds, a resume and a report, in subprocesses (about 30 s)
def test_own_method(tmp_path):
    """The tutorial's method, in a directory outside the package, runs through ``ris-train -m``,
    ``resume=`` and ``ris-report`` with the reference levels, shown by its own display name."""
    result = load("own_method.py")["main"](tmp_path, quick=True)
    with (result["report"] / "results.csv").open() as stream:
        rows = [(row["algo.name"], row["algo.label"], row["n"]) for row in csv.DictReader(stream)]
    assert rows == [("candidate_dqn", "DQN over Greedy's candidates", "2")]
    with (result["resumed"] / "metrics.csv").open() as stream:
        assert [int(row["generation"]) for row in csv.DictReader(stream)] == [1, 2, 3, 4, 5]  # 3, then 2 more
    assert set(json.loads((result["resumed"] / "references.json").read_text())) == {"greedy", "random"}


def test_custom_scenario_page_code_runs():
    """The standalone Python block of the custom-scenario page (not its quoted script)."""
    page = (TUTORIALS / "custom-scenario.md").read_text()
    page = re.sub(r"<!-- include: .*?<!-- end include -->", "", page, flags=re.S)  # the quoted script
    blocks = re.findall(r"```python\n(.*?)```", page, re.S)
    assert blocks
    for block in blocks:
        namespace: dict = {}
        exec(compile(block, "custom-scenario.md", "exec"), namespace)
    assert namespace["summary"]["episodes"] == 2


def test_compose_pipeline():
    result = load("compose_pipeline.py")["main"](
        2, psi=2, n_slots=8, hidden=32, updates_per_generation=4, batch_size=8, eval_episodes=2
    )
    assert [row["generation"] for row in result["history"]] == [1, 2]
    assert result["elites_kept"]
    assert math.isfinite(result["summary"]["return"])


@pytest.mark.e2e
def test_reproduce(tmp_path):
    result = load("reproduce.py")["main"](tmp_path, experiment="smoke/phases", launcher="serial")
    assert result["figures"] == ["bars.png"]
    assert "4 of 4 runs finished" in result["table"]
    assert (result["report"] / "bars.pdf").is_file()


def test_readme_table_is_the_beat_greedy_report():
    """Each row of the README's results table is its method's row of the committed
    ``+experiment=beat_greedy`` report (docs/results/beat_greedy/results.csv), value for value,
    and the table has every method of that experiment."""
    report = report_rows(DOCS / "results" / "beat_greedy")
    section = (ROOT / "README.md").read_text().split("## Results")[1].split("## ")[0]
    rows = [line for line in section.splitlines() if line.startswith("| ") and "`" in line]
    shown = {}
    for line in rows:
        cells = [cell.strip().strip("*") for cell in line.strip("|").split("|")]
        algo = re.search(r"`(\w+)", cells[0]).group(1)
        expected = report[algo]
        assert cells[1:] == [expected[key] for key in ("n", "aoi", "energy_per_slot", "return")], algo
        shown[algo] = line
    experiment = yaml.safe_load((ROOT / "ris_torchrl/conf/experiment/beat_greedy.yaml").read_text())
    assert sorted(shown) == sorted(report) == sorted(experiment["hydra"]["sweeper"]["params"]["algo"].split(","))


QUOTED = {
    "interval": re.compile(r"-?\d+(?:\.\d+)? ± \d+(?:\.\d+)?"),  # mean ± 95 % half-width
    "difference": re.compile(r"(?<=interval )\[-?\d+(?:\.\d+)?, -?\d+(?:\.\d+)?\]"),  # a test's 95 % interval
    "p-value": re.compile(r"(?<=p = )\d(?:[\d.e-]*\d)?"),
}


def quoted_numbers(text: str, report: bool = False) -> dict[str, set[str]]:
    """The statistics a text quotes, by kind (`QUOTED`); a ``report``'s test intervals and
    p-values also as its tests' last two columns."""
    found = {kind: set(pattern.findall(text)) for kind, pattern in QUOTED.items()}
    if report:
        found["difference"] |= set(re.findall(r"\| (\[-?[\d.]+, -?[\d.]+\]) \|", text))
        found["p-value"] |= set(re.findall(r"\| (\d(?:[\d.e-]*\d)?) \|$", text, re.M))
    return found


def test_every_statistic_on_the_pages_is_in_a_generated_report():
    """Each mean ± 95 % half-width, test interval [low, high] and p-value on the README and the
    index, results and agents pages is written in a report that ``ris-report`` generated under
    docs/results/ (its tables, tests, held-out or convergence tables), so a page quotes a result
    and never types one of its own."""
    reports = "\n".join(path.read_text() for path in sorted((DOCS / "results").rglob("*.md")))
    known = quoted_numbers(reports, report=True)
    unknown = []
    for page in ("README.md", "docs/index.md", "docs/results.md", "docs/agents.md"):
        text = (ROOT / page).read_text()
        for kind, numbers in quoted_numbers(text).items():
            unknown += [f"{page}: {kind} {number}" for number in sorted(numbers - known[kind])]
    assert not unknown, "not in any report under docs/results/:\n" + "\n".join(unknown)


RECORD = re.compile(r"-\d{4}-\d{2}-\d{2}$")  # docs/results/<experiment>-<date>: a report kept as a dated record
TUTORIAL_PAGES = sorted(str(page.relative_to(ROOT)) for page in TUTORIALS.glob("*.md"))
RESULT_PAGES = ["README.md", "docs/index.md", "docs/results.md", "docs/agents.md", *TUTORIAL_PAGES]
RECORDS_HEADING = "## Dated records"


def report_rows(directory: Path) -> dict[str, dict[str, str]]:
    """A report's rows by method: its seeds (``n``) and each summary metric's ``mean ± half-width``
    as its table shows it."""
    from ris_torchrl.report.tables import SUMMARY_COLUMNS, mean_cell

    rows = {}
    for row in csv.DictReader((directory / "results.csv").open()):
        if "algo.name" in row and all(f"{metric}_mean" in row for metric in SUMMARY_COLUMNS):
            rows[row["algo.name"]] = {"n": row["n"]} | {
                metric: mean_cell(float(row[f"{metric}_mean"]), float(row[f"{metric}_ci95"]), digits)
                for metric, (_, digits) in SUMMARY_COLUMNS.items()
            }
    return rows


def test_each_result_has_one_number_and_older_ones_stay_in_the_dated_records():
    """A method measured on the default scenario by several current sweeps (``compare``,
    ``beat_greedy``, ``beat_greedy_hppo``) reads the same in each report, and a number of a dated
    record (``docs/results/<name>-<date>``) that no current report holds appears on the README,
    the index, results, agents and tutorial pages only under the results page's dated records."""
    current = {name: report_rows(DOCS / "results" / name) for name in ("compare", "beat_greedy", "beat_greedy_hppo")}
    for method in {method for rows in current.values() for method in rows}:
        readings = {name: rows[method] for name, rows in current.items() if method in rows}
        assert len({json.dumps(values, sort_keys=True) for values in readings.values()}) == 1, (method, readings)

    def intervals(directories) -> set[str]:
        tables = [table for directory in directories for table in directory.glob("*.md")]
        return {number for table in tables for number in QUOTED["interval"].findall(table.read_text())}

    reports = [directory for directory in (DOCS / "results").iterdir() if directory.is_dir()]
    records = [directory for directory in reports if RECORD.search(directory.name)]
    older = intervals(records) - intervals(set(reports) - set(records))
    misplaced = []
    for page in RESULT_PAGES:
        text = (ROOT / page).read_text()
        if page == "docs/results.md":
            before, _, section = text.partition(RECORDS_HEADING)
            assert section, f"docs/results.md has no {RECORDS_HEADING!r} section"
            text = before + section[section.find("\n## ") :] if "\n## " in section else before
        misplaced += [f"{page}: {number}" for number in sorted(older) if number in text]
    assert not misplaced, "a dated record's number outside the dated records:\n" + "\n".join(misplaced)


EXPECTED_OUTPUT = re.compile(
    r"<!-- expected output: `(?P<command>[^`]+)`, each number within (?P<percent>\d+) % -->\n"
    r"```text\n(?P<lines>.*?)```",
    re.S,
)
NUMBER = re.compile(r"-?\d+(?:\.\d+)?")


def expected_output(page: str) -> tuple[str, float, list[str]]:
    """A tutorial page's command, the tolerance in % and the lines its output ends with."""
    found = list(EXPECTED_OUTPUT.finditer((ROOT / page).read_text()))
    assert len(found) == 1, f"{page}: {len(found)} expected-output blocks, one wanted"
    match = found[0]
    return match["command"], float(match["percent"]), match["lines"].splitlines()


def shape(line: str) -> str:
    """A line with its numbers masked and its spacing collapsed."""
    return " ".join(NUMBER.sub("#", line).split())


def prints_like(line: str, printed: str, percent: float) -> bool:
    """Whether ``printed`` is ``line`` with each number within ``percent`` % (and half a unit of
    the digit the page shows)."""
    if shape(line) != shape(printed):
        return False
    for shown, value in zip(NUMBER.findall(line), NUMBER.findall(printed), strict=True):
        half_unit = 0.5 * 10.0 ** -len(shown.partition(".")[2])
        if abs(float(value) - float(shown)) > percent / 100 * abs(float(shown)) + half_unit:
            return False
    return True


def test_prints_like_checks_every_number_and_the_words():
    assert prints_like("AoI  12.17 +- 0.27", "AoI 12.171 +- 0.27", 1)
    assert not prints_like("AoI  12.17 +- 0.27", "AoI 12.50 +- 0.27", 1)
    assert not prints_like("AoI  12.17 +- 0.27", "age 12.17 +- 0.27", 1)
    assert prints_like("return 1.25", "return 1.80", 50) and not prints_like("return 1.25", "return -1.3", 50)


def test_every_tutorial_page_states_the_output_of_its_own_script():
    for page in TUTORIAL_PAGES:
        command, _, lines = expected_output(page)
        script = command.split()[1]
        assert command.startswith("python docs/tutorials/") and script in (ROOT / page).read_text(), page
        assert lines and (ROOT / script).is_file(), page


@pytest.mark.e2e  # each tutorial as its page says to run it: 10-60 s each
@pytest.mark.parametrize("page", TUTORIAL_PAGES)
def test_a_tutorial_prints_what_its_page_says(page, tmp_path):
    command, percent, lines = expected_output(page)
    arguments = [sys.executable, *shlex.split(command)[1:]]
    env = {**os.environ, "TMPDIR": str(tmp_path), "OMP_NUM_THREADS": "1"}
    result = subprocess.run(arguments, cwd=ROOT, capture_output=True, text=True, env=env, timeout=600)
    assert result.returncode == 0, result.stderr[-2000:]
    printed = result.stdout.splitlines()
    for line in lines:
        like = [out for out in printed if shape(out) == shape(line)]
        assert like, f"{page}: `{command}` printed no line like {line!r}"
        assert any(prints_like(line, out, percent) for out in like), f"{page}: {line!r} printed as {like}"


def page_commands(page: str) -> list[str]:
    """The shell commands of a page's bash blocks, one per line: comments and optional
    ``[...]`` parts dropped, a chain ``a && b`` reduced to its last command (the install steps)."""
    commands = []
    for block in re.findall(r"```bash\n(.*?)```", page, re.S):
        for line in block.splitlines():
            line = re.sub(r"\s+#.*$", "", line)
            line = re.sub(r"\s*\[[^\]]*\]", "", line).split("&&")[-1].strip()
            if line:
                commands.append(line)
    return commands


@pytest.mark.e2e  # about 25 ris-train runs on the smoke budget, 2-3 minutes
def test_getting_started_commands_run(tmp_path):
    """Every command of the getting-started page runs as written (exit 0), on the smoke budget:
    ``ris-train`` with ``trainer=smoke`` (an experiment as its smoke variant, ``smoke/<name>``),
    into a temporary directory; each ``<date>_<time>`` placeholder is the run or sweep an earlier
    command made (the generalist that ``ris-eval`` takes is trained first; the test suite's own
    command is left out)."""
    bin_dir, env = Path(sys.executable).parent, {**os.environ, "OMP_NUM_THREADS": "1"}

    def run(words: list[str]) -> None:
        done = subprocess.run(words, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=900)
        assert done.returncode == 0, f"{' '.join(words)}\n{done.stdout[-2000:]}\n{done.stderr[-3000:]}"

    generalist = tmp_path / "generalist"
    run([str(bin_dir / "ris-train"), "algo=generalist", "trainer=smoke", f"hydra.run.dir={generalist}"])
    places = {"runs/generalist/<date>_<time>": generalist}
    shutil.copytree(ROOT / "docs/results/zmin", tmp_path / "docs/results/zmin")  # --redraw writes there
    commands = page_commands((ROOT / "docs/getting-started.md").read_text())
    assert any(command.startswith("ris-eval") for command in commands)
    for i, command in enumerate(commands):
        for placeholder, path in places.items():
            command = command.replace(placeholder, str(path))
        words = shlex.split(command)
        tool = Path(words[0]).name
        if tool == "python":
            continue  # the test suite itself
        words[0] = str(bin_dir / tool)
        if tool == "ris-train" and "-m" in words:
            experiment = next((w.split("=")[1] for w in words if w.startswith("+experiment=")), None)
            words = [f"+experiment=smoke/{experiment}" if w.startswith("+experiment=") else w for w in words]
            words += [f"hydra.sweep.dir={tmp_path / f'sweep{i}'}"] + ([] if experiment else ["trainer=smoke"])
            if experiment:
                places[f"multirun/{experiment}/<date>_<time>"] = tmp_path / f"sweep{i}"
        elif tool == "ris-train" and not any(w.startswith("resume=") for w in words):
            words += ["trainer=smoke", f"hydra.run.dir={tmp_path / f'run{i}'}"]
            algo = next(w.split("=")[1] for w in words if w.startswith("algo="))
            places[f"runs/{algo}/<date>_<time>"] = tmp_path / f"run{i}"
        run(words)
    assert "runs/ipdqn/<date>_<time>" in places and "multirun/zmin/<date>_<time>" in places


PROGRESS_WORDS = re.compile(
    r"\btargets?\s*:|\bmet\b|\bcap\b|\btoday'?s\b|\bfinal code\b|\bat the time of writing\b|\buntil\b.{0,60}\bre-?run",
    re.IGNORECASE,
)


def test_the_pages_say_what_is_and_what_was_measured():
    """No goal, pass/fail or progress wording on the pages (README, docs, the benchmarks' page):
    they state what is and what was measured, with dates; goals belong to the issues."""
    pages = [ROOT / "README.md", ROOT / "benchmarks" / "README.md", *sorted(DOCS.rglob("*.md"))]
    found = [
        f"{page.relative_to(ROOT)}:{number}: {match.group(0)!r}"
        for page in pages
        for number, line in enumerate(page.read_text().splitlines(), 1)
        for match in PROGRESS_WORDS.finditer(line)
    ]
    assert not found, "\n".join(found)
