"""`mimic eval`: job planning, aggregation, the Wilson interval, runners, the report folder, bad input.

The fast tests run the evaluation on a fake backend (deterministic in the seeds, with a sleep that
makes jobs finish out of order); the slow ones run the real pipeline (mimic.run) when it exists.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

from kb.errors import InputError
from mimic import evaluate as ev
from perception.window_filter import runs_of

REPO = Path(__file__).resolve().parents[2]
DOMAINS = REPO / "domains"
TASK_KEYS = {
    "task",
    "demo_objects",
    "workspace_objects",
    "trials",
    "successes",
    "success_rate",
    "paper_success_rate",
    "failures",
}


@dataclass(frozen=True)
class FakeBackend:
    """Success unless seed % 3 == 0 (then a cause picked by the seed); `misread` tasks fail recognition."""

    misread: tuple[str, ...] = ()
    sleep: float = 0.0

    def init_worker(self) -> None:
        pass

    def prepare(self, task: str, seed: int) -> ev.Prepared:
        shown = ["idle", "move", "pick", "move", "place"]
        perceived = shown[:-1] if task in self.misread else shown
        return ev.Prepared(task, seed, {"demo": task}, shown, perceived, 0.01)

    def trial(self, prepared: ev.Prepared, job: ev.TrialJob) -> ev.TrialRecord:
        time.sleep(self.sleep * ((job.seed * 7) % 3))  # later jobs often finish first
        ok = job.seed % 3 != 0
        cause = None if ok else ("motion", "grasp", "nonsense")[(job.seed // 3) % 3]
        stages = {"sensing": 0.1, "grounding": 0.2, "execution": 1.0}
        return ev.TrialRecord(job.task, job.index, job.seed, ok, cause, f"fake {job.seed}", stages)


def stable(doc: dict[str, Any]) -> list[dict[str, Any]]:
    """The document's tasks without wall-clock times, which no two runs share."""
    out = []
    for t in doc["tasks"]:
        t = {k: v for k, v in t.items() if k not in ("stage_seconds", "demonstration")}
        t["results"] = [{k: v for k, v in r.items() if k not in ("seconds", "stages")} for r in t["results"]]
        out.append(t)
    return out


def run_fake(
    trials: int, runner: ev.Runner, backend: FakeBackend | None = None, seed: int = 0
) -> dict[str, Any]:
    tasks = ev.tasks_of(["pick-place", "complex-1"], DOMAINS)
    return ev.evaluate(tasks, trials=trials, seed=seed, backend=backend or FakeBackend(), runner=runner)


# --- planning and aggregation ------------------------------------------------------------------


def test_jobs_are_planned_from_the_seed_alone() -> None:
    jobs = ev.plan_jobs(["a", "b"], 3, 10)
    assert [(j.task, j.index, j.seed) for j in jobs] == [
        ("a", 0, 10), ("a", 1, 11), ("a", 2, 12), ("b", 0, 10), ("b", 1, 11), ("b", 2, 12)
    ]  # fmt: skip


@pytest.mark.parametrize(
    ("k", "n", "lo", "hi"),
    [
        (10, 10, 0.7225, 1.0),  # the paper's 10/10 is no better than 72% at 95%
        (9, 10, 0.5958, 0.9821),
        (0, 10, 0.0, 0.2775),
        (49, 50, 0.8950, 0.9965),
        (25, 50, 0.3664, 0.6336),
    ],
)
def test_wilson_interval_matches_the_textbook_values(k: int, n: int, lo: float, hi: float) -> None:
    got = ev.wilson(k, n)
    assert got == pytest.approx((lo, hi), abs=1e-4)
    assert got[0] <= k / n <= got[1]


def test_aggregation_counts_rates_causes_and_the_paper() -> None:
    doc = run_fake(7, ev.SerialRunner())
    pick, c1 = doc["tasks"]
    assert set(pick) >= TASK_KEYS
    # seeds 0..6: 0, 3, 6 fail; causes by seed // 3: 0 motion, 1 grasp, 2 nonsense -> other
    assert (
        pick["trials"] == 7
        and pick["successes"] == 4
        and pick["success_rate"] == pytest.approx(4 / 7, abs=1e-4)
    )
    assert pick["failures"] == {
        "recognition": 0, "detection": 0, "grounding": 0, "motion": 1, "grasp": 1, "pour": 0, "other": 1
    }  # fmt: skip
    assert list(pick["failures"]) == list(ev.CAUSES)
    assert pick["paper_success_rate"] == 1.0 and c1["paper_success_rate"] == 0.9
    assert pick["interval_95"] == [round(x, 4) for x in ev.wilson(4, 7)]
    assert pick["demo_objects"] == ["plate", "apple"] and pick["workspace_objects"] == [
        "plastic-box",
        "banana",
    ]
    assert "human-hand" in c1["workspace_objects"] and "carambola" in c1["demo_objects"]
    assert [r["seed"] for r in pick["results"]] == list(range(7))
    assert pick["stage_seconds"] == {"perception": 0.0, "execution": 1.0, "grounding": 0.2, "sensing": 0.1}
    assert doc["seed"] == 0


