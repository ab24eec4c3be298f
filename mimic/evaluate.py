"""`mimic eval`: the paper's Tables I and II in simulation, task by task, trial by trial.

For each task its demonstration is rendered afresh from the seed and perceived once; then N trials
run the whole pipeline (sensing, grounding, planning, execution) on the task's workspace objects
placed at random, trial i from seed SEED + i. A wrong perception (the key primitives perceived are
not the ones the video shows, or an acting one lies on other frames than the video shows it, or
perception fails) is the paper's primitive-recognition failure: it fails every trial of that task,
which then do not run.

The work is a list of jobs that do not depend on how they are run: serially, in a process pool
(`--jobs`, each process with its own pybullet client), or on a Ray cluster. What a job does comes
from a `Backend` passed in (the real one drives mimic.run; tests pass a fake), so results are the
same for any number of jobs as long as the backend is deterministic in its seeds.
"""

from __future__ import annotations

import math
import os
import shutil
import signal
import sys
import tempfile
import time
from collections import deque
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

from kb.errors import InputError
from mimic.config import BUNDLED_DOMAINS

# DESIGN.md's fixed set of failure causes (mimic.run.FAILURE_CAUSES), and the paper's words for them.
CAUSES = ("recognition", "detection", "grounding", "motion", "grasp", "pour", "other")
CAUSE_WORDS = {
    "recognition": "primitive recognition",
    "detection": "object detection",
    "grounding": "grounding",
    "motion": "motion planning",
    "grasp": "grasp physics",
    "pour": "pour physics",
    "other": "other",
}
# The paper's real-robot results, (successes, trials): Tables I and II.
PAPER = {
    "pick-place": (10, 10),
    "push-away": (10, 10),
    "open-bottle": (9, 10),
    "pour-water": (9, 10),
    "deliver-object": (10, 10),
    "complex-1": (9, 10),
    "complex-2": (9, 10),
}
EXECUTORS = ("local", "ray")
RAY_HINT = "install the cluster extra: `pip install mimic[cluster]` (or `pip install 'ray>=2.9'`)"
Z95 = 1.959963984540054  # the standard normal's 97.5% quantile
REPORT_FILES = ("report.md", "results.json", "success.png")


# --- jobs and their results --------------------------------------------------------------------


@dataclass(frozen=True)
class TrialJob:
    task: str
    index: int
    seed: int


@dataclass
class Prepared:
    """A task's demonstration, rendered and perceived once for all its trials."""

    task: str
    seed: int
    demo: Any  # what the backend's trials take (the perceive document); None when perception failed
    shown: list[str]  # key primitives the video shows (the renderer's labels)
    perceived: list[str]  # key primitives perception found
    seconds: float  # rendering and perception
    error: str | None = None  # why perception failed, if it raised
    perception_seconds: float = 0.0  # perception alone (the pipeline's first stage, once per task)
    # (primitive, start, end exclusive) frames of each key primitive: shown (the renderer's labels)
    # and perceived; empty when not known (then the sequences alone are compared)
    shown_segments: list[tuple[str, int, int]] = field(default_factory=list)
    perceived_segments: list[tuple[str, int, int]] = field(default_factory=list)

    @property
    def recognised(self) -> bool:
        return self.error is None and self.perceived == self.shown and self.misplaced() is None

    def misplaced(self) -> str | None:
        """The first acting key primitive whose perceived frames miss the shown ones (overlap below
        MIN_SEGMENT_IOU, MS-TCN's F1@50 test): a sequence right by accident is no recognition."""
        if not self.shown_segments or len(self.shown_segments) != len(self.perceived_segments):
            return None
        for k, (shown, seen) in enumerate(zip(self.shown_segments, self.perceived_segments, strict=True)):
            if shown[0] in ("idle", "move"):
                continue
            if segment_iou(shown, seen) < MIN_SEGMENT_IOU:
                return (
                    f"key primitive {k + 1} ({shown[0]}) perceived at frames {seen[1]}-{seen[2] - 1}, "
                    f"shown at {shown[1]}-{shown[2] - 1}"
                )
        return None

    def failure(self) -> str:
        if self.error is not None:
            return f"perception failed: {self.error}"
        if self.perceived == self.shown:
            return f"perceived the right key primitives at the wrong frames: {self.misplaced()}"
        return f"perceived [{' '.join(self.perceived)}] but the video shows [{' '.join(self.shown)}]"


