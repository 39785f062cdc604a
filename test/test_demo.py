"""``gearbox-sim demo`` end to end: node process, live spall, bag, clean stop."""

from __future__ import annotations

import os
import random
import subprocess
import sys
from pathlib import Path

import pytest


@pytest.mark.timeout(120)
def test_demo_injects_the_spall_and_records_a_bag(tmp_path):
    env = dict(os.environ)
    env.setdefault("ROS_DOMAIN_ID", str(random.randint(150, 199)))
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    exe = Path(sys.executable).parent / "gearbox-sim"
    result = subprocess.run(
        [str(exe), "demo", "--healthy", "1.5", "--faulty", "2", "--out", str(tmp_path)],
        env=env, capture_output=True, text=True, timeout=110,
    )  # fmt: skip
    out = result.stdout
    assert result.returncode == 0, out + result.stderr
    assert "fault state 1: spall 2.0x20.0x1.0mm" in out
    assert "envelope @ f_r1" in out
    assert "exit code 0" in out
    bags = [p for p in tmp_path.iterdir() if p.name.startswith("gearbox_sim_")]
    assert len(bags) == 1 and (bags[0] / "metadata.yaml").exists()
    assert str(bags[0]) in out


@pytest.mark.timeout(150)
def test_demo_with_dashboard_shows_the_spall_on_the_page(tmp_path):
    import json
    import re
    import time
    import urllib.request

    env = dict(os.environ)
    env.setdefault("ROS_DOMAIN_ID", str(random.randint(150, 199)))
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    exe = Path(sys.executable).parent / "gearbox-sim"
    proc = subprocess.Popen(
        [str(exe), "demo", "--dashboard", "--dashboard-port", "0", "--healthy", "3",
         "--faulty", "3", "--hold", "0", "--out", str(tmp_path)],
        env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    lines = []
    url = None
    labels = set()
    try:
        for line in proc.stdout:
            lines.append(line)
            match = re.match(r"\[demo\] dashboard: (http://127\.0\.0\.1:\d+/)", line)
            if match:
                url = match.group(1)
            if url and ("injecting" in line or "healthy," in line):
                # what the page shows, read as the page does, while the demo runs
                deadline = time.monotonic() + 20
                while time.monotonic() < deadline:
                    with urllib.request.urlopen(url + "api/frame", timeout=10) as r:
                        fault = json.load(r).get("fault")
                    if fault:
                        labels.add(fault["label"])
                    if any(label.startswith("spall") for label in labels):
                        break
                    time.sleep(0.2)
                break
        rest, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    out = "".join(lines) + rest
    assert proc.returncode == 0, out + err
    assert url is not None, out
    assert "healthy" in labels and "spall 2.0x20.0x1.0mm@tooth0" in labels, labels
    assert "fault state 1: spall 2.0x20.0x1.0mm" in out
    assert "dashboard stopped with SIGINT, exit code 0" in out
