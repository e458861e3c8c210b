"""The browser replay in a real headless Chromium (Debian's `chromium`; skipped with the reason when absent):
it loads with no console message and nothing fetched, the slider moves the aircraft, the episode picker
changes the picture, play advances the flight."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import aerosurv_fdm as af

CHROMIUM = next((p for p in (shutil.which(n) for n in ("chromium", "chromium-browser")) if p), None)
pytestmark = [pytest.mark.e2e,
              pytest.mark.skipif(CHROMIUM is None, reason="no chromium on PATH (Debian: apt-get install chromium)")]
WINDOW = (1000, 760)


def _chromium(url: str, *args: str) -> subprocess.CompletedProcess:
    cmd = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars", "--enable-logging=stderr",
           "--v=0", "--host-resolver-rules=MAP * ~NOTFOUND", f"--window-size={WINDOW[0]},{WINDOW[1]}", *args, url]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=120)


def _shot(page: Path, fragment: str, out: Path, *args: str) -> np.ndarray:
    from matplotlib import image

    done = _chromium(f"{page.as_uri()}#{fragment}", f"--screenshot={out}", *args)
    assert out.is_file(), done.stderr[-2000:]
    assert "CONSOLE" not in done.stderr, re.findall(r"CONSOLE.*", done.stderr)
    return image.imread(out)[80:, :660, :3]  # the map (below the header, left of the side panel)


@pytest.fixture(scope="module")
def page(tmp_path_factory) -> Path:
    mission = af.load_mission("smoke")
    record = af.flight_record(mission, "pursuit", episodes=3, seed=2, backend="kinematic")
    return af.write_html(record, tmp_path_factory.mktemp("html") / "replay.html")


def test_the_page_loads_with_no_console_message_and_fetches_nothing(page):
    text = page.read_text()
    assert not re.search(r"(src|href)\s*=|url\(|https?://|@import", text.replace('type="application/json"', ""))
    done = _chromium(page.as_uri(), "--dump-dom")
    assert done.returncode == 0, done.stderr[-2000:]
    assert "CONSOLE" not in done.stderr, re.findall(r"CONSOLE.*", done.stderr)
    body = re.search(r"<body[^>]*>", done.stdout).group(0)
    assert 'data-ready="1"' in body and "data-errors" not in body
    assert "episode 0: " in done.stdout and "(3 episodes)" in done.stdout  # the outcome and the summary


def test_the_slider_moves_the_aircraft(page, tmp_path):
    early = _shot(page, "slider=100", tmp_path / "early.png")
    late = _shot(page, "slider=700", tmp_path / "late.png")
    again = _shot(page, "slider=700", tmp_path / "again.png")
    assert np.array_equal(late, again)  # the picture is a function of the slider, nothing else
    assert (np.abs(early - late).max(axis=2) > 0.1).sum() > 200


def test_the_episode_picker_changes_the_picture(page, tmp_path):
    first = _shot(page, "pick=0&slider=500", tmp_path / "e0.png")
    second = _shot(page, "pick=1&slider=500", tmp_path / "e1.png")
    assert (np.abs(first - second).max(axis=2) > 0.1).sum() > 200


def test_play_advances_the_flight(page, tmp_path):
    still = _shot(page, "slider=0", tmp_path / "still.png", "--virtual-time-budget=3000")
    played = _shot(page, "slider=0&play=1", tmp_path / "played.png", "--virtual-time-budget=3000")
    assert (np.abs(still - played).max(axis=2) > 0.1).sum() > 100
