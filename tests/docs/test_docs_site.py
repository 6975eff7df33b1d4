"""The documentation site (docs/site): built by the README's command with warnings as errors, its
front page opened in headless Chromium (title, navigation, a notebook's figure, a non-blank
screenshot), every notebook rendered with its figures, and the equations page linking every
citation the docstrings make. The build executes every notebook: the slow tier."""
import re
import shlex
import shutil
import subprocess
import sys
from html.parser import HTMLParser

import pytest

from support.paths import README, ROOT

SITE = ROOT / "docs" / "site"
sys.path.insert(0, str(SITE / "_ext"))
import zmpkit_equations  # noqa: E402  (docs/site/_ext, the site's extensions)
import zmpkit_site  # noqa: E402


def _build_command():
    """The README's one command that builds the site, as arguments."""
    lines = [line for line in re.findall(r"`([^`]*-m sphinx[^`]*)`", README.read_text())]
    assert len(lines) == 1, f"README should give one sphinx build command, has {lines}"
    return shlex.split(lines[0])


def test_the_readme_builds_the_site_with_warnings_as_errors():
    args = _build_command()
    assert args[:3] == ["python", "-m", "sphinx"] and "-W" in args and args[-2] == "docs/site", args


def test_every_doc_is_on_the_site():
    """Each docs/*.md and the README are included by a page of the site: none left out."""
    included = {(page.parent / m).resolve() for page in SITE.glob("*.md")
                for m in re.findall(r"```\{include\} (\S+)", page.read_text())}
    wanted = set(sorted((ROOT / "docs").glob("*.md"))) | {README}
    assert not wanted - included, f"not on the site: {sorted(p.name for p in wanted - included)}"


def test_citations_are_read_as_ranges_and_lists():
    assert zmpkit_equations.numbers("eqs 19-20, 31-32 for n; eq 22's; Eqs. 7, 21-22 and eq11") == [19, 20, 31, 32, 22, 7, 21]
    assert zmpkit_equations.numbers("eq 29 as printed (k_px negated), 3 mm") == [29]


def test_docstrings_are_read_as_plain_text():
    """``*`` and ``|`` in a docstring's prose are escaped (|det J| is no substitution, *args no
    emphasis), but not inside ``literals`` (one may span two lines), ``>>>`` examples or ``::`` blocks."""
    lines = ["|det J| < s, f(*args), ``zk_real", "*in`` and ``a|b``", "", ">>> 2 * 3", "6", "",
             "C::", "", "    x = *p | q;", "after *", ""]
    zmpkit_site.plain_text(None, "function", "f", None, {}, lines)
    assert lines == [r"\|det J\| < s, f(\*args), ``zk_real", "*in`` and ``a|b``", "", ">>> 2 * 3", "6", "",
                     "C::", "", "    x = *p | q;", r"after \*", ""]


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    """The site built by the README's command (``python`` this interpreter), into a scratch folder."""
    out = tmp_path_factory.mktemp("site") / "html"
    args = _build_command()
    run = subprocess.run([sys.executable, *args[1:-1], str(out)], cwd=ROOT, capture_output=True, text=True,
                         timeout=1800)
    warnings = [line for line in run.stderr.splitlines() if "WARNING" in line or "ERROR" in line]
    assert run.returncode == 0, "\n".join(warnings[-20:] or run.stderr.splitlines()[-20:])
    return out


def _chromium(*args):
    browser = shutil.which("chromium")
    if browser is None:
        pytest.fail("chromium is not installed (apt-get install -y chromium; .ci/run installs it)")
    # --no-sandbox: CI runs as root, where Chromium's sandbox refuses to start
    return subprocess.run([browser, "--headless", "--no-sandbox", "--disable-gpu", *args],
                          capture_output=True, text=True, timeout=120)


class _Page(HTMLParser):
    """What the front page shows: its title (the document's, not an SVG icon's) and first heading,
    its navigation links (the links of a ``<nav>``, or of furo's sidebar tree, which is a ``div``),
    the images inside a notebook cell's output (myst-nb's ``cell_output``)."""

    VOID = ("img", "meta", "link", "br", "hr", "input", "source", "use", "path")

    def __init__(self):
        super().__init__()
        self.title, self.h1, self.nav_links, self.output_images = None, None, [], []
        self._stack, self._text = [], None

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if tag not in self.VOID:
            self._stack.append((tag, attrs.get("class") or ""))
        if (tag == "title" and self.title is None and any(t == "head" for t, _ in self._stack)) or \
                (tag == "h1" and self.h1 is None):
            self._text = (tag, [])
        if tag == "a" and any(t == "nav" or "sidebar-tree" in c.split() for t, c in self._stack):
            self.nav_links.append(attrs.get("href", ""))
        if tag == "img" and any("cell_output" in c for _, c in self._stack):
            self.output_images.append(attrs.get("src", ""))

    def handle_endtag(self, tag):
        for k in range(len(self._stack) - 1, -1, -1):
            if self._stack[k][0] == tag:
                del self._stack[k:]
                break
        if self._text and self._text[0] == tag:
            setattr(self, tag if tag == "h1" else "title", "".join(self._text[1]).strip())
            self._text = None

    def handle_data(self, data):
        if self._text:
            self._text[1].append(data)


