"""The throughput benchmark runs (short mode) and reports every row; no timing is asserted."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[1] / "benchmarks" / "throughput.py"


def test_quick_benchmark_reports_all_rows():
    proc = subprocess.run([sys.executable, str(SCRIPT), "--quick", "--json"], capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr
    result = json.loads(proc.stdout)
    assert {"Pendulum-v1", "CartPole-v1", "ShipLanding-v0 (kalman)", "ShipLanding-v0 (none)",
            "ShipLanding-v0 (oracle)", "CraneTransfer-v0 (kalman)"} <= set(result["single"])
    assert all(rate > 0 for rate in result["single"].values())
    assert [row["num_envs"] for row in result["vector"]] == [1, 64]
    assert all(row["ship_landing"] > 0 and row["cartpole_vector"] > 0 for row in result["vector"])
    assert result["build_time_s"] > 0 and result["memory_per_env_bytes"] > 0
    assert result["numpy"] and result["cpu"]
    # Issue 14's settings: episode ends, random seas, the realistic world, make and reset times.
    assert result["episode_ends"]["hold"] > 0 and result["episode_ends"]["commit"] > 0
    assert [row["num_envs"] for row in result["random_seas"]] == [1, 8]
    assert all(row["fixed"] > 0 and (row["rate"] > 0 or "error" in row) for row in result["random_seas"])
    assert set(result["make_reset"]) == {"ideal", "realistic"}
    assert all(t["first_make_s"] > 0 and t["reset_s"] > 0 for t in result["make_reset"].values())
    assert all(row["ideal"] > 0 and row["realistic random"] > 0 for row in result["worlds"])
    assert all(row["estimated_s"] > 0 and row["matched_s"] > 0 for row in result["predictor_step"])
    assert all(v > 0 for v in result["memory_per_env_bytes_by_setting"].values())
    assert 0 < result["design_cache"]["entries"] <= result["design_cache"]["limit"]


def test_table_output_names_the_references():
    proc = subprocess.run([sys.executable, str(SCRIPT), "--quick"], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert "Pendulum-v1" in proc.stdout and "CartPoleVectorEnv" in proc.stdout and "autoreset" in proc.stdout
    assert "Episode ends" in proc.stdout and "Random seas" in proc.stdout and "realistic" in proc.stdout
