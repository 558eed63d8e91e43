"""A page of the built documentation site in headless Chromium: a screenshot and the number of
formulas KaTeX rendered (and failed to), so that the maths can be checked by eye and by a test.

    mkdocs build --strict
    python tools/docs_screenshot.py site system-model --out system-model.png

Chromium: Debian's package ``chromium`` (``apt-get install chromium``); the site is served on
localhost by this script, nothing is fetched from elsewhere (KaTeX is the site's own copy).
"""

from __future__ import annotations

import argparse
import functools
import shutil
import subprocess
import tempfile
import threading
from http.server import SimpleHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path

FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--hide-scrollbars",
    "--virtual-time-budget=10000",  # let the page's scripts (KaTeX) run before the capture
]


class QuietHandler(SimpleHTTPRequestHandler):
    def log_message(self, format, *args):  # noqa: A002 (the base class's name)
        pass


def render(site: Path, page: str, out: Path, chromium: str = "chromium", size: str = "1400,2200") -> dict:
    """Serve ``site``, open ``page`` (e.g. ``system-model``) in headless Chromium; write the
    screenshot to ``out`` and return the counts of rendered formulas and of KaTeX errors."""
    binary = shutil.which(chromium)
    if binary is None:
        raise FileNotFoundError(f"{chromium} not found (apt-get install chromium)")
    server = ThreadingHTTPServer(("127.0.0.1", 0), functools.partial(QuietHandler, directory=str(site)))
    threading.Thread(target=server.serve_forever, daemon=True).start()
    url = f"http://127.0.0.1:{server.server_address[1]}/{page}/"
    try:
        with tempfile.TemporaryDirectory() as profile:
            common = [binary, *FLAGS, f"--user-data-dir={profile}"]
            dom = subprocess.run([*common, "--dump-dom", url], capture_output=True, text=True, timeout=120).stdout
            subprocess.run(
                [*common, f"--window-size={size}", f"--screenshot={out.resolve()}", url],
                capture_output=True,
                timeout=120,
            )
    finally:
        server.shutdown()
    return {"formulas": dom.count('class="katex"'), "errors": dom.count("katex-error"), "screenshot": out}


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("site", type=Path, help="the built site (mkdocs build)")
    parser.add_argument("page", help="the page's path in the site, e.g. system-model")
    parser.add_argument("--out", type=Path, default=Path("page.png"))
    args = parser.parse_args(argv)
    result = render(args.site, args.page, args.out)
    print(f"{result['formulas']} formulas rendered, {result['errors']} KaTeX errors; screenshot {result['screenshot']}")


if __name__ == "__main__":
    main()
