"""The learned instance segmenter: a small U-Net with Panoptic-DeepLab's instance heads, in torch.

Design (Cheng et al., Panoptic-DeepLab, CVPR 2020, cut down for a CPU): the 600x600 image is shrunk
to `size` (256) and run through a four-level encoder-decoder. Three heads:
- semantic: per-pixel logits over background + the classes the model knows, at `size`;
- centre: a heat map of object centres (a Gaussian per instance), at `size / 2`;
- offset: per pixel, the vector to its instance's centre, at `size / 2` (in those pixels).
Post-processing: centres are the heat map's local maxima; every foreground pixel joins the centre its
offset points nearest to, so two touching apples are two instances. Logits and offsets are
upsampled to the full image before that, so masks are drawn at full resolution. A part of an
instance plainly of another class is moved (an apple in a bowl shares the bowl's centre: it becomes
its own instance; a piece of the hand that voted for the banana beside it goes back to the hand).
The class of an instance is the argmax of its pixels' summed class probabilities; its score their
mean.

The fixed top-down scale lets the network see size: an apple (70 mm) and a tomato (60 mm), both
red, differ by 15% in diameter.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from perception.detectors import Detection
from perception.errors import PerceptionInputError

MODEL_VERSION = 1
BUNDLED_MODEL = Path(__file__).resolve().parent / "models" / "segmenter.pt"
MEAN, STD = 0.5, 0.25
PEAK_WINDOW = 7  # heat-map cells: a centre is the highest within this square
MAX_VOTE_PX = 40.0  # full-resolution px (of a 600 px image) between a pixel's vote and its centre
PART_SHARE = 0.3  # an instance's parts this share of its largest are kept (a box crossed by a banana)
SPLIT_PX = 250  # pixels (of a 600x600 image) of another class that make their own instance
SPLIT_CONFIDENCE = 0.85  # ... when their mean probability of that class is at least this
FRAGMENT_RATIO = 0.5  # such a part smaller than this share of a touching instance of its class joins it


@dataclass(frozen=True)
class SegmenterConfig:
    """What rebuilds the network: its classes (background not included), input size and widths."""

    classes: tuple[str, ...]
    size: int = 256
    widths: tuple[int, ...] = (16, 32, 48, 64, 96)
    sigma: float = 2.0  # centre Gaussian, in heat-map pixels
    # The object-vs-background logit margin above which a pixel is an object's, fitted on the
    # validation images after training (fit_fg_margin): the loss weights object pixels twice, so
    # at 0 the masks come out a pixel or two too wide.
    fg_margin: float = 0.0
    height_factors: tuple[tuple[str, float], ...] = ()  # per class, fitted on the training split

    def to_doc(self) -> dict[str, Any]:
        return {
            "classes": list(self.classes),
            "size": self.size,
            "widths": list(self.widths),
            "sigma": self.sigma,
            "fg_margin": self.fg_margin,
            "height_factors": {k: v for k, v in self.height_factors},
        }

    @classmethod
    def from_doc(cls, doc: dict[str, Any], where: str) -> SegmenterConfig:
        try:
            return cls(
                tuple(str(c) for c in doc["classes"]),
                int(doc["size"]),
                tuple(int(w) for w in doc["widths"]),
                float(doc["sigma"]),
                float(doc.get("fg_margin", 0.0)),  # models trained before it: the plain argmax
                tuple((str(k), float(v)) for k, v in dict(doc.get("height_factors", {})).items()),
            )
        except (KeyError, TypeError, ValueError) as exc:
            raise PerceptionInputError(
                f"segmenter config is incomplete ({exc.__class__.__name__}: {exc})",
                "retrain with `mimic train segmenter`",
                "G001",
                where,
            ) from None


def build_network(cfg: SegmenterConfig) -> Any:
    import torch
    from torch import nn

    def block(cin: int, cout: int, stride: int = 1) -> nn.Sequential:
        return nn.Sequential(
            nn.Conv2d(cin, cout, 3, stride, 1, bias=False),
            nn.BatchNorm2d(cout),
            nn.ReLU(inplace=True),
            nn.Conv2d(cout, cout, 3, 1, 1, bias=False),
            nn.BatchNorm2d(cout),
            nn.ReLU(inplace=True),
        )

    def fuse(cin: int, cout: int) -> nn.Sequential:
        """Decoder step: a 1x1 to mix the skip in (cheap), then one 3x3."""
        return nn.Sequential(
            nn.Conv2d(cin, cout, 1, bias=False),
            nn.BatchNorm2d(cout),
            nn.ReLU(inplace=True),
            nn.Conv2d(cout, cout, 3, 1, 1, bias=False),
            nn.BatchNorm2d(cout),
            nn.ReLU(inplace=True),
        )

    w = cfg.widths
    n_sem = len(cfg.classes) + 1

    class Net(nn.Module):
        def __init__(self) -> None:
            super().__init__()
            self.stem = nn.Sequential(
                nn.Conv2d(3, w[0], 3, 1, 1, bias=False), nn.BatchNorm2d(w[0]), nn.ReLU(True)
            )
            self.enc = nn.ModuleList([block(w[i], w[i + 1], 2) for i in range(len(w) - 1)])  # /2 /4 /8 /16
            self.dec = nn.ModuleList(
                [block(w[i + 1] + w[i], w[i]) for i in range(len(w) - 2, 0, -1)]
            )  # to /2
            self.sem_up = nn.Sequential(  # full-resolution refinement with the stem's features (1x1: cheap)
                nn.Conv2d(w[1] + w[0], w[0], 1, bias=False), nn.BatchNorm2d(w[0]), nn.ReLU(True)
            )
            self.sem = nn.Conv2d(w[0], n_sem, 1)
            self.inst = nn.Sequential(nn.Conv2d(w[1], 16, 3, 1, 1), nn.ReLU(True), nn.Conv2d(16, 3, 1))

        def forward(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
            f0 = self.stem(x)
            feats = [f0]
            for enc in self.enc:
                feats.append(enc(feats[-1]))
            y = feats[-1]
            for i, dec in enumerate(self.dec):
                skip = feats[-2 - i]
                y = nn.functional.interpolate(y, size=skip.shape[-2:], mode="bilinear", align_corners=False)
                y = dec(torch.cat([y, skip], 1))
            inst = self.inst(y)  # at /2: centre logit, offset du, dv
            up = nn.functional.interpolate(y, size=f0.shape[-2:], mode="bilinear", align_corners=False)
            sem = self.sem(self.sem_up(torch.cat([up, f0], 1)))
            return sem, inst[:, :1], inst[:, 1:]

    return Net()


def to_input(image: np.ndarray, size: int) -> np.ndarray:
    """(H, W, 3) uint8 RGB -> (3, size, size) float32, normalised."""
    import cv2

    small = cv2.resize(image, (size, size), interpolation=cv2.INTER_AREA)
    return ((small.astype(np.float32) / 255.0 - MEAN) / STD).transpose(2, 0, 1)


class LearnedDetector:
    """The segmenter behind the detector interface.

    One torch thread by default: one 256x256 image gains little from two, and on a machine busy with
    other work two threads spin-wait (measured: 0.07 CPU s per image with one thread, 0.56 with two).
    """

    name = "learned"

    def __init__(self, net: Any, cfg: SegmenterConfig, path: Path | None = None, threads: int = 1) -> None:
        import torch

        torch.set_num_threads(threads)
        self.net = net.eval()
        self.cfg = cfg
        self.path = path
        self.min_heat = 0.2
        self.min_pixels = 30
        self.fg_margin = cfg.fg_margin

    @classmethod
    def from_file(cls, path: Path | str | None = None, threads: int = 1) -> LearnedDetector:
        from perception.model_file import load_model, load_weights

        path = Path(path) if path is not None else BUNDLED_MODEL
        if not path.exists() and path == BUNDLED_MODEL:
            raise PerceptionInputError(
                "no segmenter model is bundled in this installation",
                "train one with `mimic train segmenter --data DIR -o model.pt` and give --model",
                "G002",
                str(path),
            )
        mf = load_model(path, "segmenter", MODEL_VERSION)
        cfg = SegmenterConfig.from_doc(mf.config, str(path))
        net = build_network(cfg)
        load_weights(net, mf)
        return cls(net, cfg, path, threads)

    @property
    def classes(self) -> tuple[str, ...]:
        return self.cfg.classes

    @property
    def height_factors(self) -> dict[str, float]:
        return dict(self.cfg.height_factors)

    def detect(self, image: np.ndarray) -> list[Detection]:
        import torch

        x = torch.from_numpy(to_input(image, self.cfg.size))[None]
        with torch.inference_mode():
            sem, heat, off = self.net(x)
        return decode(
            sem[0],
            heat[0, 0],
            off[0],
            image.shape[:2],
            self.cfg,
            self.min_heat,
            self.min_pixels,
            self.fg_margin,
        )


def decode(
    sem: Any,
    heat: Any,
    off: Any,
    shape: Sequence[int],
    cfg: SegmenterConfig,
    min_heat: float = 0.2,
    min_pixels: int = 30,
    fg_margin: float = 0.0,
) -> list[Detection]:
    """Network outputs for one image -> detections at the image's full resolution."""
    import torch
    from torch.nn import functional as F  # noqa: N812

    h, w = int(shape[0]), int(shape[1])
    hm = torch.sigmoid(heat)
    gh, gw = hm.shape
    sh, sw = sem.shape[-2:]
    margin = torch.logsumexp(sem[1:], 0) - sem[0]
    # a centre lies on an object: peaks over background are spurious
    on_object = (
        F.interpolate(margin[None, None], size=(gh, gw), mode="bilinear", align_corners=False)[0, 0] > 0
    )
    k = PEAK_WINDOW
    peaks = (hm == F.max_pool2d(hm[None, None], k, 1, k // 2)[0, 0]) & (hm > min_heat) & on_object
    pv, pu = torch.nonzero(peaks, as_tuple=True)
    if pv.numel() == 0:
        return []
    # centres in full-resolution pixel coordinates (pixel centres at integers)
    cu = (pu.float() + 0.5) * (w / gw) - 0.5
    cv = (pv.float() + 0.5) * (h / gh) - 0.5
    # Only the object-vs-background margin is upsampled to full resolution (one channel: cheap);
    # the class of a pixel is read from the network's own grid.
    fg = (
        F.interpolate(margin[None, None], size=(h, w), mode="bilinear", align_corners=False)[0, 0] > fg_margin
    )
    ys, xs = torch.nonzero(fg, as_tuple=True)
    if ys.numel() == 0:
        return []
    offs = F.interpolate(off[None], size=(h, w), mode="bilinear", align_corners=False)[0]
    tu = xs.float() + offs[0, ys, xs] * (w / gw)
    tv = ys.float() + offs[1, ys, xs] * (h / gh)
    dist2, owner = ((tu[:, None] - cu[None, :]) ** 2 + (tv[:, None] - cv[None, :]) ** 2).min(1)
    near = dist2 < (MAX_VOTE_PX * w / 600.0) ** 2  # a pixel whose vote lands near no centre is no one's
    ys, xs, owner = ys[near], xs[near], owner[near]
    prob = torch.softmax(sem, 0)[1:]  # (classes, sh, sw)
    cell = prob[:, (ys * sh) // h, (xs * sw) // w]  # each pixel's class probabilities, (classes, n)
    k_all = pv.numel()
    ys_np, xs_np, owner_np = ys.numpy(), xs.numpy(), owner.numpy()
    cell_np = cell.numpy()
    heats = [float(hm[pv[k], pu[k]]) for k in range(k_all)]
    counts = np.bincount(owner_np, minlength=k_all)
    kept = [k for k in range(k_all) if counts[k] >= min_pixels]
    centre_heat = hm.numpy()[(ys_np * gh) // h, (xs_np * gw) // w]  # each pixel's cell's heat
    part_pixels = round(SPLIT_PX * h * w / 600**2)
    _give_other_class_parts_away(
        owner_np, kept, heats, cell_np, centre_heat, ys_np, xs_np, (h, w), part_pixels, min_heat
    )
    out = []
    for k in [*kept, *range(k_all, len(heats))]:  # the instances, then the parts that became their own
        det = _detection(owner_np == k, heats[k], cell_np, ys_np, xs_np, (h, w), cfg)
        if det is not None and int(det.mask.sum()) >= min_pixels:
            out.append(det)
    return out


def _detection(
    sel: np.ndarray,
    heat: float,
    prob: np.ndarray,
    ys: np.ndarray,
    xs: np.ndarray,
    shape: tuple[int, int],
    cfg: SegmenterConfig,
) -> Detection | None:
    """One instance's pixels -> a Detection: the class with the highest summed probability, the
    largest connected part as its mask, score the class's mean probability damped by a weak centre."""
    if not sel.any():  # every pixel went to other instances
        return None
    mean = prob[:, sel].mean(1)
    c = int(mean.argmax())
    part = _main_part(ys[sel], xs[sel], *shape)
    if part is None:
        return None
    mask, cut = part
    score = float(mean[c]) * min(1.0, heat) ** 0.25
    top = np.argsort(-mean)[:3].tolist()
    extra = {"centre_heat": heat, "cut": cut, "classes": {cfg.classes[i]: float(mean[i]) for i in top}}
    return Detection(cfg.classes[c], mask, round(score, 4), extra)


def _give_other_class_parts_away(
    owner: np.ndarray,
    kept: list[int],
    heats: list[float],
    prob: np.ndarray,
    centre_heat: np.ndarray,
    ys: np.ndarray,
    xs: np.ndarray,
    shape: tuple[int, int],
    part_pixels: int,
    min_heat: float,
) -> None:
    """Moves the parts of an instance that are plainly of another class (owner is changed in place).

    An apple lying in a bowl at the bowl's centre shares the bowl's centre peak, so the pixels of
    both vote for one centre; and the offsets near a big object's edge can point at a neighbour's
    centre, so a piece of the hand joins the banana beside it. A part is a connected region of at
    least part_pixels whose pixels' argmax is one class other than the instance's own, with a mean
    probability of that class of at least SPLIT_CONFIDENCE (the rims where two classes blur are
    smaller and less sure). It joins a touching instance of its class when there is one and it is
    much the smaller (the hand's piece goes back to the hand; a second tomato against the first does
    not), else it becomes an instance of its own (the apple) if the heat map has a centre inside it
    (min_heat), appended to heats with that heat; a part with no centre stays where it was.
    """
    pixel_class = prob.argmax(0)
    h, w = shape
    label = np.full((h, w), -1, np.int64)
    label[ys, xs] = owner
    totals = np.zeros((len(heats), prob.shape[0]))
    np.add.at(totals, owner, prob.T)  # each instance's summed class probabilities, in one pass
    major = {k: int(totals[k].argmax()) for k in kept}
    for k in kept:
        idx = np.flatnonzero(owner == k)
        if idx.size < 2 * part_pixels:
            continue
        classes, n = np.unique(pixel_class[idx], return_counts=True)
        for c, count in zip(classes, n, strict=True):
            if c == major[k] or count < part_pixels:
                continue
            mine = idx[pixel_class[idx] == c]
            part_of, areas = _components(ys[mine], xs[mine])
            for part in np.flatnonzero(areas >= part_pixels):
                pixels = mine[part_of == part]
                if prob[c, pixels].mean() < SPLIT_CONFIDENCE:
                    continue
                to = _touching_owner(label, ys[pixels], xs[pixels], k, c, major, len(heats))
                if to == len(heats):
                    heat = float(centre_heat[pixels].max())
                    if heat < min_heat:  # no centre of its own: a piece of something, not an object
                        continue
                    heats.append(heat)
                owner[pixels] = to
                label[ys[pixels], xs[pixels]] = to


def _touching_owner(
    label: np.ndarray, ys: np.ndarray, xs: np.ndarray, k: int, c: int, major: dict[int, int], new: int
) -> int:
    """The instance of class c (not k) with most pixels in a 3-pixel ring round (ys, xs), if the part
    is under FRAGMENT_RATIO of it; else new."""
    import cv2

    h, w = label.shape
    v0, v1 = max(0, int(ys.min()) - 3), min(h, int(ys.max()) + 4)
    u0, u1 = max(0, int(xs.min()) - 3), min(w, int(xs.max()) + 4)
    region = np.zeros((v1 - v0, u1 - u0), np.uint8)
    region[ys - v0, xs - u0] = 1
    ring = cv2.dilate(region, np.ones((7, 7), np.uint8)).astype(bool) & (region == 0)
    near = label[v0:v1, u0:u1][ring]
    near = near[(near >= 0) & (near != k)]
    ids, n = np.unique(near, return_counts=True)
    best = [(cnt, i) for i, cnt in zip(ids.tolist(), n.tolist(), strict=True) if major.get(i) == c]
    if not best:
        return new
    other = max(best)[1]
    return other if ys.size < FRAGMENT_RATIO * int((label == other).sum()) else new


def _main_part(ys: np.ndarray, xs: np.ndarray, h: int, w: int) -> tuple[np.ndarray, bool] | None:
    """An instance's largest connected part, with any other at least PART_SHARE of its size (what
    lies across a box or the hand cuts it in two), as a full-size mask, and whether it touches the
    image border (the sensor decides what a cut object is worth: nothing to place, but a fixed zone
    at the image's edge is still that zone)."""
    if ys.size == 0:
        return None
    part_of, areas = _components(ys, xs)
    keep = areas[part_of] >= PART_SHARE * areas.max()
    mask = np.zeros((h, w), bool)
    mask[ys[keep], xs[keep]] = True
    cut = bool(mask[0].any() or mask[-1].any() or mask[:, 0].any() or mask[:, -1].any())
    return mask, cut


def _components(ys: np.ndarray, xs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The 8-connected parts of a set of pixels: each pixel's part (1..n) and each part's area
    (index 0, the background of the pixels' bounding box, counted as 0)."""
    import cv2

    v0, u0 = int(ys.min()), int(xs.min())
    crop = np.zeros((int(ys.max()) - v0 + 1, int(xs.max()) - u0 + 1), np.uint8)
    crop[ys - v0, xs - u0] = 1
    _, comp, stats, _ = cv2.connectedComponentsWithStats(crop, connectivity=8)
    areas = stats[:, cv2.CC_STAT_AREA].copy()
    areas[0] = 0
    return comp[ys - v0, xs - u0], areas