def test_a_misread_demonstration_fails_every_trial_as_recognition_without_running_them() -> None:
    doc = run_fake(4, ev.SerialRunner(), FakeBackend(misread=("complex-1",)))
    pick, c1 = doc["tasks"]
    assert c1["successes"] == 0 and c1["failures"]["recognition"] == 4
    assert sum(c1["failures"].values()) == 4
    assert all(not r["ran"] and "perceived [idle move pick move]" in r["reason"] for r in c1["results"])
    assert c1["demonstration"]["recognised"] is False
    assert pick["failures"]["recognition"] == 0 and pick["successes"] == 2  # seeds 0 and 3 fail


def test_a_crashing_trial_is_a_failed_trial_not_a_lost_evaluation() -> None:
    class Crashing(FakeBackend):
        def trial(self, prepared: ev.Prepared, job: ev.TrialJob) -> ev.TrialRecord:
            if job.seed == 1:
                raise RuntimeError("boom")
            return super().trial(prepared, job)

    doc = ev.evaluate(
        ev.tasks_of(["pick-place"], DOMAINS), trials=3, seed=0, backend=Crashing(), runner=ev.SerialRunner()
    )
    (t,) = doc["tasks"]
    assert t["failures"]["other"] == 1 and t["failures"]["motion"] == 1
    assert t["results"][1]["reason"] == "error: RuntimeError: boom"


def test_results_do_not_depend_on_the_number_of_jobs() -> None:
    backend = FakeBackend(sleep=0.05)
    serial = run_fake(6, ev.SerialRunner(), backend, seed=4)
    pooled = run_fake(6, ev.ProcessRunner(2), backend, seed=4)
    assert stable(pooled) == stable(serial)
    assert stable(run_fake(6, ev.SerialRunner(), backend, seed=5)) != stable(serial)  # the seed does matter


def test_one_job_at_a_time_says_each_trial_as_it_ends() -> None:
    # --jobs 1 runs a job as it is handed over: handed a task's trials at once, it ran them all
    # before the first line came out (50 trials of complex-2: 20 minutes without a word).
    said: list[str] = []

    class Heard(FakeBackend):
        def trial(self, prepared: ev.Prepared, job: ev.TrialJob) -> ev.TrialRecord:
            said.append(f"start {job.task} {job.seed}")
            return super().trial(prepared, job)

    tasks = ev.tasks_of(["pick-place", "complex-1"], DOMAINS)
    ev.evaluate(tasks, trials=3, seed=0, backend=Heard(), runner=ev.SerialRunner(), progress=said.append)
    trials = [line for line in said if line.startswith("start") or " trial " in line]
    assert len(trials) == 12
    for start, done in zip(trials[::2], trials[1::2], strict=True):
        task, seed = start.split()[1:]
        assert done.startswith(f"{task} trial ") and f"(seed {seed})" in done, (start, done)


@dataclass(frozen=True)
class StuckBackend(FakeBackend):
    """complex-1's demonstration breaks a second in, while pick-place's trials take a minute."""

    def prepare(self, task: str, seed: int) -> ev.Prepared:
        if task == "complex-1":
            time.sleep(1.0)
            raise RuntimeError("renderer broke")
        return super().prepare(task, seed)

    def trial(self, prepared: ev.Prepared, job: ev.TrialJob) -> ev.TrialRecord:
        time.sleep(60)
        return super().trial(prepared, job)


def test_an_error_stops_the_pool_without_waiting_for_the_trials_under_way() -> None:
    t0 = time.perf_counter()
    with pytest.raises(RuntimeError, match="renderer broke"):
        run_fake(2, ev.ProcessRunner(2), StuckBackend())
    assert time.perf_counter() - t0 < 30


