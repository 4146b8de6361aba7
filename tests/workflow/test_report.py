"""The report of the default build: every link and image resolves, the numbers are the stages'."""

from __future__ import annotations

import base64
import json
import re
from html.parser import HTMLParser
from pathlib import Path

import pytest

from ipmcfab.workflow import BuildResult
from ipmcfab.workflow.summary import hours_text

pytestmark = pytest.mark.slow

_MD_LINK = re.compile(r"\]\(([^)\s]+)\)")


class _Page(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.images: list[str] = []
        self.links: list[str] = []
        self.ids: set[str] = set()
        self.tags: set[str] = set()

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        a = dict(attrs)
        self.tags.add(tag)
        if a.get("id"):
            self.ids.add(str(a["id"]))
        if tag == "img":
            self.images.append(str(a.get("src")))
        if tag in ("a", "link") and a.get("href") is not None:
            self.links.append(str(a["href"]))


def test_every_markdown_link_resolves(lbbl_dir: Path) -> None:
    text = (lbbl_dir / "report.md").read_text(encoding="utf-8")
    targets = _MD_LINK.findall(text)
    assert len(targets) > 20
    missing = [t for t in targets if not (lbbl_dir / t).is_file()]
    assert missing == []
    images = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", text)
    assert sorted(images) == sorted(
        [
            "parts/linear-actuator/linear-actuator.preview.png",
            "parts/gripper/gripper.preview.png",
            "robot/gait-trajectory.png",
            "robot/gait-convergence.png",
        ]
    )


def test_html_is_self_contained_and_every_link_resolves(lbbl_dir: Path) -> None:
    page = _Page()
    page.feed((lbbl_dir / "index.html").read_text(encoding="utf-8"))
    assert "script" not in page.tags
    assert len(page.images) == 4
    for src in page.images:
        assert src.startswith("data:image/png;base64,")
        assert base64.b64decode(src.split(",", 1)[1])[:8] == b"\x89PNG\r\n\x1a\n"
    for href in page.links:
        if href.startswith("#"):
            assert href[1:] in page.ids
        elif href.startswith("data:"):
            continue
        else:
            assert "://" not in href and (lbbl_dir / href).is_file(), href


def test_embedded_images_are_the_files(lbbl_dir: Path) -> None:
    page = _Page()
    page.feed((lbbl_dir / "index.html").read_text(encoding="utf-8"))
    embedded = {base64.b64decode(src.split(",", 1)[1]) for src in page.images}
    on_disk = {p.read_bytes() for p in lbbl_dir.rglob("*.png")}
    assert embedded == on_disk


def test_report_shows_the_stage_numbers(lbbl_build: BuildResult, lbbl_dir: Path) -> None:
    text = (lbbl_dir / "report.md").read_text(encoding="utf-8")
    protocol = json.loads((lbbl_dir / "robot/crawler-lbbl.protocol.json").read_text())
    # the total of the timeline table: prints plus the robot protocol
    assert f"**{hours_text(lbbl_build.timeline.total_min)}**" in text
    assert f"{protocol['hydrolysis']['depth_um']:.0f} µm" in text
    gait = json.loads((lbbl_dir / "robot/gait.json").read_text())
    assert f"{gait['speed_cm_min']:.2f} cm/min" in text
    for part in lbbl_build.parts:
        assert f"| {part.gcode_info.layers} |" in text
    html = (lbbl_dir / "index.html").read_text(encoding="utf-8")
    assert hours_text(lbbl_build.timeline.total_min) in html


def test_parameter_table_carries_each_estimates_band(lbbl_dir: Path) -> None:
    """Under every estimated row, its 5-95 % band as parameters.json holds it (issue 18)."""
    text = (lbbl_dir / "report.md").read_text(encoding="utf-8")
    rows = json.loads((lbbl_dir / "robot/parameters.json").read_text())["rows"]
    estimated = [r for r in rows if r["source"].startswith("estimate")]
    assert estimated and all(r["band"] for r in estimated)
    for row in estimated:
        lo, hi = row["band"]["capacitance_mf"]
        r_lo, r_hi = row["band"]["resistance_ohm"]
        assert f"| 5-95 % | {r_lo:.0f}-{r_hi:.0f} | {lo:.1f}-{hi:.1f} |" in text
    assert "each band from their documented ranges" in text


def test_gait_section_says_whether_the_robot_crawls(lbbl_dir: Path) -> None:
    """The legs' Coulomb balance of the built model, as simulate prints it (issue 18)."""
    from ipmcfab.dynamics import load_robot
    from ipmcfab.dynamics.grip import grip_check

    expected = grip_check(load_robot("crawler-lbbl").model).message
    assert expected.startswith("grip: crawls:")
    gait = json.loads((lbbl_dir / "robot/gait.json").read_text())
    assert gait["grip"] == expected
    assert f"Does it crawl at all on the tube? {expected}" in (lbbl_dir / "report.md").read_text(
        encoding="utf-8"
    )