MIN_SEGMENT_IOU = 0.5


def segment_iou(a: tuple[str, int, int], b: tuple[str, int, int]) -> float:
    """Overlap of two frame ranges (start, end exclusive) over their union."""
    inter = max(0, min(a[2], b[2]) - max(a[1], b[1]))
    union = max(a[2], b[2]) - min(a[1], b[1])
    return inter / union if union > 0 else 0.0


@dataclass
class TrialRecord:
    task: str
    index: int
    seed: int
    success: bool
    cause: str | None  # one of CAUSES on failure, None on success
    reason: str
    stages: dict[str, float] = field(default_factory=dict)  # wall seconds per pipeline stage
    seconds: float = 0.0
    sim_seconds: float = 0.0  # simulated seconds: what the trial takes in real time on the arm
    ran: bool = True  # False when a recognition failure decided the trial without running it

    def to_json(self) -> dict[str, Any]:
        return {
            "index": self.index,
            "seed": self.seed,
            "success": self.success,
            "cause": self.cause,
            "reason": self.reason,
            "ran": self.ran,
            "stages": {k: round(v, 3) for k, v in self.stages.items()},
            "seconds": round(self.seconds, 3),
            "sim_seconds": round(self.sim_seconds, 2),
        }


def normal_cause(cause: str | None, success: bool) -> str | None:
    """A cause from the fixed set: None on success, `other` for a missing or unknown one."""
    if success:
        return None
    return cause if cause in CAUSES else "other"


class Backend(Protocol):
    """What a job does. It must pickle (it travels to worker processes), and its results must
    depend only on the task and the seeds, never on which process runs them."""

    def init_worker(self) -> None: ...

    def prepare(self, task: str, seed: int) -> Prepared: ...

    def trial(self, prepared: Prepared, job: TrialJob) -> TrialRecord: ...


def plan_jobs(tasks: Sequence[str], trials: int, seed: int) -> list[TrialJob]:
    """Every trial of every task, in report order; trial i of each task has seed SEED + i."""
    return [TrialJob(task, i, seed + i) for task in tasks for i in range(trials)]


# --- the real backend: render, perceive, then mimic.run's whole pipeline ------------------------

# As `mimic sim demonstrate` (and `make demo`) render. At 15 fps, the recogniser's own rate, complex-1's
# box delivery went unseen on seeds 0 and 1 (its last pick and place); at 30 fps seed 0 reads right.
DEMO_FPS = 30
DEMO_ATTEMPTS = 3  # a seed whose rendering cannot show the script is followed by the next seeds