def test_below_lists_the_tasks_under_the_gate() -> None:
    doc = run_fake(3, ev.SerialRunner())  # seeds 0..2: 2/3 each
    assert ev.below(doc, 0.5) == []
    assert ev.below(doc, 0.9) == ["pick-place", "complex-1"]


# --- input checks ------------------------------------------------------------------------------


def test_all_tasks_are_the_papers_seven_in_its_order() -> None:
    names = [t.name for t in ev.resolve_tasks("all", DOMAINS)]
    assert names[:7] == list(ev.PAPER)


@pytest.mark.parametrize(
    ("kwargs", "needle"),
    [
        ({"trials": 0}, "--trials must be at least 1"),
        ({"jobs": 0}, "--jobs must be at least 1"),
        ({"seed": -1}, "--seed must be 0 or more"),
        ({"executor": "slurm"}, "unknown --executor"),
        ({"address": "auto"}, "--address is for --executor ray"),
        ({"min_rate": 1.5}, "--min-rate must be between 0 and 1"),
    ],
)
def test_bad_options_are_input_errors(kwargs: dict[str, Any], needle: str) -> None:
    args: dict[str, Any] = {
        "trials": 1,
        "jobs": 1,
        "seed": 0,
        "executor": "local",
        "address": None,
        "min_rate": None,
    }
    args.update(kwargs)
    with pytest.raises(InputError, match=needle) as err:
        ev.check_options(**args)
    assert err.value.exit_code == 2


def test_unknown_task_names_list_the_known_ones() -> None:
    with pytest.raises(InputError) as err:
        ev.resolve_tasks("pick-place,nope,zap", DOMAINS)
    assert "nope, zap" in err.value.message and "pick-place" in (err.value.hint or "")


# --- the report folder -------------------------------------------------------------------------


