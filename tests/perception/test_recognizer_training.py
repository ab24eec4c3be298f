"""perception.training (the generic loop) and perception.model_file, on a tiny linear model."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import torch

from perception.errors import PerceptionInputError
from perception.model_file import load_model, load_weights, save_model
from perception.training import FitConfig, fit


def _problem(seed: int = 0) -> tuple[torch.Tensor, torch.Tensor]:
    g = torch.Generator().manual_seed(seed)
    x = torch.randn(256, 4, generator=g)
    y = (x[:, 0] + x[:, 1] > 0).long()
    return x, y


def _run(tmp_path: Path, epochs: int, resume: bool = False, patience: int = 0, lr: float = 0.1):
    torch.manual_seed(0)
    x, y = _problem()
    model = torch.nn.Linear(4, 2)
    opt = torch.optim.SGD(model.parameters(), lr=lr)

    def batches(epoch: int) -> list[tuple[torch.Tensor, torch.Tensor]]:
        g = torch.Generator().manual_seed(epoch)
        order = torch.randperm(len(x), generator=g)
        return [(x[order[i : i + 32]], y[order[i : i + 32]]) for i in range(0, len(x), 32)]

    def step(batch: tuple[torch.Tensor, torch.Tensor]) -> float:
        opt.zero_grad()
        loss = torch.nn.functional.cross_entropy(model(batch[0]), batch[1])
        loss.backward()
        opt.step()
        return loss.item()

    def validate() -> float:
        return float((model(x).argmax(1) == y).float().mean())

    cfg = FitConfig(epochs=epochs, run_dir=tmp_path, patience=patience, resume=resume, progress=False)
    return model, fit(model, opt, batches, step, validate, cfg, settings={"lr": lr})


def test_fit_learns_and_writes_its_files(tmp_path: Path) -> None:
    _, result = _run(tmp_path, epochs=5)
    assert result.best_metric > 0.9 and len(result.history) == 5
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert metrics["best_epoch"] == result.best_epoch and len(metrics["epochs"]) == 5
    assert json.loads((tmp_path / "config.json").read_text())["settings"] == {"lr": 0.1}
    assert (tmp_path / "checkpoint.pt").exists()


def test_resume_continues_where_it_stopped_and_matches_a_fresh_run(tmp_path: Path) -> None:
    fresh, _ = _run(tmp_path / "fresh", epochs=4)
    _run(tmp_path / "split", epochs=2)
    resumed, result = _run(tmp_path / "split", epochs=4, resume=True)
    assert result.resumed_from == 2 and [h.epoch for h in result.history] == [1, 2, 3, 4]
    for a, b in zip(fresh.state_dict().values(), resumed.state_dict().values(), strict=True):
        assert torch.allclose(a, b)


def test_resume_refuses_a_checkpoint_of_other_settings(tmp_path: Path) -> None:
    _run(tmp_path, epochs=1)
    with pytest.raises(PerceptionInputError, match="other training settings"):
        _run(tmp_path, epochs=2, resume=True, lr=0.5)


def test_early_stopping_stops_after_patience_epochs_without_gain(tmp_path: Path) -> None:
    _, result = _run(tmp_path, epochs=50, patience=2, lr=0.0)  # lr 0: the metric never improves
    assert result.stopped_early and len(result.history) == 3 and result.best_epoch == 1


def test_model_file_round_trip(tmp_path: Path) -> None:
    net = torch.nn.Linear(3, 2)
    path = tmp_path / "m.pt"
    save_model(path, "recognizer", 1, {"inputs": 3, "classes": ["a", "b"]}, net.state_dict())
    loaded = load_model(path, "recognizer", max_version=1)
    assert loaded.config == {"inputs": 3, "classes": ["a", "b"]} and loaded.version == 1
    other = torch.nn.Linear(3, 2)
    load_weights(other, loaded)
    assert torch.equal(other.weight, net.weight)


@pytest.mark.parametrize(
    ("content", "match"),
    [
        (None, "not found"),
        (b"this is not a torch file", "not a readable model file"),
        ("wrong-kind", "segmenter model, not a recognizer"),
        ("future", "version 9"),
        ("not-dict", "not a mimic model file"),
    ],
)
def test_bad_model_files_are_input_errors(tmp_path: Path, content: object, match: str) -> None:
    path = tmp_path / "m.pt"
    if isinstance(content, bytes):
        path.write_bytes(content)
    elif content == "wrong-kind":
        save_model(path, "segmenter", 1, {}, {})
    elif content == "future":
        save_model(path, "recognizer", 9, {}, {})
    elif content == "not-dict":
        torch.save([1, 2, 3], path)
    with pytest.raises(PerceptionInputError, match=match) as err:
        load_model(path, "recognizer", max_version=1)
    assert err.value.exit_code == 2 and str(path) in err.value.render()


def test_a_pickled_object_is_refused_not_run(tmp_path: Path) -> None:
    path = tmp_path / "evil.pt"
    torch.save({"kind": "recognizer", "version": 1, "config": {"x": Path("/")}, "state_dict": {}}, path)
    with pytest.raises(PerceptionInputError, match="not a readable model file"):
        load_model(path, "recognizer", max_version=1)


def test_weights_that_do_not_fit_are_input_errors(tmp_path: Path) -> None:
    path = tmp_path / "m.pt"
    save_model(path, "recognizer", 1, {}, torch.nn.Linear(3, 2).state_dict())
    with pytest.raises(PerceptionInputError, match="do not fit"):
        load_weights(torch.nn.Linear(4, 2), load_model(path, "recognizer", max_version=1))


def test_a_spent_time_budget_starts_no_new_epoch(tmp_path: Path) -> None:
    torch.manual_seed(0)
    model = torch.nn.Linear(1, 1)
    opt = torch.optim.SGD(model.parameters(), lr=0.0)
    cfg = FitConfig(epochs=10, run_dir=tmp_path, patience=0, progress=False, max_seconds=0.0)
    result = fit(model, opt, lambda e: [0], lambda b: 0.0, lambda: 1.0, cfg)
    assert len(result.history) == 1 and result.stopped_early


def test_a_budget_spent_mid_epoch_ends_that_epoch_after_its_batch(tmp_path: Path) -> None:
    import time

    model = torch.nn.Linear(1, 1)
    opt = torch.optim.SGD(model.parameters(), lr=0.0)
    done: list[int] = []

    def slow_step(b: int) -> float:
        done.append(b)
        time.sleep(0.05)
        return 1.0

    cfg = FitConfig(epochs=3, run_dir=tmp_path, patience=0, progress=False, max_seconds=0.12)
    result = fit(model, opt, lambda e: list(range(100)), slow_step, lambda: 1.0, cfg)
    assert len(result.history) == 1 and result.stopped_early
    assert 2 <= len(done) <= 5  # not the hundred batches of the epoch