@dataclass(frozen=True)
class PipelineBackend:
    # None: the bundled domains of wherever the job runs (a cluster node's own installation);
    # a folder of the user's must be at the same absolute path on every node.
    domains_folder: Path | None = None
    fps: int = DEMO_FPS
    closed_loop: bool = True

    @property
    def domains(self) -> Path:
        return BUNDLED_DOMAINS if self.domains_folder is None else self.domains_folder

    def init_worker(self) -> None:
        import torch

        from mimic.simulate import quiet_imports

        quiet_imports()  # pybullet's banner and OMPL's log stay out of the progress
        torch.set_num_threads(1)  # one process a core: threads inside would only fight each other

    def prepare(self, task: str, seed: int) -> Prepared:
        from mimic.demonstrations import DemonstrationFailed, render_script, script_of_task, write_video

        t0 = time.perf_counter()
        script = script_of_task(task, self.domains)
        for attempt in range(DEMO_ATTEMPTS):
            try:
                rendered = render_script(script, seed=seed + attempt, fps=self.fps, domains=self.domains)
                break
            except DemonstrationFailed:
                if attempt == DEMO_ATTEMPTS - 1:
                    raise
        from mimic.run import perceive_demo
        from perception.window_filter import runs_of

        # A folder of the process's own, gone after perception: on a cluster no folder is shared.
        with tempfile.TemporaryDirectory(prefix="mimic-eval-") as folder:
            video = Path(folder) / f"{task}.mp4"
            write_video(video, rendered.frames, self.fps)
            shown = list(rendered.key_primitives)
            t1 = time.perf_counter()
            try:
                demo = perceive_demo(video).to_json()  # the perceive document: plain data, pickles cheaply
            except Exception as exc:  # noqa: BLE001 - perception failing is the recognition failure
                now = time.perf_counter()
                return Prepared(task, seed + attempt, None, shown, [], now - t0, str(exc), now - t1)
        now = time.perf_counter()
        perceived = list(demo["key_primitives"])
        seen = [(str(g["primitive"]), int(g["start"]), int(g["end"])) for g in demo.get("segments", [])]
        return Prepared(
            task,
            seed + attempt,
            demo,
            shown,
            perceived,
            now - t0,
            None,
            now - t1,
            [(g.primitive, g.start, g.end) for g in runs_of(rendered.labels)],
            seen,
        )

    def trial(self, prepared: Prepared, job: TrialJob) -> TrialRecord:
        from mimic.run import run_pipeline

        t0 = time.perf_counter()
        result = run_pipeline(
            prepared.demo,
            task=_task(job.task, self.domains),
            scene=None,
            seed=job.seed,
            closed_loop=self.closed_loop,
        )
        return TrialRecord(
            job.task,
            job.index,
            job.seed,
            bool(result.success),
            result.cause,
            result.reason,
            {k: float(v) for k, v in result.stages.items() if k != "perception"},  # perception: once per task
            time.perf_counter() - t0,
            float(result.sim_seconds),
        )


_tasks: dict[tuple[str, Path], Any] = {}


def _task(name: str, domains: Path) -> Any:
    from mimic.tasks import load_task

    if (name, domains) not in _tasks:
        _tasks[(name, domains)] = load_task(name, domains)
    return _tasks[(name, domains)]


def backend_for(domains: Path, closed_loop: bool = True) -> PipelineBackend:
    """The real backend, its domains folder as the workers will find it (absolute, or the bundled one)."""
    folder = Path(domains).resolve()
    return PipelineBackend(None if folder == BUNDLED_DOMAINS.resolve() else folder, closed_loop=closed_loop)


def check_pipeline() -> None:
    """The real backend needs mimic.run (the whole pipeline); say so before anything runs."""
    import importlib.util

    from kb.errors import KBError

    if importlib.util.find_spec("mimic.run") is None:
        raise KBError(
            "mimic eval needs mimic.run (the whole pipeline), which this installation lacks", None, "E204"
        )


# --- running the jobs: serially, in processes, or on Ray --------------------------------------

_worker_ready: set[str] = set()  # the backends (by repr) whose init_worker ran in this process


def _ignore_sigint() -> None:
    # Ctrl-C reaches the whole process group; the driver alone answers it (and stops the pool).
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _ready(backend: Backend) -> None:
    # Every job arrives with its own unpickled copy of the backend: equal copies share one init.
    key = f"{type(backend).__module__}.{type(backend).__qualname__}:{backend!r}"
    if key not in _worker_ready:
        backend.init_worker()
        _worker_ready.add(key)


def _prepare(backend: Backend, task: str, seed: int) -> Prepared:
    _ready(backend)
    return backend.prepare(task, seed)


def _trial(backend: Backend, prepared: Prepared, job: TrialJob) -> TrialRecord:
    _ready(backend)
    t0 = time.perf_counter()
    try:
        record = backend.trial(prepared, job)
    except Exception as exc:  # noqa: BLE001 - one trial's crash is a failed trial, not a lost evaluation
        record = TrialRecord(
            job.task, job.index, job.seed, False, "other", f"error: {type(exc).__name__}: {exc}"
        )
    record.cause = normal_cause(record.cause, record.success)
    record.seconds = record.seconds or time.perf_counter() - t0
    return record


