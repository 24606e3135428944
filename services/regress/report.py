"""A regression run as JUnit XML (for CI dashboards) and a Markdown summary (for people)."""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from typing import Any

from services.regress.runner import Measured, Row, case_passed


def _fmt(value: float | None) -> str:
    return "—" if value is None else f"{value:.6g}"


_CONTROL = re.compile(r"[\x00-\x1f\x7f-\x9f\u2028\u2029]+")
#: What opens markup inside a line (emphasis, code, links, tags, table cells, headings, GFM
#: strikethrough); line-start markup (lists, quotes) cannot occur after the prefix we write.
_MARKDOWN = re.compile(r"([\\`*_\[\]<>|#~])")


def md_text(text: str) -> str:
    """`text` as literal Markdown text on one line: control characters (newlines among them)
    become a space and every character Markdown or HTML could read as markup is escaped, so a
    name from a suite file can neither start a heading or a table row nor open a link or tag."""
    return _MARKDOWN.sub(r"\\\1", _CONTROL.sub(" ", text))


def junit_xml(
    suite_name: str, measured: Sequence[Measured], rows: Sequence[Row], allow_new: bool
) -> str:
    failures = sum(not case_passed(m, rows, allow_new) for m in measured)
    root = ET.Element(
        "testsuite",
        name=suite_name,
        tests=str(len(measured)),
        failures=str(failures),
        errors="0",
        time=f"{sum(m.wall_time for m in measured):.3f}",
    )
    for m in measured:
        case = ET.SubElement(
            root, "testcase", classname=suite_name, name=m.case.name, time=f"{m.wall_time:.3f}"
        )
        mine = [r for r in rows if r.case == m.case.name]
        if not case_passed(m, rows, allow_new):
            bad = [r for r in mine if r.status != "pass"]
            lines = [
                f"{r.key}: baseline {_fmt(r.baseline)}, value {_fmt(r.value)} "
                f"({r.status}, tolerance {r.tolerance})"
                for r in bad
            ]
            lines += m.errors
            failure = ET.SubElement(case, "failure", message=lines[0] if lines else "failed")
            failure.text = "\n".join(lines)
        out = ET.SubElement(case, "system-out")
        out.text = (
            f"evaluations reused from the cache: {m.reused}; recomputed: {m.recomputed}\n"
            + "\n".join(f"{r.key} = {_fmt(r.value)}" for r in mine)
        )
    ET.indent(root)
    return ET.tostring(root, encoding="unicode", xml_declaration=True) + "\n"


def markdown(
    suite_name: str, measured: Sequence[Measured], rows: Sequence[Row], allow_new: bool
) -> str:
    passed = sum(case_passed(m, rows, allow_new) for m in measured)
    lines = [f"# Regression suite {md_text(suite_name)}: {passed}/{len(measured)} cases pass", ""]
    for m in measured:
        mark = "pass" if case_passed(m, rows, allow_new) else "**FAIL**"
        lines += [
            f"## {md_text(m.case.name)} ({m.case.kind}) — {mark}",
            "",
            f"{m.reused} evaluations reused from the cache, {m.recomputed} recomputed, "
            f"{m.wall_time:.1f} s.",
            "",
            "| quantity | baseline | value | change | tolerance | status |",
            "|---|---|---|---|---|---|",
        ]
        for r in (r for r in rows if r.case == m.case.name):
            change = r.change_percent
            lines.append(
                f"| {md_text(r.key)} | {_fmt(r.baseline)} | {_fmt(r.value)} | "
                f"{'—' if change is None else f'{change:+.3f} %'} | {md_text(r.tolerance)} | "
                f"{r.status} |"
            )
        for err in m.errors:
            lines.append(f"\nerror: {md_text(err)}")
        lines.append("")
    return "\n".join(lines)


def baseline_diff(old: dict[str, dict[str, float]], new: dict[str, dict[str, float]]) -> str:
    """What `--update` changes, one line per quantity that moved, appeared or went."""
    out = []
    for case in sorted(set(old) | set(new)):
        a, b = old.get(case, {}), new.get(case, {})
        for key in sorted(set(a) | set(b)):
            if key not in a:
                out.append(f"+ {case} {key} = {b[key]:.6g}")
            elif key not in b:
                out.append(f"- {case} {key} (was {a[key]:.6g})")
            elif a[key] != b[key]:
                out.append(f"~ {case} {key}: {a[key]:.6g} -> {b[key]:.6g}")
    return "\n".join(out) if out else "baseline unchanged"


def run_summary(
    suite_name: str, measured: Sequence[Measured], rows: Sequence[Row], allow_new: bool
) -> dict[str, Any]:
    """A run as one JSON object: what `hullopt regress --json` prints and `/regressions` keeps."""
    return {
        "suite": suite_name,
        "passed": all(case_passed(m, rows, allow_new) for m in measured),
        "cases": [
            {
                "name": m.case.name,
                "kind": m.case.kind,
                "passed": case_passed(m, rows, allow_new),
                "reused": m.reused,
                "recomputed": m.recomputed,
                "errors": m.errors,
                "wall_time": m.wall_time,
            }
            for m in measured
        ],
        "quantities": [
            {
                "case": r.case,
                "key": r.key,
                "baseline": r.baseline,
                "value": r.value,
                "change_percent": r.change_percent,
                "tolerance": r.tolerance,
                "status": r.status,
            }
            for r in rows
        ],
    }
