"""End to end in a real browser: ``seewhy ui`` serves the app, Debian's chromium
(driven by playwright) uses it like an expert would.

Needs ``/usr/bin/chromium`` (``make test`` installs it via ``scripts/debian-deps.sh``);
skipped when it is missing, except under ``CI=true``, where a missing browser fails.
Screenshots of every page are written to ``$SEEWHY_SCREENSHOTS``
(default: the test's tmp dir) so a person can look at them.
"""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from collections.abc import Iterator
from pathlib import Path

import pytest

from kb import formats

CHROMIUM = Path("/usr/bin/chromium")
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
SUITES = Path(__file__).resolve().parents[1] / "regress"
START_TIMEOUT_S = 90
STEP_TIMEOUT_MS = 30_000

CY_NODE_DRAWN = "id => document.getElementById('cy')?._cyreg?.cy?.$id(id).length === 1"
CY_NODE_POSITION = "id => document.getElementById('cy')._cyreg.cy.$id(id).renderedPosition()"

pytestmark = pytest.mark.skipif(
    not CHROMIUM.exists() and os.environ.get("CI") != "true", reason="needs /usr/bin/chromium"
)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _wait_healthy(base: str, server: subprocess.Popen, log: Path) -> None:
    """Poll ``/_stcore/health`` until the server answers ``ok`` (or fail with its log)."""
    deadline = time.monotonic() + START_TIMEOUT_S
    while time.monotonic() < deadline:
        if server.poll() is not None:
            tail = log.read_text(errors="replace")[-3000:]
            raise AssertionError(f"seewhy ui exited with {server.returncode}:\n{tail}")
        try:
            with urllib.request.urlopen(f"{base}/_stcore/health", timeout=5) as reply:
                if reply.read().strip() == b"ok":
                    return
        except (urllib.error.URLError, ConnectionError, TimeoutError):
            pass
        time.sleep(0.25)  # polling a port, not synchronising with the page
    raise AssertionError(f"no answer from {base}/_stcore/health in {START_TIMEOUT_S}s")


@pytest.fixture(scope="module")
def screenshots(tmp_path_factory: pytest.TempPathFactory) -> Path:
    where = os.environ.get("SEEWHY_SCREENSHOTS")
    path = Path(where) if where else tmp_path_factory.mktemp("screenshots")
    path.mkdir(parents=True, exist_ok=True)
    return path


@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory, seeded_kb_url: str) -> Iterator[str]:
    """``seewhy ui --headless`` on a free loopback port over a seeded KB; yields its URL."""
    port = _free_port()
    log = tmp_path_factory.mktemp("server") / "streamlit.log"
    env = {**os.environ, "SEEWHY_SUITES": str(SUITES), "SEEWHY_ACTOR": "e2e"}
    command = [sys.executable, "-m", "ui.cli", "ui", "--kb", seeded_kb_url, "--port", str(port)]
    with log.open("wb") as out:
        proc = subprocess.Popen([*command, "--headless"], env=env, stdout=out, stderr=out)
    base = f"http://127.0.0.1:{port}"
    try:
        _wait_healthy(base, proc, log)
        yield base
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


@pytest.fixture(scope="module")
def page(server: str):
    playwright_api = pytest.importorskip("playwright.sync_api")
    with playwright_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
        context = browser.new_context(
            viewport={"width": 1440, "height": 1200}, accept_downloads=True
        )
        context.set_default_timeout(STEP_TIMEOUT_MS)
        tab = context.new_page()
        tab.goto(server)
        yield tab
        browser.close()


def _open(page, label: str, heading: str) -> None:
    """Click ``label`` in the sidebar navigation and wait for the page's heading."""
    page.get_by_test_id("stSidebarNav").get_by_role("link", name=label).click()
    page.get_by_role("heading", name=heading).wait_for()
    _settled(page)