@pytest.mark.slow
def test_front_page_in_chromium_shows_title_navigation_and_a_figure(site, tmp_path):
    import numpy as np
    from PIL import Image

    index = site / "index.html"
    dom = _chromium("--dump-dom", index.as_uri())
    assert dom.returncode == 0, dom.stderr[-2000:]
    page = _Page()
    page.feed(dom.stdout)
    assert page.title.startswith("zmpkit") and page.h1.startswith("zmpkit"), (page.title, page.h1)
    for target in ("notebooks.html", "api.html", "equations.html", "errata.html"):
        assert target in page.nav_links, f"navigation lacks {target}: {page.nav_links}"
    assert page.output_images, "the front page shows no figure of an executed cell"
    figure = np.asarray(Image.open(site / page.output_images[0]).convert("L"))
    assert figure.shape[1] > 400 and len(np.unique(figure)) > 10, "the front page's figure is blank"

    # the first screen of a tall window: the title, the navigation and the Quick start's figure
    shot, height = tmp_path / "front.png", 1400
    run = _chromium(f"--screenshot={shot}", f"--window-size=1280,{height}", "--hide-scrollbars", index.as_uri())
    assert run.returncode == 0 and shot.exists(), run.stderr[-2000:]
    pixels = np.asarray(Image.open(shot).convert("RGB"))
    assert pixels.shape == (height, 1280, 3)
    _, counts = np.unique(pixels.reshape(-1, 3), axis=0, return_counts=True)
    assert len(counts) > 50 and counts.max() < 0.9 * 1280 * height, "the screenshot is (nearly) uniform"
    # the top holds the title and the sidebar: dark text on a light ground
    top = pixels[:300].mean(axis=2)
    assert top.min() < 80 and top.max() > 200
    # the figure is on screen: its most common saturated colour (the first line's, matplotlib's C0;
    # no colour of the theme) covers part of the screenshot. Measured: 2,311 pixels, all in the figure.
    ink_of = np.asarray(Image.open(site / page.output_images[0]).convert("RGB")).reshape(-1, 3).astype(int)
    colours, uses = np.unique(ink_of[np.ptp(ink_of, axis=1) > 100], axis=0, return_counts=True)
    ink = colours[uses.argmax()]
    shown = int((np.abs(pixels.astype(int) - ink).max(axis=2) < 16).sum())
    assert shown > 500, f"the front page's figure (colour {ink.tolist()}) is not on its first screen: {shown} pixels"


def _plots(path):
    """Whether notebook ``path`` plots (the cells tests/docs/test_notebooks.py requires an image of)."""
    import nbformat
    from test_notebooks import PLOTS, without_definitions
    nb = nbformat.read(path, as_version=4)
    return any(PLOTS.search(without_definitions(c.source)) for c in nb.cells if c.cell_type == "code")


@pytest.mark.slow
def test_every_notebook_is_rendered_with_its_figures(site):
    notebooks = sorted((ROOT / "notebooks").glob("*.ipynb"))
    assert notebooks
    for path in notebooks:
        page = site / "notebooks" / f"{path.stem}.html"
        assert page.exists(), f"{path.name} is not on the site"
        html = page.read_text()
        if _plots(path):
            images = re.findall(r'<img[^>]+src="(\.\./_images/[^"]+\.png)"', html)
            assert images, f"{path.name}'s page shows no figure"
            assert all((page.parent / src).resolve().is_file() for src in images)


@pytest.mark.slow
def test_api_pages_show_the_docstrings_as_written(site):
    """Every module has its page, and no page shows an escape (``\\*``) that plain_text added."""
    for name in zmpkit_site.modules():
        html = (site / zmpkit_site.API / f"{name}.html").read_text()
        escape = re.search(r".{0,40}\\[*|].{0,20}", html)
        assert escape is None, f"{name} shows {escape.group(0)!r}"


@pytest.mark.slow
def test_equations_page_links_every_citation_of_the_docstrings(site):
    html = (site / "equations.html").read_text()
    items = dict(re.findall(r'<dt id="eq-(\d+)">eq \d+</dt><dd>(.*?)</dd>', html, re.S))
    cited = zmpkit_equations.citations()
    assert {22, 29, 30} <= set(cited) and len(cited) >= 30  # the docstrings cite eqs 1-33
    assert ("attr", "zmpkit.derive.leg.Leg.zmp", "zmpkit.derive.leg", True) in cited[22]
    assert sorted(int(n) for n in items) == sorted(cited)
    for number, objects in cited.items():
        links = re.findall(r'<a class="reference internal" href="([^"]+)" title="([^"]+)">', items[str(number)])
        titles = [title for _, title in links]
        for role, target, module, documented in objects:
            assert (target if documented else module) in titles, f"eq {number}: {target} is not linked"
        for href, _ in links:
            assert (site / href.split("#")[0]).is_file(), href