class Runner(Protocol):
    # At most this many trials handed over at once (None: all): a serial runner runs a job as it
    # is submitted, so one at a time lets each trial's line out as it ends, not a task's at once.
    capacity: int | None

    def submit(self, fn: Callable[..., Any], *args: Any) -> Future[Any]: ...

    def close(self, cancel: bool) -> None: ...


class SerialRunner:
    """Runs each job as it is submitted, here: --jobs 1, and the reference for the others."""

    capacity: int | None = 1

    def submit(self, fn: Callable[..., Any], *args: Any) -> Future[Any]:
        future: Future[Any] = Future()
        try:
            future.set_result(fn(*args))
        except Exception as exc:  # noqa: BLE001 - handed back through the future, as a pool does
            future.set_exception(exc)
        return future

    def close(self, cancel: bool) -> None:
        pass


class ProcessRunner:
    """A pool of fresh interpreters (spawn: no pybullet or torch state is ever inherited)."""

    def __init__(self, jobs: int) -> None:
        import multiprocessing

        self.capacity: int | None = 2 * jobs  # a trial queued behind each running one: no worker idles
        self.pool = ProcessPoolExecutor(
            max_workers=jobs, mp_context=multiprocessing.get_context("spawn"), initializer=_ignore_sigint
        )

    def submit(self, fn: Callable[..., Any], *args: Any) -> Future[Any]:
        return self.pool.submit(fn, *args)

    def close(self, cancel: bool) -> None:
        if not cancel:
            self.pool.shutdown(wait=True)
            return
        # Stopped (Ctrl-C, an error): the trials under way are not waited for.
        workers = list(getattr(self.pool, "_processes", {}).values())
        self.pool.shutdown(wait=False, cancel_futures=True)
        for process in workers:
            process.terminate()


class RayRunner:
    """The same jobs as Ray tasks, one CPU each, on the cluster at `address` (RAY_ADDRESS when None;
    a local instance when neither is given)."""

    def __init__(self, address: str | None, jobs: int | None = None) -> None:
        ray = import_ray()
        self.ray = ray
        self.started = not ray.is_initialized()
        if self.started:
            kwargs: dict[str, Any] = {
                "address": address,
                "log_to_driver": False,
                "include_dashboard": False,
                "logging_level": "WARNING",
            }
            if address is None and not os.environ.get("RAY_ADDRESS") and jobs is not None:
                kwargs["num_cpus"] = jobs  # a local instance gets as many CPUs as --jobs asks for
            try:
                ray.init(**kwargs)
            except ConnectionError as exc:
                raise InputError(
                    f"cannot reach the Ray cluster at {address or os.environ.get('RAY_ADDRESS')}: {exc}",
                    "check --address (or RAY_ADDRESS), e.g. ray://head:10001 or auto",
                    "E203",
                ) from None
        self.remote: dict[Callable[..., Any], Any] = {}
        self.capacity: int | None = None  # the cluster schedules them

    def submit(self, fn: Callable[..., Any], *args: Any) -> Future[Any]:
        if fn not in self.remote:
            self.remote[fn] = self.ray.remote(num_cpus=1)(fn)
        return self.remote[fn].remote(*args).future()  # type: ignore[no-any-return]

    def close(self, cancel: bool) -> None:
        if self.started:
            self.ray.shutdown()


def import_ray() -> Any:
    try:
        import ray
    except ImportError:
        raise InputError("--executor ray needs Ray, which is not installed", RAY_HINT, "E202") from None
    return ray


def make_runner(executor: str, jobs: int, address: str | None) -> Runner:
    if executor == "ray":
        return RayRunner(address, jobs if address is None else None)
    return SerialRunner() if jobs == 1 else ProcessRunner(jobs)


Progress = Callable[[str], None]