def _drawn_frame(page, node: str):
    """The graph component's frame once it has drawn ``node``. The component's
    iframe can be replaced while Streamlit reruns, so each poll looks it up again
    instead of waiting on a frame that may be stale."""
    deadline = time.monotonic() + STEP_TIMEOUT_MS / 1000
    while True:
        handle = page.locator('iframe[title*="st_link_analysis"]').last.element_handle()
        frame = handle.content_frame() if handle is not None else None
        try:
            if frame is not None and frame.evaluate(CY_NODE_DRAWN, node):
                return frame
        except Exception:  # the frame was detached mid-poll: look it up again
            if time.monotonic() > deadline:
                raise
        if time.monotonic() > deadline:
            raise TimeoutError(f"graph component never drew node {node!r}")
        time.sleep(0.25)


def _settled(page) -> None:
    """Wait until the script run triggered by the last interaction has finished."""
    page.locator('[data-testid="stApp"][data-test-script-state="notRunning"]').wait_for()


def _metric(page, label: str) -> str:
    metric = page.get_by_test_id("stMetric").filter(has=page.get_by_text(label, exact=True))
    return metric.get_by_test_id("stMetricValue").inner_text()


def _selectbox(page, label: str):
    return page.get_by_test_id("stSelectbox").filter(has=page.get_by_text(label, exact=True))


def _choose(page, label: str, option: str) -> None:
    """Pick ``option`` in the selectbox labelled ``label``."""
    _selectbox(page, label).locator("input").click()
    page.get_by_role("option", name=option, exact=True).click()


def _type(page, label: str, text: str) -> None:
    """Type ``text`` (a name the list lacks) into the selectbox labelled ``label``."""
    box = _selectbox(page, label).locator("input")
    box.fill(text)
    box.press("Enter")


def test_graph_page_draws_the_component(page, screenshots: Path) -> None:
    page.get_by_role("heading", name="Argument graph").wait_for()
    component = page.locator('iframe[title*="st_link_analysis"]')
    component.content_frame.locator("#cy canvas").first.wait_for()
    assert _metric(page, "in") == "3"
    assert _metric(page, "out") == "1"
    frame = _drawn_frame(page, "r")
    where = frame.evaluate(CY_NODE_POSITION, "r")
    frame.locator("#cy").click(position=where)
    page.get_by_test_id("stMarkdown").filter(has_text="Selected:").filter(has_text="cup").wait_for()
    page.screenshot(path=screenshots / "graph.png", full_page=True)


def test_inject_refuses_an_unknown_argument(page) -> None:
    _open(page, "Inject", "Inject or retract")
    page.get_by_text("Add attack / support").click()
    _settled(page)
    _type(page, "From", "zz")
    _choose(page, "To", "a")
    page.get_by_role("button", name="Preview change").click()
    page.get_by_test_id("stAlert").filter(has_text="no live argument 'zz'").wait_for()
    assert page.get_by_role("button", name="Commit").count() == 0


def test_inject_attack_changes_a_status(page, screenshots: Path) -> None:
    _choose(page, "From", "c")
    _choose(page, "To", "r")
    page.get_by_label("Note (why)").fill("r is contradicted by c")
    page.get_by_role("button", name="Preview change").click()
    pending = page.get_by_test_id("stTable")
    pending.get_by_text("out", exact=True).wait_for()
    assert "r" in pending.inner_text()
    page.screenshot(path=screenshots / "inject.png", full_page=True)
    page.get_by_role("button", name="Commit").click()
    page.get_by_text("Status changes: r: in → out.").wait_for()
    _open(page, "Graph", "Argument graph")
    assert _metric(page, "out") == "2"
    assert _metric(page, "in") == "2"


def test_why_and_history_pages(page, screenshots: Path) -> None:
    _open(page, "Why", "Why?")
    _choose(page, "Argument", "b — claim b")
    verdict = "b is not accepted (credulous, GR): grounded-undefended"
    page.get_by_test_id("stAlertContentError").filter(has_text=verdict).wait_for()
    page.get_by_test_id("stGraphVizChart").locator("svg").filter(has_text="a->b").wait_for()
    _settled(page)
    page.screenshot(path=screenshots / "why.png", full_page=True)
    _open(page, "History", "History")
    page.get_by_test_id("stDataFrame").wait_for()
    page.screenshot(path=screenshots / "history.png", full_page=True)


