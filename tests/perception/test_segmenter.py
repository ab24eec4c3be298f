"""The instance segmenter: training targets, decoding touching instances, a tiny training that learns."""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np
import pytest
import torch

from perception import segmenter
from perception.errors import PerceptionInputError
from perception.segmenter import LearnedDetector, SegmenterConfig, build_network, decode
from perception.train_segmenter import read_manifest, targets, train_segmenter

COLOURS = {"red-disc": (200, 30, 30), "blue-bar": (30, 60, 210)}


def two_touching_discs() -> np.ndarray:
    masks = np.zeros((128, 128), np.uint16)
    layer = np.zeros_like(masks, dtype=np.uint8)
    cv2.circle(layer, (50, 64), 14, 1, -1)
    masks[layer > 0] = 1
    layer[:] = 0
    cv2.circle(layer, (77, 64), 14, 1, -1)
    masks[(layer > 0) & (masks == 0)] = 2
    return masks


def test_targets_put_one_peak_per_instance_and_offsets_to_it() -> None:
    masks = two_touching_discs()
    t = targets(masks, [1, 2], [0, 0], size=64, sigma=1.5)
    assert t["sem"].shape == (64, 64) and set(np.unique(t["sem"])) == {0, 1}
    heat = t["heat"].astype(np.float32)
    peaks = np.argwhere((heat == cv2.dilate(heat, np.ones((3, 3)))) & (heat > 0.5))
    assert len(peaks) == 2
    fg = t["fg"].astype(bool)
    off = t["off"].astype(np.float32)
    yy, xx = np.mgrid[0:32, 0:32]
    tu, tv = (xx + off[0])[fg], (yy + off[1])[fg]
    assert set(np.round(tu).astype(int)) <= {12, 13, 19, 20}  # every pixel points at one of two centres
    assert np.allclose(tv, tv.mean(), atol=0.6)


def test_decode_splits_touching_objects_of_one_class() -> None:
    # Perfect network outputs built from the targets: decode must give two instances, not one blob.
    cfg = SegmenterConfig(("red-disc",), size=64)
    t = targets(two_touching_discs(), [1, 2], [0, 0], size=64, sigma=cfg.sigma)
    sem = torch.zeros(2, 64, 64)
    sem[0] = torch.from_numpy((t["sem"] == 0).astype(np.float32) * 10)
    sem[1] = torch.from_numpy((t["sem"] == 1).astype(np.float32) * 10)
    heat = torch.logit(torch.from_numpy(t["heat"].astype(np.float32)).clamp(1e-4, 1 - 1e-4))
    off = torch.from_numpy(t["off"].astype(np.float32))
    found = decode(sem, heat, off, (128, 128), cfg, min_pixels=5)
    assert [d.cls for d in found] == ["red-disc", "red-disc"]
    left, right = sorted(found, key=lambda d: np.nonzero(d.mask)[1].mean())
    truth = two_touching_discs()
    for det, k in ((left, 1), (right, 2)):
        inter = (det.mask & (truth == k)).sum()
        assert inter / (det.mask | (truth == k)).sum() > 0.85


def perfect_outputs(
    masks: np.ndarray, classes_of: list[int], cfg: SegmenterConfig
) -> tuple[torch.Tensor, ...]:
    """Network outputs that say exactly what the targets say (logits of +-10, the targets' heat)."""
    ids = list(range(1, len(classes_of) + 1))
    t = targets(masks, ids, classes_of, size=64, sigma=cfg.sigma)
    sem = torch.stack(
        [torch.from_numpy((t["sem"] == k).astype(np.float32) * 10) for k in range(len(cfg.classes) + 1)]
    )
    heat = torch.logit(torch.from_numpy(t["heat"].astype(np.float32)).clamp(1e-4, 1 - 1e-4))
    return sem, heat, torch.from_numpy(t["off"].astype(np.float32))


def iou(a: np.ndarray, b: np.ndarray) -> float:
    return float((a & b).sum() / (a | b).sum())


