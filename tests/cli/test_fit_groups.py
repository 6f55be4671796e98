"""``boir fit --groups``: the groups file read like every other input, within bounds."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from boir.io.trials import save_trials
from boir.trial import Observations, Trial


def _trial_folder(folder: Path) -> Path:
    rng = np.random.default_rng(0)
    trials = []
    for number in (1, 2, 3):
        euclid = rng.uniform(1.0, 5.0, (8, 2))
        obs = Observations(
            angle_deg=rng.uniform(0, 180, (8, 2)), path_m=euclid * 1.2, euclid_m=euclid
        )
        trials.append(
            Trial(
                scenario="1",
                trial=number,
                goal_names=("a", "b"),
                time_s=np.arange(8, dtype=np.float64) * 0.6,
                observations=obs,
                truth_sequence=(number % 2,),
            )
        )
    save_trials(folder, trials)
    return folder


@pytest.mark.skipif(not Path("/dev/zero").exists(), reason="needs /dev/zero")
def test_fit_groups_from_dev_zero_is_one_line_and_exit_1(tmp_path: Path) -> None:
    data = _trial_folder(tmp_path / "trials")
    result = subprocess.run(
        [sys.executable, "-m", "boir", "fit", str(data), "--groups", "/dev/zero",
         "--out", str(tmp_path / "fit")],
        capture_output=True, text=True, timeout=600, check=False,
        env={**os.environ, "TQDM_DISABLE": "1"},
    )  # fmt: skip
    assert result.returncode == 1, result.stderr
    assert result.stderr.splitlines() == [
        "boir fit: error: /dev/zero: cannot read groups file: not a regular file "
        "(a character device)"
    ]
    assert not (tmp_path / "fit").exists()