def run_jobs(
    backend: Backend,
    tasks: Sequence[str],
    trials: int,
    seed: int,
    runner: Runner,
    progress: Progress | None = None,
) -> tuple[dict[str, Prepared], list[TrialRecord]]:
    """Prepare each task's demonstration, then run its trials as soon as it is ready.

    Returns the prepared demonstrations and every trial's record, in plan order whatever order
    they finished in (so any runner gives the same list).
    """
    say = progress or (lambda _text: None)
    jobs = plan_jobs(tasks, trials, seed)
    by_task: dict[str, list[TrialJob]] = {t: [j for j in jobs if j.task == t] for t in tasks}
    prepared: dict[str, Prepared] = {}
    records: dict[TrialJob, TrialRecord] = {}
    pending: dict[Future[Any], tuple[str, Any]] = {}
    done_count = {t: 0 for t in tasks}

    queued: deque[tuple[Prepared, TrialJob]] = deque()
    capacity = getattr(runner, "capacity", None)

    def launch(kind: str, key: Any, fn: Callable[..., Any], *args: Any) -> None:
        future = runner.submit(fn, *args)
        pending[future] = (kind, key)

    def fill() -> None:
        while queued and (capacity is None or sum(k == "trial" for k, _ in pending.values()) < capacity):
            prep, job = queued.popleft()
            launch("trial", job, _trial, backend, prep, job)

    cancelled = True
    try:
        for task in tasks:
            launch("prepare", task, _prepare, backend, task, seed)
        while pending:
            finished, _ = wait(list(pending), return_when=FIRST_COMPLETED)
            for future in [f for f in pending if f in finished]:  # in submission order: a stable log
                kind, key = pending.pop(future)
                result = future.result()
                if kind == "prepare":
                    prep: Prepared = result
                    prepared[key] = prep
                    if prep.recognised:
                        seen = " ".join(prep.perceived)
                        say(f"{key}: demonstration perceived in {prep.seconds:.1f} s: {seen}")
                        queued.extend((prep, job) for job in by_task[key])
                    else:
                        say(f"{key}: {prep.failure()}: all {trials} trials fail (recognition)")
                        for job in by_task[key]:
                            records[job] = TrialRecord(
                                job.task, job.index, job.seed, False, "recognition", prep.failure(), ran=False
                            )
                else:
                    record: TrialRecord = result
                    records[key] = record
                    done_count[record.task] += 1
                    verdict = "ok" if record.success else f"FAILED ({CAUSE_WORDS[record.cause or 'other']})"
                    say(
                        f"{record.task} trial {done_count[record.task]}/{trials} (seed {record.seed}): "
                        f"{verdict}: {record.reason}"
                    )
            fill()
        cancelled = False
    finally:
        runner.close(cancel=cancelled)
    return prepared, [records[j] for j in jobs]


# --- aggregation -------------------------------------------------------------------------------