def test_decode_finds_an_apple_lying_at_a_bowls_centre() -> None:
    # The bowl's visible ring and the apple have one centre, so there is one peak and every pixel
    # votes for it: the apple's pixels, plainly of another class, must still be an instance.
    masks = np.zeros((128, 128), np.uint16)
    cv2.circle(layer := np.zeros((128, 128), np.uint8), (64, 64), 34, 1, -1)
    masks[layer > 0] = 1
    cv2.circle(layer := np.zeros((128, 128), np.uint8), (64, 64), 11, 1, -1)
    masks[layer > 0] = 2
    cfg = SegmenterConfig(("apple", "bowl"), size=64)
    found = decode(*perfect_outputs(masks, [1, 0], cfg), (128, 128), cfg, min_pixels=5)
    by_class = {d.cls: d for d in found}
    assert sorted(by_class) == ["apple", "bowl"] and len(found) == 2
    assert iou(by_class["apple"].mask, masks == 2) > 0.85
    assert iou(by_class["bowl"].mask, masks == 1) > 0.85


def test_a_piece_of_the_hand_that_voted_for_the_banana_goes_back_to_the_hand(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # Offsets near a big object's edge can point at the neighbour's centre; the piece must neither
    # stay with the banana nor become a second hand. (Every vote counts here: the votes blended
    # between the piece's and the hand's offsets would otherwise cut the piece off the hand.)
    monkeypatch.setattr(segmenter, "MAX_VOTE_PX", 1000.0)
    masks = np.zeros((128, 128), np.uint16)
    masks[30:100, 12:70] = 1  # the hand (a centre off the cell grid: no tied peaks)
    masks[55:75, 70:110] = 2  # the banana against its right side
    cfg = SegmenterConfig(("banana", "human-hand"), size=64)
    sem, heat, off = perfect_outputs(masks, [1, 0], cfg)
    banana_u, banana_v = (89.5 + 0.5) / 4 - 0.5, (64.5 + 0.5) / 4 - 0.5  # its centre, in heat-map cells
    yy, xx = np.mgrid[0:32, 0:32]
    piece = (yy >= 13) & (yy < 19) & (xx >= 14) & (xx < 17)  # the hand's cells next to the banana
    off[0][piece] = torch.from_numpy((banana_u - xx[piece]).astype(np.float32))
    off[1][piece] = torch.from_numpy((banana_v - yy[piece]).astype(np.float32))
    found = decode(sem, heat, off, (128, 128), cfg, min_pixels=5)
    assert sorted(d.cls for d in found) == ["banana", "human-hand"]
    hand, banana = (next(d.mask for d in found if d.cls == c) for c in ("human-hand", "banana"))
    assert (banana & (masks == 1)).sum() < 10 and iou(banana, masks == 2) > 0.8
    piece_px = np.kron(piece, np.ones((4, 4), bool)) & (masks == 1)
    assert (hand & piece_px).sum() > 0.9 * piece_px.sum()


def test_a_box_cut_in_two_by_what_lies_across_it_keeps_both_parts() -> None:
    masks = np.zeros((128, 128), np.uint16)
    masks[40:90, 20:110] = 1  # the box
    masks[30:100, 50:60] = 2  # a bar across it, nearer its left end
    cfg = SegmenterConfig(("bar", "box"), size=64)
    found = decode(*perfect_outputs(masks, [1, 0], cfg), (128, 128), cfg, min_pixels=5)
    box = next(d.mask for d in found if d.cls == "box")
    assert box[60, 30] and box[60, 90]  # both sides of the bar
    assert iou(box, masks == 1) > 0.85


def write_dataset(folder: Path, n: int, seed: int = 0) -> None:
    """Images like the scene data set's: discs and bars on a grey table, masks PNG, truth.json, manifest."""
    rng = np.random.default_rng(seed)
    entries = []
    for i in range(n):
        split = "val" if i % 5 == 4 else "train"
        (folder / split).mkdir(parents=True, exist_ok=True)
        image = np.full((128, 128, 3), 120, np.uint8)
        masks = np.zeros((128, 128), np.uint16)
        objects = []
        for k in range(1, 4):
            cls = "red-disc" if rng.random() < 0.5 else "blue-bar"
            cu, cv = (int(v) for v in rng.integers(20, 108, 2))
            layer = np.zeros((128, 128), np.uint8)
            if cls == "red-disc":
                cv2.circle(layer, (cu, cv), 9, 1, -1)
            else:
                cv2.ellipse(layer, (cu, cv), (16, 5), float(rng.uniform(0, 180)), 0, 360, 1, -1)
            sel = (layer > 0) & (masks == 0)
            if sel.sum() < 20:
                continue
            masks[sel] = k
            image[sel] = COLOURS[cls]
            vs, us = np.nonzero(sel)
            objects.append(
                {
                    "id": k,
                    "class": cls,
                    "instance": cls,
                    "x": 0.5,
                    "y": 0.0,
                    "z": 0.0,
                    "theta": 0.0,
                    "height": 0.03,
                    "pixels": int(sel.sum()),
                    "pixel": [float(us.mean()), float(vs.mean())],
                    "bbox": [0, 0, 1, 1],
                }
            )
        name = f"{i:05d}"
        cv2.imwrite(str(folder / split / f"{name}.png"), image[:, :, ::-1])
        cv2.imwrite(str(folder / split / f"{name}.masks.png"), masks)
        doc = {
            "version": 1,
            "image": f"{name}.png",
            "masks": f"{name}.masks.png",
            "camera": "top",
            "width": 128,
            "height": 128,
            "objects": objects,
        }
        (folder / split / f"{name}.truth.json").write_text(json.dumps(doc))
        entries.append(
            {
                "id": name,
                "split": split,
                "image": f"{split}/{name}.png",
                "truth": f"{split}/{name}.truth.json",
                "seed": i,
                "classes": sorted({str(o["class"]) for o in objects}),
            }
        )
    (folder / "manifest.json").write_text(json.dumps({"version": 1, "images": entries}))


@pytest.mark.slow
def test_tiny_training_learns_and_the_model_file_loads(tmp_path: Path) -> None:
    write_dataset(tmp_path / "data", 20)
    assert len(read_manifest(tmp_path / "data")) == 20
    out = tmp_path / "seg.pt"
    report = train_segmenter(
        tmp_path / "data",
        out,
        epochs=8,
        size=64,
        widths=(8, 16, 16, 24, 24),
        lr=1e-2,
        patience=0,
        crops_per_image=2,
        progress=False,
    )
    assert report.classes == ("blue-bar", "red-disc")
    history = json.loads((tmp_path / "data" / "runs" / "segmenter" / "metrics.json").read_text())["epochs"]
    assert history[-1]["metric"] < 0.6 * history[0]["metric"]  # the validation loss fell
    assert len(list((tmp_path / "data" / "cache" / "segmenter-64-v1").glob("*.npz"))) == 20
    det = LearnedDetector.from_file(out)
    assert det.classes == ("blue-bar", "red-disc")
    raw = cv2.imread(str(tmp_path / "data" / "train" / "00000.png"))
    assert raw is not None
    image = raw[:, :, ::-1]
    truth = json.loads((tmp_path / "data" / "train" / "00000.truth.json").read_text())
    found = det.detect(np.ascontiguousarray(image))
    assert {d.cls for d in found} & {o["class"] for o in truth["objects"]}


def test_resume_continues_from_the_checkpoint(tmp_path: Path) -> None:
    write_dataset(tmp_path / "data", 10)
    kw = dict(size=64, widths=(8, 8, 8, 8, 8), patience=0, progress=False)
    train_segmenter(tmp_path / "data", tmp_path / "a.pt", epochs=1, **kw)  # type: ignore[arg-type]
    report = train_segmenter(tmp_path / "data", tmp_path / "a.pt", epochs=2, resume=True, **kw)  # type: ignore[arg-type]
    assert report.epochs_run == 2
    with pytest.raises(PerceptionInputError, match="other training settings"):
        train_segmenter(tmp_path / "data", tmp_path / "a.pt", epochs=3, resume=True, seed=4, **kw)  # type: ignore[arg-type]


def test_corrupt_and_foreign_model_files(tmp_path: Path) -> None:
    bad = tmp_path / "bad.pt"
    bad.write_bytes(b"not a model")
    with pytest.raises(PerceptionInputError, match="not a readable model file") as info:
        LearnedDetector.from_file(bad)
    assert info.value.exit_code == 2
    from perception.model_file import save_model

    cfg = SegmenterConfig(("a",), size=64, widths=(8, 8, 8, 8, 8))
    save_model(tmp_path / "odd.pt", "segmenter", 1, cfg.to_doc(), {"nothing": torch.zeros(1)})
    with pytest.raises(PerceptionInputError, match="do not fit"):
        LearnedDetector.from_file(tmp_path / "odd.pt")
    net = build_network(cfg)
    save_model(tmp_path / "ok.pt", "segmenter", 1, cfg.to_doc(), net.state_dict())
    assert LearnedDetector.from_file(tmp_path / "ok.pt").detect(np.zeros((64, 64, 3), np.uint8)) is not None


def test_a_spent_time_budget_stops_training_instead_of_running_empty_epochs(tmp_path: Path) -> None:
    write_dataset(tmp_path / "data", 6)
    kw = dict(size=64, widths=(8, 8, 8, 8, 8), patience=0, progress=False)
    report = train_segmenter(tmp_path / "data", tmp_path / "a.pt", epochs=5, max_minutes=1e-6, **kw)  # type: ignore[arg-type]
    assert report.epochs_run == 1 and report.stopped_early
    history = json.loads((tmp_path / "data" / "runs" / "segmenter" / "metrics.json").read_text())["epochs"]
    assert len(history) == 1 and history[0]["loss"] > 0


def test_two_data_sets_train_together_each_with_its_own_cache(tmp_path: Path) -> None:
    write_dataset(tmp_path / "general", 10)
    write_dataset(tmp_path / "focused", 6)
    kw = dict(size=64, widths=(8, 8, 8, 8, 8), patience=0, progress=False)
    report = train_segmenter([tmp_path / "general", tmp_path / "focused"], tmp_path / "a.pt", epochs=1, **kw)  # type: ignore[arg-type]
    splits = [read_manifest(tmp_path / d) for d in ("general", "focused")]
    assert report.train_images == sum(1 for items in splits for i in items if i.split == "train")
    for d, items in zip(("general", "focused"), splits, strict=True):
        cached = list((tmp_path / d / "cache" / "segmenter-64-v1").glob("*.npz"))
        assert len(cached) == sum(1 for i in items if i.split in ("train", "val"))
    assert (tmp_path / "general" / "runs" / "segmenter" / "metrics.json").is_file()
    assert not (tmp_path / "focused" / "runs").exists()


def test_decode_keeps_an_object_at_the_border_and_says_it_is_cut() -> None:
    # The sensor decides what a cut object is worth (a zone at the image's edge is kept): decode
    # must hand it over, flagged, with the classes it hesitated between.
    masks = np.zeros((128, 128), np.uint16)
    layer = np.zeros((128, 128), np.uint8)
    cv2.circle(layer, (6, 64), 14, 1, -1)  # runs off the left edge
    masks[layer > 0] = 1
    cv2.circle(layer := np.zeros((128, 128), np.uint8), (80, 64), 14, 1, -1)
    masks[layer > 0] = 2
    cfg = SegmenterConfig(("red-disc",), size=64)
    t = targets(masks, [1, 2], [0, 0], size=64, sigma=cfg.sigma)
    sem = torch.stack([torch.from_numpy((t["sem"] == k).astype(np.float32) * 10) for k in (0, 1)])
    heat = torch.logit(torch.from_numpy(t["heat"].astype(np.float32)).clamp(1e-4, 1 - 1e-4))
    found = decode(sem, heat, torch.from_numpy(t["off"].astype(np.float32)), (128, 128), cfg, min_pixels=5)
    by_side = sorted(found, key=lambda d: np.nonzero(d.mask)[1].mean())
    assert [d.extra["cut"] for d in by_side] == [True, False]
    assert set(by_side[1].extra["classes"]) == {"red-disc"} and by_side[1].extra["classes"]["red-disc"] > 0.9


def test_the_object_margin_is_fitted_where_masks_match_the_truth(tmp_path: Path) -> None:
    # A network whose object margin is 4 on objects and 1 on the background: every pixel is an
    # object's at margin 0; the fit must find a margin between the two.
    from perception.train_segmenter import build_cache, fit_fg_margin

    write_dataset(tmp_path / "data", 5)
    items = [i for i in read_manifest(tmp_path / "data") if i.split == "train"]
    arrays = build_cache(items, ("blue-bar", "red-disc"), 64, 2.0)

    class Fixed(torch.nn.Module):
        def forward(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
            # the batch's own semantic targets, read back from the cache by matching inputs
            rows = [
                int(np.argmin(((arrays["images"].astype(np.float32) - im.numpy()) ** 2).sum((1, 2, 3))))
                for im in x
            ]
            obj = torch.from_numpy(arrays["sem"][rows] > 0).float()
            sem = torch.stack([torch.zeros_like(obj), 1.0 + 3.0 * obj], 1)
            return sem, torch.zeros(len(rows), 1, 32, 32), torch.zeros(len(rows), 2, 32, 32)

    margin = fit_fg_margin(Fixed(), items, arrays)
    assert 1.0 <= margin < 4.0