def test_export_downloads_a_parsable_file(page, screenshots: Path) -> None:
    _open(page, "Export", "Export and import")
    with page.expect_download() as download:
        page.get_by_test_id("stDownloadButton").get_by_role("button", name="json").click()
    text = Path(download.value.path()).read_text(encoding="utf-8")
    doc = formats.parse(text, "json", download.value.suggested_filename)
    assert {a.name for a in doc.arguments} == {"a", "b", "c", "r"}
    assert ("c", "r") in doc.attacks


def test_malformed_upload_shows_the_line(page, screenshots: Path, tmp_path: Path) -> None:
    bad = tmp_path / "broken.apx"
    bad.write_text("arg(a).\narg(b).\natt(a,c).\n", encoding="utf-8")
    page.get_by_test_id("stFileUploaderDropzoneInput").set_input_files(bad)
    page.get_by_test_id("stFileChipName").filter(has_text="broken.apx").wait_for()
    _settled(page)
    page.get_by_role("button", name="Import").click()
    error = page.get_by_test_id("stAlert").filter(has_text="broken.apx:3:")
    error.wait_for()
    page.screenshot(path=screenshots / "export.png", full_page=True)


def test_regress_page_runs_a_suite(page, screenshots: Path) -> None:
    _open(page, "Regress", "Regression suites")
    _choose(page, "Engine", "native")
    page.get_by_role("button", name="Run").click()
    page.get_by_test_id("stDataFrame").wait_for()
    assert _metric(page, "failed") == "0"
    page.screenshot(path=screenshots / "regress.png", full_page=True)


def _scene(n: int = 24) -> str:
    """A bipolar framework in APX (``n`` + 3 arguments): attack chains, supports, an odd cycle."""
    facts = [f"arg(p{i})." for i in range(n)]
    facts += [f"att(p{i},p{(i + 1) % n})." for i in range(0, n, 2)]
    facts += [f"att(p{i},p{(i * 5 + 3) % n})." for i in range(1, n, 3)]
    facts += [f"support(p{i},p{(i + 7) % n})." for i in range(0, n, 4)]
    facts += ["arg(q0). arg(q1). arg(q2).", "att(q0,q1). att(q1,q2). att(q2,q0)."]  # odd cycle
    return "\n".join(facts) + "\n"


def test_imported_bipolar_framework_is_drawn(page, screenshots: Path, tmp_path: Path) -> None:
    _open(page, "Export", "Export and import")
    scene = tmp_path / "scene.apx"
    scene.write_text(_scene(), encoding="utf-8")
    page.get_by_test_id("stFileUploaderDropzoneInput").set_input_files(scene)
    page.get_by_test_id("stFileChipName").filter(has_text="scene.apx").wait_for()
    _settled(page)
    page.get_by_role("button", name="Import").click()
    page.get_by_text("Imported 27 arguments").wait_for()
    _open(page, "Graph", "Argument graph")
    assert (
        "27 of 27 arguments shown"
        in page.get_by_test_id("stCaptionContainer").all_inner_texts()[-1]
    )
    _drawn_frame(page, "q2")
    page.screenshot(path=screenshots / "graph-scene.png", full_page=True)


