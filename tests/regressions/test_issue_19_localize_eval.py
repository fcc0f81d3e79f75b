"""Issue 19: `isana localize eval` aligns in 3-D like evo's evo_ape; --plane only after aligning.

Reference figures: evo 1.38.1 (pip install evo, a scratch venv), on ../shared/data/trajectories_slam:
``evo_ape tum amos_groundtruth.txt EST.txt -a [-s] [--project_to_plane P]``. The ground truth is
z-up, the ORB-SLAM estimate in the camera's own frame (z forward, y down): projecting both
before aligning, as this command did, cannot compare them.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from isana.io.trajectory import read_trajectory
from isana.localization.trajectory import associate, evaluate_ape

# (estimate, evo options, rmse, mean, max) from evo 1.38.1
EVO = [
    ("amos_CameraTrajectory.txt", "-a", 0.007083, 0.006015, 0.028437),
    ("amos_CameraTrajectory.txt", "-as", 0.007014, 0.005935, 0.029847),
    ("amos_CameraTrajectory.txt", "-a --project_to_plane xy", 0.005406, 0.004533, 0.015716),
    ("amos_CameraTrajectory.txt", "-a --project_to_plane xz", 0.006187, 0.005080, 0.028050),
    ("amos_KeyFrameTrajectory.txt", "-a", 0.010581, 0.007330, 0.027635),
    ("amos_KeyFrameTrajectory.txt", "-as", 0.010574, 0.007335, 0.027774),
    ("amos_KeyFrameTrajectory.txt", "-a --project_to_plane xy", 0.005099, 0.003688, 0.012527),
]


def _flags(evo_options: str) -> list[str]:
    flags = ["--scale"] if evo_options == "-as" else []
    if "--project_to_plane" in evo_options:
        flags += ["--plane", evo_options.rsplit(maxsplit=1)[-1]]
    return flags


@pytest.mark.parametrize(("est", "options", "rmse", "mean", "top"), EVO)
def test_eval_equals_evo_ape_within_a_millimetre(shared_data: Path, isana_cli,  # noqa: PLR0917
                                                 est: str, options: str,
                                                 rmse: float, mean: float, top: float) -> None:
    folder = shared_data / "trajectories_slam"
    out = isana_cli("localize", "eval", str(folder / "amos_groundtruth.txt"), str(folder / est),
                    *_flags(options), "--json")
    assert out.returncode == 0, out.stderr
    figures = json.loads(out.stdout)["estimates"][0]
    assert figures["rmse_m"] == pytest.approx(rmse, abs=1e-3)
    assert figures["mean_m"] == pytest.approx(mean, abs=1e-3)
    assert figures["max_m"] == pytest.approx(top, abs=1e-3)


def test_the_3d_fit_matches_a_direct_svd_and_beats_projecting_first(shared_data: Path) -> None:
    folder = shared_data / "trajectories_slam"
    ref = read_trajectory(str(folder / "amos_groundtruth.txt"))
    est = read_trajectory(str(folder / "amos_CameraTrajectory.txt"))
    i_est, i_ref = associate(est.sorted(), ref.sorted())
    a, b = est.sorted().positions_m[i_est], ref.sorted().positions_m[i_ref]
    # Independent Kabsch fit, written out here.
    ca, cb = a - a.mean(0), b - b.mean(0)
    u, _, vt = np.linalg.svd(cb.T @ ca)
    d = np.diag([1.0, 1.0, np.sign(np.linalg.det(u @ vt))])
    rot = u @ d @ vt
    direct = float(np.sqrt(np.mean(np.sum((ca @ rot.T - cb) ** 2, axis=1))))
    result = evaluate_ape(est, ref)
    assert result.rmse_m == pytest.approx(direct, abs=1e-9)
    # Projecting both onto one plane first (the old behaviour) compares different axes.
    ca2, cb2 = ca[:, :2], cb[:, :2]
    u2, _, vt2 = np.linalg.svd(cb2.T @ ca2)
    d2 = np.diag([1.0, np.sign(np.linalg.det(u2 @ vt2))])
    flat = float(np.sqrt(np.mean(np.sum((ca2 @ (u2 @ d2 @ vt2).T - cb2) ** 2, axis=1))))
    assert flat > 1.5 * result.rmse_m
