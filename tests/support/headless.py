"""Run a page in a real headless Chromium (Debian's ``chromium`` package) for the replay tests.

`dump_dom` loads a ``file://`` URL, lets its scripts run on virtual time and returns the DOM
after them, with the browser's console messages (``--enable-logging=stderr``).
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--hide-scrollbars",
)


def chromium() -> str | None:
    """The Chromium executable (``TDSIM_CHROMIUM`` or ``chromium`` / ``chromium-browser`` on PATH)."""
    env = os.environ.get("TDSIM_CHROMIUM")
    if env:
        return env
    return shutil.which("chromium") or shutil.which("chromium-browser")


@dataclass(frozen=True)
class Page:
    dom: str
    console: list[str]

    def output(self, ident: str) -> str:
        """The text of ``<output id="ident">`` (HTML entities of JSON text undone)."""
        m = re.search(rf'<output id="{ident}">(.*?)</output>', self.dom, re.S)
        if m is None:
            raise AssertionError(f"no <output id={ident!r}> in the dumped DOM")
        return m.group(1).replace("&quot;", '"').replace("&lt;", "<").replace("&gt;", ">").replace("&amp;", "&")


def _run(args: list[str], timeout: float) -> subprocess.CompletedProcess[str]:
    exe = chromium()
    if exe is None:
        raise RuntimeError("no chromium on PATH")
    with tempfile.TemporaryDirectory(prefix="tdsim-chromium-") as profile:
        return subprocess.run(
            [exe, *FLAGS, f"--user-data-dir={profile}", *args],
            capture_output=True,
            text=True,
            timeout=timeout,
            check=False,
        )


def dump_dom(path: Path, fragment: str = "", budget_ms: int = 5000, timeout: float = 60.0) -> Page:
    url = path.resolve().as_uri() + (f"#{fragment}" if fragment else "")
    res = _run(["--enable-logging=stderr", "--v=0", f"--virtual-time-budget={budget_ms}", "--dump-dom", url], timeout)
    if res.returncode != 0:
        raise AssertionError(f"chromium exited with {res.returncode}: {res.stderr[-2000:]}")
    console = [line for line in res.stderr.splitlines() if "CONSOLE" in line]
    return Page(res.stdout, console)


def screenshot(path: Path, dest: Path, fragment: str = "", size: tuple[int, int] = (1200, 800)) -> Path:
    url = path.resolve().as_uri() + (f"#{fragment}" if fragment else "")
    res = _run(["--virtual-time-budget=5000", f"--window-size={size[0]},{size[1]}", f"--screenshot={dest}", url], 60.0)
    if res.returncode != 0 or not dest.exists():
        raise AssertionError(f"chromium screenshot failed ({res.returncode}): {res.stderr[-2000:]}")
    return dest
