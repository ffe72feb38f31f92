"""Test-suite set-up.

BLAS threads: on the 2-core CI machine, OpenBLAS threads in SuperLU and dense algebra
oversubscribe the cores (a 34k-unknown complex solve took 5.3 s of CPU instead of 0.29 s),
so the suite runs single-threaded BLAS unless the caller set otherwise. This must happen
before numpy is imported, hence at the top of conftest.

Hypothesis (tests/test_reliability_properties.py): the ``ci`` profile, the default, derives
its examples from each test's name (``derandomize``) and runs a bounded number of them with
no example database, so every run, on every machine, tries the same inputs in under a
minute. ``pytest --hypothesis-profile=thorough`` draws 20 times as many at random.
"""

import os

for _name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_name, "1")
os.environ.setdefault("MPLBACKEND", "Agg")


import pytest  # noqa: E402
from hypothesis import HealthCheck, settings  # noqa: E402

_CHECKS = [HealthCheck.function_scoped_fixture, HealthCheck.too_slow,
           HealthCheck.filter_too_much]
settings.register_profile("ci", derandomize=True, max_examples=25, deadline=None,
                          database=None, print_blob=False, suppress_health_check=_CHECKS)
settings.register_profile("thorough", max_examples=500, deadline=None,
                          suppress_health_check=_CHECKS)
settings.load_profile("ci")


@pytest.fixture
def cli(capsys):
    """Run ``granheat ARGS...`` in-process; returns (exit code, stdout, stderr)."""
    from granheat.cli import main

    def run(*argv):
        capsys.readouterr()
        try:
            main([str(a) for a in argv])
            code = 0
        except SystemExit as exc:
            code = exc.code if isinstance(exc.code, int) else 1
        out = capsys.readouterr()
        return code, out.out, out.err

    return run


#: The names a headless Chromium goes by on PATH.
CHROMIUM = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")

#: Run in the page after it loads: each image's state in the browser, the numeric table
#: cells whose text the layout broke over more than one line, and where the figures lie;
#: written into the page for --dump-dom to return.
_LOOK = """<script>
window.addEventListener("load", () => {
  const images = [...document.images].map(i => ({alt: i.alt, width: i.naturalWidth,
      height: i.naturalHeight, loaded: i.complete && i.naturalWidth > 0,
      shown: i.getBoundingClientRect().width}));
  const wrapped = [...document.querySelectorAll("td.num")].filter(td => {
      const r = document.createRange();
      r.selectNodeContents(td);
      return new Set([...r.getClientRects()].map(q => Math.round(q.top))).size > 1;
  }).map(td => td.textContent);
  const boxes = [...document.querySelectorAll("figure")].map(f => f.getBoundingClientRect());
  const out = document.createElement("pre");
  out.id = "browser-look";
  out.textContent = JSON.stringify({images, wrapped,
      numbers: document.querySelectorAll("td.num").length,
      figures_top: Math.min(...boxes.map(b => b.top + window.scrollY)),
      figures_bottom: Math.max(...boxes.map(b => b.bottom + window.scrollY))});
  document.body.appendChild(out);
});
</script>"""


@pytest.fixture
def browser(tmp_path):
    """Look at an HTML report in headless Chromium: ``look(report.html)`` returns a dict with
    ``images`` (alt, natural width and height, loaded, width shown [px]) as the browser
    decoded them, ``wrapped`` (numeric table cells laid out over several lines), ``numbers``
    (their count), and ``screenshot`` (a PNG of the page down to its last figure) with
    ``figure_ink`` (the fraction of that figure band's pixels that are not white). Skips
    without a Chromium on PATH (docs/reproduce.md says how to get one)."""
    import base64
    import html
    import io
    import json
    import re
    import shutil
    import subprocess

    exe = next((shutil.which(name) for name in CHROMIUM if shutil.which(name)), None)
    if exe is None:
        pytest.skip("no headless Chromium on PATH (chromium, chromium-browser or "
                    "google-chrome): install one, e.g. `apt-get install chromium`, to look "
                    "at the report in a browser")
    # --no-sandbox: Chromium refuses to run as root (CI containers) with its sandbox
    flags = [exe, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
             f"--user-data-dir={tmp_path / 'chromium-profile'}", "--virtual-time-budget=20000"]

    def look(report):
        import numpy as np
        from PIL import Image

        page = report.read_text()
        probe = tmp_path / "look.html"
        probe.write_text(page.replace("</body>", _LOOK + "</body>"))
        dom = subprocess.run(flags + ["--window-size=1200,900", "--dump-dom", probe.as_uri()],
                             capture_output=True, text=True, timeout=120, check=True).stdout
        found = re.search(r'<pre id="browser-look">(.*?)</pre>', dom, re.S)
        assert found, "the page's check did not run in the browser"
        out = json.loads(html.unescape(found.group(1)))
        # the embedded PNGs decode outside the browser too, at the size it decoded them
        sources = re.findall(r"<img [^>]*src='data:image/png;base64,([^']+)'", page)
        out["decoded"] = [Image.open(io.BytesIO(base64.b64decode(s))).size for s in sources]
        bottom = int(out["figures_bottom"]) + 20
        shot = tmp_path / "report.png"
        subprocess.run(flags + [f"--window-size=1200,{bottom}", f"--screenshot={shot}",
                                report.resolve().as_uri()],
                       capture_output=True, timeout=120, check=True)
        band = Image.open(shot).convert("L").crop((0, int(out["figures_top"]), 1200, bottom))
        out["screenshot"] = shot
        out["figure_ink"] = float(np.mean(np.asarray(band) < 245))
        return out

    return look
