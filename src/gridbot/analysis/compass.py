"""An offline heading compass on a run's recorded scans: how well what the camera sees
could hold the heading against the gyro's drift.

    gridbot analyse compass RUN_DIR [--front chords|lines] [--bias DEG_PER_S]
                            [--depth-noise none|d435] [--seed N] [--json]

An instrument for choosing the sensory front end of the network's wall compass
(``gridbot.connectome.anchoring``, whose chord transduction it shares), not the
network: it is plain code, run after the fact on a run recorded with
``protocol.record_scan: true`` (``gridbot run --record-scan``). It integrates the heading
from the recorded odometry (the gyro readings the network received, plus an optional
extra ``bias`` in degrees per second, to stress it) and, on every camera frame, corrects
it from the scan:

- **front end** ``chords`` (default): the histogram, in 1-degree bins, of the bearing of
  the wall normal of every chord of ``span`` + 1 consecutive rays whose inner rays lie
  within ``flat`` of it (chords at most ``chord_max`` long, ranges up to ``range_max``).
  ``lines``: one entry per straight run of 8 rays spanning at least 0.2 m with an rms
  residual of at most 5 mm (a line-fit wall detector, as first proposed).
- **compass**: an allocentric histogram ``M`` learned from the front end at the current
  estimate (Hebbian, bounded at ``m_max``, learning only while the two are aligned), and
  each frame the shift within +-``k`` degrees that best correlates the frame's histogram
  with ``M`` (its peak refined by a parabola), applied at ``gain``.

Reported per stage with vision: the largest and 95th-percentile heading error of dead
reckoning and of the compass, the share of frames the front end read something in, and
the bins ``M`` holds most. Measured numbers are in ``docs/results.md``.
"""

from __future__ import annotations

import argparse
import json
from dataclasses import asdict, dataclass

import numpy as np

FRONTS = ("chords", "lines")


@dataclass(frozen=True)
class CompassConfig:
    """The front end's and the compass's parameters (see the module docstring)."""

    front: str = "chords"
    span: int = 4
    flat: float = 0.004
    chord_max: float = 0.2
    range_max: float = 2.0
    k: int = 6
    gain: float = 0.05
    eta: float = 0.02
    m_max: float = 50.0
    confidence: float = 1.5

    def __post_init__(self) -> None:
        from gridbot.errors import ValidationError

        if self.front not in FRONTS:
            raise ValidationError(f"CompassConfig.front: {self.front!r} is not one of {FRONTS}")
        if self.span < 2:
            raise ValidationError(f"CompassConfig.span: {self.span} rays; use at least 2")


@dataclass(frozen=True)
class StageResult:
    stage: str
    ticks: int
    dead_reckoning_max_deg: float
    dead_reckoning_p95_deg: float
    compass_max_deg: float
    compass_p95_deg: float
    compass_final_deg: float