def wilson(successes: int, trials: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval for a binomial rate: sound at 0/N and N/N, unlike the normal one."""
    if trials <= 0:
        return (0.0, 1.0)
    p = successes / trials
    denom = 1 + z * z / trials
    centre = (p + z * z / (2 * trials)) / denom
    half = z * math.sqrt(p * (1 - p) / trials + z * z / (4 * trials * trials)) / denom
    # At 0/N and N/N the bound is exactly 0 or 1; rounding must not move the rate outside it.
    lo = 0.0 if successes == 0 else max(0.0, centre - half)
    hi = 1.0 if successes == trials else min(1.0, centre + half)
    return (lo, hi)


def task_summary(task: Any, prepared: Prepared | None, records: Sequence[TrialRecord]) -> dict[str, Any]:
    """One entry of the `mimic eval --json` document's `tasks` (DESIGN.md), with our extra keys."""
    n = len(records)
    k = sum(r.success for r in records)
    failures = dict.fromkeys(CAUSES, 0)
    for r in records:
        if not r.success:
            failures[normal_cause(r.cause, False) or "other"] += 1
    paper = PAPER.get(task.name)
    lo, hi = wilson(k, n)
    ran = [r for r in records if r.ran]
    stage_names = sorted({s for r in ran for s in r.stages})
    entry: dict[str, Any] = {
        "task": task.name,
        "demo_objects": list(task.demo_objects),
        "workspace_objects": list(task.workspace_objects),
        "trials": n,
        "successes": k,
        "success_rate": round(k / n, 4) if n else 0.0,
        "paper_success_rate": round(paper[0] / paper[1], 4) if paper else None,
        "failures": failures,
        # Extra keys (DESIGN.md allows additions): the interval, the paper's counts, the details.
        "interval_95": [round(lo, 4), round(hi, 4)],
        "paper": {"successes": paper[0], "trials": paper[1]} if paper else None,
        "demonstration": None
        if prepared is None
        else {
            "seed": prepared.seed,
            "shown": prepared.shown,
            "perceived": prepared.perceived,
            "recognised": prepared.recognised,
            "seconds": round(prepared.seconds, 2),
        },
        # Mean seconds a trial spends in each stage; perception once for the task, shared by its trials.
        "stage_seconds": ({"perception": round(prepared.perception_seconds, 3)} if prepared else {})
        | {s: round(sum(r.stages.get(s, 0.0) for r in ran) / len(ran), 3) for s in stage_names},
        "sim_seconds": round(sum(r.sim_seconds for r in ran) / len(ran), 2) if ran else None,
        "results": [r.to_json() for r in records],
    }
    return entry


def summarise(
    tasks: Sequence[Any], prepared: dict[str, Prepared], records: Sequence[TrialRecord], **meta: Any
) -> dict[str, Any]:
    doc: dict[str, Any] = {
        "tasks": [
            task_summary(t, prepared.get(t.name), [r for r in records if r.task == t.name]) for t in tasks
        ]
    }
    doc.update(meta)
    return doc


def below(doc: dict[str, Any], min_rate: float) -> list[str]:
    """The tasks whose success rate is under `min_rate`."""
    return [t["task"] for t in doc["tasks"] if t["success_rate"] < min_rate]


# --- checking the input ------------------------------------------------------------------------


def resolve_tasks(spec: str, domains: Path = BUNDLED_DOMAINS) -> list[Any]:
    """`all` (the paper's seven, then any other task file) or NAME,NAME: every name checked first."""
    from mimic.tasks import list_tasks, load_task

    known = list_tasks(domains)
    if spec.strip() == "all":
        names = [t for t in PAPER if t in known] + [t for t in known if t not in PAPER]
    else:
        names = [n.strip() for n in spec.split(",") if n.strip()]
        if not names:
            raise InputError("--tasks is empty", f"give `all` or names from: {', '.join(known)}", "E101")
        unknown = [n for n in names if n not in known]
        if unknown:
            raise InputError(
                f"unknown task{'s' if len(unknown) > 1 else ''} {', '.join(unknown)} in --tasks",
                f"known tasks: {', '.join(known)} (or `all`)",
                "E101",
            )
        names = list(dict.fromkeys(names))  # a name given twice is evaluated once
    if not names:
        raise InputError(f"no task files in {Path(domains) / 'tasks'}", None, "E101")
    return [load_task(n, domains) for n in names]


def check_options(
    trials: int, jobs: int, seed: int, executor: str, address: str | None, min_rate: float | None
) -> None:
    if trials < 1:
        raise InputError(f"--trials must be at least 1, got {trials}", None, "E102")
    if jobs < 1:
        raise InputError(f"--jobs must be at least 1, got {jobs}", None, "E102")
    if seed < 0:
        raise InputError(f"--seed must be 0 or more, got {seed}", "give a whole number >= 0", "E102")
    if executor not in EXECUTORS:
        raise InputError(f"unknown --executor {executor!r}", f"use one of: {', '.join(EXECUTORS)}", "E102")
    if address is not None and executor != "ray":
        raise InputError("--address is for --executor ray", "add --executor ray, or drop --address", "E102")
    if min_rate is not None and not 0.0 <= min_rate <= 1.0:
        raise InputError(f"--min-rate must be between 0 and 1, got {min_rate}", "e.g. --min-rate 0.9", "E102")


# --- the report folder: built aside, renamed into place -----------------------------------------


class ReportDraft:
    """A report folder written under a temporary name beside its final place, then swapped in.

    Made before any trial runs, so an unwritable place costs nothing; dropped on any failure, so
    the folder is either the old one untouched or the whole new report.
    """

    def __init__(self, folder: Path) -> None:
        self.folder = folder
        parent = folder.parent if str(folder.parent) else Path(".")
        if folder.exists() and not folder.is_dir():
            raise InputError(f"--report {folder} is a file, not a folder", "give a folder path", "E103")
        if folder.is_dir():
            foreign = sorted(p.name for p in folder.iterdir() if p.name not in REPORT_FILES)
            if foreign:
                raise InputError(
                    f"--report {folder} holds files that are not a report's ({', '.join(foreign[:5])})",
                    "give a new folder, or an earlier report's folder (it is replaced)",
                    "E103",
                )
        if not parent.is_dir():
            raise InputError(
                f"cannot write the report: folder {parent} does not exist", "create it first", "E103"
            )
        try:
            self.tmp = Path(tempfile.mkdtemp(prefix=f".{folder.name}.", suffix=".part", dir=parent))
        except OSError as exc:
            raise InputError(f"cannot write the report in {parent}: {exc.strerror}", None, "E103") from None
        umask = os.umask(0)
        os.umask(umask)
        self.tmp.chmod(0o777 & ~umask)  # mkdtemp's folder is private; the report is an ordinary folder

    def write(self, doc: dict[str, Any], argv: Sequence[str] | None = None) -> None:
        import json

        (self.tmp / "results.json").write_text(json.dumps(doc, indent=2, ensure_ascii=False) + "\n")
        plot(doc, self.tmp / "success.png")
        (self.tmp / "report.md").write_text(markdown(doc, argv))

    def commit(self) -> None:
        old = None
        if self.folder.exists():
            old = self.folder.with_name(self.tmp.name.replace(".part", ".old"))
            self.folder.rename(old)
        self.tmp.rename(self.folder)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)

    def drop(self) -> None:
        shutil.rmtree(self.tmp, ignore_errors=True)