def current_umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def test_report_folder_holds_the_table_the_json_and_the_plot(tmp_path: Path) -> None:
    doc = run_fake(4, ev.SerialRunner(), FakeBackend(misread=("complex-1",)))
    folder = tmp_path / "report"
    draft = ev.ReportDraft(folder)
    assert not folder.exists()  # built aside until it is whole
    draft.write(doc, ["eval", "--trials", "4"])
    draft.commit()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report"]
    assert sorted(p.name for p in folder.iterdir()) == sorted(ev.REPORT_FILES)
    assert folder.stat().st_mode & 0o777 == 0o777 & ~current_umask()  # an ordinary folder, not mkdtemp's 0700
    assert json.loads((folder / "results.json").read_text()) == doc
    md = (folder / "report.md").read_text()
    assert "`mimic eval --trials 4`" in md
    assert "| pick-place | plate, apple | plastic-box, banana | 2/4 (50%) |" in md
    assert "9/10 (90%)" in md and "primitive recognition 4" in md and "motion planning 1" in md
    assert (folder / "success.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # A second report replaces the first whole.
    again = ev.ReportDraft(folder)
    again.write(run_fake(2, ev.SerialRunner()), None)
    again.commit()
    assert json.loads((folder / "results.json").read_text())["tasks"][0]["trials"] == 2
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report"]


def test_a_dropped_draft_leaves_the_old_report_as_it_was(tmp_path: Path) -> None:
    folder = tmp_path / "report"
    folder.mkdir()
    (folder / "report.md").write_text("old")
    draft = ev.ReportDraft(folder)
    draft.drop()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report"]
    assert (folder / "report.md").read_text() == "old"


@pytest.mark.parametrize("case", ["missing-parent", "a-file", "foreign-files"])
def test_unusable_report_folders_are_refused(tmp_path: Path, case: str) -> None:
    if case == "missing-parent":
        folder = tmp_path / "no" / "report"
    elif case == "a-file":
        folder = tmp_path / "report"
        folder.write_text("mine")
    else:
        folder = tmp_path / "report"
        folder.mkdir()
        (folder / "thesis.tex").write_text("mine")
    before = sorted(p.name for p in tmp_path.rglob("*"))
    with pytest.raises(InputError) as err:
        ev.ReportDraft(folder)
    assert err.value.exit_code == 2
    assert sorted(p.name for p in tmp_path.rglob("*")) == before


# --- the command line --------------------------------------------------------------------------


def invoke(args: list[str], monkeypatch: pytest.MonkeyPatch, backend: FakeBackend | None = None) -> Any:
    """`mimic eval ...` in this process, on the fake backend (mimic.run not needed)."""
    from mimic.cli import app

    monkeypatch.setattr(ev, "backend_for", lambda *_, **__: backend or FakeBackend())
    monkeypatch.setattr(ev, "check_pipeline", lambda: None)
    return CliRunner().invoke(app, ["eval", *args])


def test_cli_json_is_designs_shape_with_progress_on_stderr(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    report = tmp_path / "out"
    result = invoke(
        ["--tasks", "pick-place,push-away", "--trials", "3", "--json", "--report", str(report)], monkeypatch
    )
    assert result.exit_code == 0, result.output
    doc = json.loads(result.stdout)
    assert [t["task"] for t in doc["tasks"]] == ["pick-place", "push-away"]
    for t in doc["tasks"]:
        assert set(t) >= TASK_KEYS
        assert isinstance(t["failures"], dict) and set(t["failures"]) == set(ev.CAUSES)
        assert isinstance(t["success_rate"], float) and isinstance(t["paper_success_rate"], float)
        assert all(isinstance(o, str) for o in t["demo_objects"] + t["workspace_objects"])
    assert "pick-place trial 3/3 (seed 2): ok" in result.stderr
    assert "push-away: 2/3 (67%" in result.stderr and "paper 10/10" in result.stderr
    assert json.loads((report / "results.json").read_text()) == doc


def test_cli_min_rate_gates_the_exit_status(monkeypatch: pytest.MonkeyPatch) -> None:
    assert invoke(["--tasks", "pick-place", "--trials", "3", "--min-rate", "0.6"], monkeypatch).exit_code == 0
    gated = invoke(["--tasks", "pick-place", "--trials", "3", "--min-rate", "0.7"], monkeypatch)
    assert gated.exit_code == 1 and "below --min-rate 0.7: pick-place" in gated.stderr


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--tasks", "pick-place,nope"], "known tasks: complex-1"),
        (["--trials", "0"], "--trials must be at least 1"),
        (["--jobs", "0"], "--jobs must be at least 1"),
        (["--executor", "slurm"], "unknown --executor"),
    ],
)
def test_cli_bad_input_exits_2_and_writes_nothing(
    args: list[str], needle: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    report = tmp_path / "report"
    result = subprocess.run(
        [sys.executable, "-m", "mimic", "eval", *args, "--report", str(report), "--json"],
        capture_output=True, text=True, timeout=120, cwd=REPO,
    )  # fmt: skip
    assert result.returncode == 2, result.stderr
    assert needle in result.stderr
    assert json.loads(result.stdout)["error"]["code"] in ("E101", "E102")
    assert list(tmp_path.iterdir()) == []


def test_cli_unwritable_report_exits_2_before_any_trial(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    class Counting(FakeBackend):
        def prepare(self, task: str, seed: int) -> ev.Prepared:
            raise AssertionError("no demonstration may be rendered for a report that cannot be written")

    result = invoke(
        ["--tasks", "pick-place", "--report", str(tmp_path / "no" / "r")], monkeypatch, Counting()
    )
    assert isinstance(result.exception, InputError) and result.exception.exit_code == 2  # mimic.cli: exit 2
    assert "does not exist" in result.exception.message
    assert list(tmp_path.iterdir()) == []


def test_cli_a_failure_mid_run_leaves_no_report(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    class Broken(FakeBackend):
        def prepare(self, task: str, seed: int) -> ev.Prepared:
            raise RuntimeError("renderer broke")

    result = invoke(["--tasks", "pick-place", "--report", str(tmp_path / "r")], monkeypatch, Broken())
    assert result.exit_code != 0
    assert list(tmp_path.iterdir()) == []


def test_the_backend_names_a_users_domains_folder_absolutely(tmp_path: Path) -> None:
    assert ev.backend_for(DOMAINS).domains_folder is None  # the bundled one: each node finds its own
    assert ev.backend_for(tmp_path).domains_folder == tmp_path.resolve()
    assert ev.backend_for(tmp_path, closed_loop=False).closed_loop is False


def test_the_command_loads_no_heavy_library_before_it_runs() -> None:
    code = (
        "import sys, mimic.cli, mimic.evaluate; "
        "print(sorted(m for m in ('torch', 'pybullet', 'ompl', 'ray', 'matplotlib') if m in sys.modules))"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, cwd=REPO
    )
    assert result.stdout.strip() == "[]", result.stderr
    helped = subprocess.run(
        [sys.executable, "-m", "mimic", "eval", "--help"],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=REPO,
    )
    assert helped.returncode == 0
    for option in (
        "--tasks",
        "--trials",
        "--seed",
        "--jobs",
        "--json",
        "--report",
        "--executor",
        "--address",
    ):
        assert option in helped.stdout


def test_ray_missing_is_a_clear_error(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "ray", None)  # importing it now raises ImportError
    with pytest.raises(InputError) as err:
        ev.make_runner("ray", 1, None)
    assert "pip install mimic[cluster]" in (err.value.hint or "") and err.value.exit_code == 2


# --- slow: Ray, and the real pipeline ---------------------------------------------------------


@pytest.mark.slow
def test_ray_runner_gives_the_serial_results() -> None:
    ray = pytest.importorskip("ray", reason="Ray is not installed (pip install mimic[cluster])")
    here = str(Path(__file__).resolve().parent)
    ray.init(num_cpus=1, include_dashboard=False, log_to_driver=False,
             runtime_env={"env_vars": {"PYTHONPATH": f"{here}:{REPO}"}})  # fmt: skip
    try:
        backend = FakeBackend(misread=("complex-1",))
        on_ray = run_fake(3, ev.make_runner("ray", 1, None), backend)
        assert ray.is_initialized()  # a runner that did not start Ray leaves it running
    finally:
        ray.shutdown()
    assert stable(on_ray) == stable(run_fake(3, ev.SerialRunner(), backend))


@pytest.mark.slow
def test_real_eval_end_to_end_and_independent_of_jobs(tmp_path: Path) -> None:
    def run(jobs: int, report: Path | None) -> dict[str, Any]:
        extra = ["--report", str(report)] if report else []
        result = subprocess.run(
            [sys.executable, "-m", "mimic", "eval", "--tasks", "pick-place", "--trials", "2", "--seed", "3",
             "--jobs", str(jobs), "--json", *extra],
            capture_output=True, text=True, timeout=900, cwd=REPO,
        )  # fmt: skip
        assert result.returncode == 0, result.stderr
        return json.loads(result.stdout)  # type: ignore[no-any-return]

    one = run(1, tmp_path / "report")
    (t,) = one["tasks"]
    assert set(t) >= TASK_KEYS and t["trials"] == 2 and t["paper_success_rate"] == 1.0
    assert t["demonstration"]["shown"][:3] == ["idle", "move", "pick"]
    assert (
        set(t["stage_seconds"]) >= {"sensing", "grounding", "execution"}
        or not t["demonstration"]["recognised"]
    )
    assert (tmp_path / "report" / "success.png").is_file()
    assert stable(run(2, None)) == stable(one)


@pytest.mark.slow
def test_real_eval_on_a_local_ray_instance() -> None:
    pytest.importorskip("ray", reason="Ray is not installed (pip install mimic[cluster])")
    result = subprocess.run(
        [sys.executable, "-m", "mimic", "eval", "--tasks", "pick-place", "--trials", "1", "--executor", "ray",
         "--json"],
        capture_output=True, text=True, timeout=900, cwd=REPO,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    (t,) = json.loads(result.stdout)["tasks"]
    assert t["trials"] == 1 and t["task"] == "pick-place"


def test_a_key_sequence_right_by_accident_is_not_recognised() -> None:
    # complex-1's demonstration once: a missed pick/place and a place taken for a pick gave the
    # right sequence with its segments on other steps' frames; roles read from those fail.
    keys = ["idle", "move", "pick", "move", "place"]
    labels = ["idle"] * 5 + ["move"] * 10 + ["pick"] * 10 + ["move"] * 10 + ["place"] * 10
    shown = [(g.primitive, g.start, g.end) for g in runs_of(labels)]  # what prepare() records
    assert shown == [("idle", 0, 5), ("move", 5, 15), ("pick", 15, 25), ("move", 25, 35), ("place", 35, 45)]
    close = [("idle", 0, 6), ("move", 6, 16), ("pick", 16, 26), ("move", 26, 33), ("place", 33, 45)]
    good = ev.Prepared("t", 0, {}, keys, keys, 0.0, None, 0.0, shown, close)
    assert good.recognised
    late = [("idle", 0, 6), ("move", 6, 16), ("pick", 16, 26), ("move", 26, 43), ("place", 43, 45)]
    bad = ev.Prepared("t", 0, {}, keys, keys, 0.0, None, 0.0, shown, late)
    assert not bad.recognised
    assert "wrong frames" in bad.failure() and "key primitive 5 (place)" in bad.failure()
    assert ev.Prepared("t", 0, {}, keys, keys, 0.0).recognised  # no frames known: the sequence decides