def replay(run_dir, config: CompassConfig | None = None, *, bias_deg_s: float = 0.0,
           depth_noise: str = "none", seed: int = 0) -> dict:  # fmt: skip
    """The compass on a finished run's recorded scans (``run_dir``: a run folder made with
    ``protocol.record_scan``). ``depth_noise``: ``"d435"`` adds the stereo camera's range
    noise and dropouts (``gridbot.world.depth_noise``) to an exact recorded scan, drawn
    from ``seed``. Returns the configuration, per stage with vision a
    :class:`StageResult` (as dicts), the share of frames the front end read, and the
    learned histogram's eight strongest bins."""
    from gridbot.analysis.compass_kernels import _replay
    from gridbot.experiment.runfolder.rundata import RunData

    cfg = config or CompassConfig()
    data = RunData(run_dir)
    ticks, ranges, _colour = data.scans()
    ranges = np.asarray(ranges, dtype=np.float64)
    if depth_noise != "none":
        ranges = _noisy(ranges, depth_noise, seed, data.scan_range)
    table = data.table
    true_h = table[:, 2]
    omega = np.ascontiguousarray(table[:, 4], dtype=np.float64)
    ang = np.radians(np.asarray(data.ray_angles_deg, dtype=np.float64))
    n = omega.size
    est, dr = np.empty(n), np.empty(n)
    stats = np.zeros(3)
    m = np.zeros(360)
    p = np.array([cfg.span, cfg.flat, cfg.chord_max, cfg.range_max, cfg.k, cfg.gain,
                  cfg.eta, cfg.m_max, cfg.confidence], dtype=np.float64)  # fmt: skip
    _replay(omega, np.asarray(ticks, np.int64), ranges, ang, float(true_h[0]), float(bias_deg_s),
            float(data.dt), FRONTS.index(cfg.front), p, est, dr, stats, m)  # fmt: skip
    e = np.abs((est - true_h + 180.0) % 360.0 - 180.0)
    e_dr = np.abs((dr - true_h + 180.0) % 360.0 - 180.0)
    stages = []
    for span in data.stages:
        if not span.vision:
            continue
        s = slice(span.start, span.stop)
        fin = float((est[span.stop - 1] - true_h[span.stop - 1] + 180.0) % 360.0 - 180.0)
        stages.append(StageResult(span.name, span.stop - span.start, float(e_dr[s].max()),
                                  float(np.percentile(e_dr[s], 95)), float(e[s].max()),
                                  float(np.percentile(e[s], 95)), fin))  # fmt: skip
    return {
        "config": asdict(cfg),
        "bias_deg_s": float(bias_deg_s),
        "depth_noise": depth_noise,
        "frames": int(stats[0]),
        "frames_read": float(stats[1] / max(stats[0], 1)),
        "corrections": int(stats[2]),
        "stages": [asdict(s) for s in stages],
        "learned_bins": sorted(int(b) for b in np.argsort(m)[::-1][:8] if m[b] > 0),
    }


def _noisy(ranges: np.ndarray, name: str, seed: int, scan_range) -> np.ndarray:
    from gridbot.world import depth_noise

    model = depth_noise.model(name)
    rng = np.random.default_rng(seed)
    out = ranges.copy()
    colour = np.zeros(out.shape[1], np.int64)
    lo, hi = scan_range
    for i in range(out.shape[0]):  # analysis only, once per frame
        depth_noise.apply(out[i], colour, model.params(), rng, lo, hi)
    return out


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("run_dir", metavar="RUN_DIR", help="a finished run recorded with scans")
    p.add_argument("--front", choices=FRONTS, default="chords", help="the front end")
    p.add_argument(
        "--bias",
        type=float,
        default=0.0,
        metavar="DEG_PER_S",
        help="an extra gyro bias added to the recorded odometry (degrees/s)",
    )
    p.add_argument(
        "--depth-noise",
        choices=("none", "d435"),
        default="none",
        help="add a stereo depth camera's range noise to an exact scan",
    )
    p.add_argument("--seed", type=int, default=0, help="seed of the added depth noise")
    p.add_argument("--json", action="store_true", help="print one JSON object")


def main(args: argparse.Namespace) -> int:
    out = replay(args.run_dir, CompassConfig(front=args.front), bias_deg_s=args.bias,
                 depth_noise=args.depth_noise, seed=args.seed)  # fmt: skip
    if args.json:
        print(json.dumps(out))
        return 0
    print(f"front end {args.front}: {out['frames_read']:.1%} of {out['frames']} frames read; "
          f"learned bins {out['learned_bins']}")  # fmt: skip
    for s in out["stages"]:
        print(f"{s['stage']}: heading error max / p95, dead reckoning "
              f"{s['dead_reckoning_max_deg']:.2f} / {s['dead_reckoning_p95_deg']:.2f} deg, "
              f"compass {s['compass_max_deg']:.2f} / {s['compass_p95_deg']:.2f} deg "
              f"(at the end {s['compass_final_deg']:+.2f})")  # fmt: skip
    return 0