def test_see_page_recognises_a_cloud_and_draws_its_parts(
    page, screenshots: Path, tmp_path: Path, seeded_kb_url: str
) -> None:
    """Late in the module: it adds the ``see:aabl`` framework and its facts to the
    shared KB (the Facts test after it retracts one)."""
    from kb.store import KnowledgeBase
    from perception.io import write_pcd
    from perception.recognise import Recogniser
    from perception.synthetic import generate_dataset

    rec = Recogniser()
    for view in generate_dataset(["mug", "bottle"], 2, 1, seed=0):
        rec.teach_view(view)
    held = generate_dataset(["mug", "bottle"], 1, 1, seed=5)
    view = next(v for v in held if rec.see(v.points).category == v.category)
    model, cloud = tmp_path / "see-model", tmp_path / "held.pcd"
    with KnowledgeBase(seeded_kb_url) as kb:
        rec.save(model, kb)
    write_pcd(cloud, view.points)
    _open(page, "See", "See")
    for label, text in (("Model directory", model), ("Cloud file (PCD, PLY, XYZ)", cloud)):
        box = page.get_by_label(label)
        box.fill(str(text))
        box.press("Enter")
        _settled(page)
    page.get_by_role("button", name="Recognise").click()
    page.get_by_test_id("stAlertContentSuccess").filter(has_text=f"is a {view.category}").wait_for()
    page.get_by_test_id("stImage").locator("img").wait_for()
    _settled(page)
    texts = page.get_by_test_id("stMarkdown").all_inner_texts()
    assert any(f"{view.category}: it has " in t for t in texts), texts
    page.screenshot(path=screenshots / "see.png", full_page=True)


def test_facts_page_retracts_the_recognition(page, seeded_kb_url: str) -> None:
    """After the See page's test: its ``recognised_as`` fact, retracted in the browser."""
    from kb.store import KnowledgeBase

    with KnowledgeBase(seeded_kb_url) as kb:
        answer = next(f for f in kb.facts() if f["predicate"] == "recognised_as")
    _open(page, "Facts", "Facts")
    for label, text in (("Subject, predicate, object or model contains", "recognised_as"),
                        ("Why (kept in the change log)", "not what it is")):  # fmt: skip
        box = page.get_by_label(label)
        box.fill(text)
        box.press("Enter")
        _settled(page)
    page.get_by_text("1 of ").wait_for()
    page.get_by_role("button", name="Retract").click()
    done = f"Retracted fact {answer['id']}"
    page.get_by_test_id("stAlertContentSuccess").filter(has_text=done).wait_for()
    with KnowledgeBase(seeded_kb_url) as kb:
        assert answer["id"] not in {f["id"] for f in kb.facts()}
        assert kb.transactions()[-1].note == "not what it is"


def test_categories_page_teaches_a_new_category_and_asks(
    page, screenshots: Path, tmp_path: Path, seeded_kb_url: str
) -> None:
    """After the Facts test (it adds ``like_category`` and model facts to the shared KB)."""
    from kb.store import KnowledgeBase
    from perception.agent import PerceptionAgent
    from perception.bow import build_dictionary
    from perception.features import DescriptorConfig, read_view, view_spin_images

    good = Path(__file__).resolve().parents[2] / "data" / "pointclouds" / "good"
    bowl, plate = (good / "bowl.pcd"), (good / "plate.pcd")
    views = [read_view(path) for path in (bowl, plate)]
    spins = [view_spin_images(v.points, DescriptorConfig(), v.normals) for v in views]
    model = tmp_path / "perceive-model"
    PerceptionAgent.teach_saved(model, "bowl", [(views[0].points, views[0].normals)],
                                dictionary=lambda: build_dictionary(spins, 30, 0))  # fmt: skip
    _open(page, "Categories", "Categories")
    for label, text in (("Model directory", model), ("Cloud file (PCD, PLY, XYZ)", plate),
                        ("Category to teach", "plate")):  # fmt: skip
        box = page.get_by_label(label)
        box.fill(str(text))
        box.press("Enter")
        _settled(page)
    page.get_by_role("button", name="Teach").click()
    success = page.get_by_test_id("stAlertContentSuccess")
    success.filter(has_text="Taught plate with plate.pcd").wait_for()
    _settled(page)
    page.get_by_role("button", name="Ask").click()
    success.filter(has_text="plate is a plate").wait_for()
    _settled(page)
    page.screenshot(path=screenshots / "categories.png", full_page=True)
    assert PerceptionAgent.load(model).learner.views == {"bowl": 1, "plate": 1}
    with KnowledgeBase(seeded_kb_url) as kb:
        asked = [f["object"] for f in kb.facts("plate") if f["predicate"] == "like_category"]
        assert asked == ["plate"]
        assert kb.transactions()[-1].actor == "e2e"