def _pct(rate: float) -> str:
    return f"{100 * rate:.0f}%"


def markdown(doc: dict[str, Any], argv: Sequence[str] | None = None) -> str:
    """report.md: the table of Tables I and II, ours beside the paper's, and what failed."""
    lines = ["# mimic eval: the paper's Tables I and II in simulation", ""]
    if argv is not None:
        lines += [f"`mimic {' '.join(argv)}`", ""]
    lines += [
        f"Seed {doc.get('seed')}: each demonstration rendered from it and perceived once; trial i on the "
        "workspace objects placed at random from seed + i, through the whole pipeline. Ours: successes of "
        "trials with the Wilson 95% interval; the paper's: 10 trials on the real UR5.",
        "",
        "| task | demonstration objects | workspace objects | ours | 95% interval | paper "
        "| failures by cause |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for t in doc["tasks"]:
        lo, hi = t["interval_95"]
        paper = t["paper"]
        paper_text = (
            f"{paper['successes']}/{paper['trials']} ({_pct(t['paper_success_rate'])})" if paper else "—"
        )
        causes = ", ".join(f"{CAUSE_WORDS[c]} {n}" for c, n in t["failures"].items() if n) or "none"
        lines.append(
            f"| {t['task']} | {', '.join(t['demo_objects'])} | {', '.join(t['workspace_objects'])} | "
            f"{t['successes']}/{t['trials']} ({_pct(t['success_rate'])}) | {_pct(lo)}–{_pct(hi)} | "
            f"{paper_text} | {causes} |"
        )
    lines += ["", "![our success rate beside the paper's](success.png)", ""]
    failed = [(t["task"], r) for t in doc["tasks"] for r in t["results"] if not r["success"]]
    if failed:
        lines += ["## Failed trials", "", "| task | seed | cause | reason |", "| --- | --- | --- | --- |"]
        for task, r in failed:
            reason = r["reason"].replace("|", "/").replace("\n", " ")
            lines.append(f"| {task} | {r['seed']} | {CAUSE_WORDS[r['cause'] or 'other']} | {reason} |")
        lines.append("")
    lines += [
        "Causes, in the paper's terms: primitive recognition (the demonstration's key primitives misread: "
        "every trial of the task fails), object detection (the workspace image misread), grounding (no or a "
        "wrong plan), motion planning (no collision-free path or IK), grasp physics and pour physics (the "
        "object slipped, fell or spilled), other.",
        "",
    ]
    return "\n".join(lines)


def _bars(rates: Sequence[float], intervals: Sequence[tuple[float, float]]) -> list[list[float]]:
    """matplotlib's asymmetric error bars: distances below and above each rate."""
    pairs = list(zip(rates, intervals, strict=True))
    return [[max(0.0, r - lo) for r, (lo, _) in pairs], [max(0.0, hi - r) for r, (_, hi) in pairs]]


def plot(doc: dict[str, Any], path: Path) -> None:
    """success.png: per task our rate with its 95% interval beside the paper's (its interval too)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tasks = doc["tasks"]
    xs = list(range(len(tasks)))
    ours = [t["success_rate"] for t in tasks]
    ours_err = _bars(ours, [tuple(t["interval_95"]) for t in tasks])
    paper = [t["paper_success_rate"] if t["paper"] else 0.0 for t in tasks]
    paper_ci = [
        wilson(t["paper"]["successes"], t["paper"]["trials"]) if t["paper"] else (0.0, 0.0) for t in tasks
    ]
    paper_err = _bars(paper, paper_ci)
    width = 0.38
    fig, ax = plt.subplots(figsize=(max(6.0, 1.3 * len(tasks) + 2), 4.4))
    n = tasks[0]["trials"] if tasks else 0
    ax.bar([x - width / 2 for x in xs], ours, width, yerr=ours_err, capsize=3, color="#4e79a7",
           label=f"ours (simulation, {n} trials)")  # fmt: skip
    ax.bar([x + width / 2 for x in xs], paper, width, yerr=paper_err, capsize=3, color="#bab0ac",
           label="paper (real UR5, 10 trials)")  # fmt: skip
    for x, t in zip(xs, tasks, strict=True):  # the counts, under the bars' tops
        ax.text(
            x - width / 2,
            0.02,
            f"{t['successes']}/{t['trials']}",
            ha="center",
            fontsize=8,
            color="white" if t["success_rate"] > 0.1 else "black",
        )
        if t["paper"]:
            ax.text(
                x + width / 2,
                0.02,
                f"{t['paper']['successes']}/{t['paper']['trials']}",
                ha="center",
                fontsize=8,
            )
    ax.set_xticks(xs, [t["task"] for t in tasks], rotation=20, ha="right")
    ax.set_ylim(0, 1.25)
    ax.set_yticks([0, 0.2, 0.4, 0.6, 0.8, 1.0])
    ax.set_ylabel("success rate (95% Wilson interval)")
    ax.legend(loc="upper center", ncol=2, fontsize=8, frameon=False)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


# --- the whole evaluation ----------------------------------------------------------------------


def evaluate(
    tasks: Sequence[Any],
    *,
    trials: int,
    seed: int,
    backend: Backend,
    runner: Runner,
    progress: Progress | None = None,
) -> dict[str, Any]:
    """Run every task's trials and return the `mimic eval --json` document."""
    t0 = time.perf_counter()
    prepared, records = run_jobs(backend, [t.name for t in tasks], trials, seed, runner, progress)
    return summarise(tasks, prepared, records, seed=seed, seconds=round(time.perf_counter() - t0, 1))


def stderr_progress(text: str) -> None:
    sys.stderr.write(text.rstrip("\n") + "\n")
    sys.stderr.flush()


def tasks_of(names: Iterable[str], domains: Path = BUNDLED_DOMAINS) -> list[Any]:
    """Task objects for names already known to exist (tests and benches)."""
    from mimic.tasks import load_task

    return [load_task(n, domains) for n in names]
