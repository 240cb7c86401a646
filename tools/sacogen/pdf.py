"""Timeline PDF writer: an ops-product style document with the two ruled tables.

Tables are plain-string cells (no Paragraph wrapping), so every cell is one text line and
pdfplumber's ``page.extract_tables()`` recovers them cell for cell; long tables continue on the
next page with the header row repeated (``repeatRows=1``). ``invariant=1`` removes timestamps
and random IDs so the bytes depend only on the content.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from reportlab.lib import colors
from reportlab.lib.pagesizes import A4, landscape
from reportlab.lib.styles import getSampleStyleSheet
from reportlab.lib.units import mm
from reportlab.pdfbase.pdfmetrics import stringWidth
from reportlab.platypus import Paragraph, SimpleDocTemplate, Spacer, Table, TableStyle

from .model import Event, ThrusterRow, fmt_time

EVENT_HEADER: tuple[str, ...] = (
    "#", "Start-Stop (GMT)", "Event", "Solar Beta", "YPR", "Attitude Name /Reference frame",
    "Contingency", "SARJ turn rate",
)
THRUSTER_HEADER: tuple[str, ...] = ("#", "Start-Stop (GMT)", "Attitude", "Thruster",
                                    "Spacecraft", "Port")
FONT, FONT_BOLD, FONT_SIZE = "Helvetica", "Helvetica-Bold", 8.5


@dataclass(frozen=True)
class TimelineStyle:
    """Spelling variants a real product might use (all read by the parsers, docs/formats.md)."""

    short_hour: bool = False  # 171/5:00 rather than 171/05:00
    attitude_sep: str = "/"  # "XVV/LVLH", or " /" (spec Figure 2), " / "
    spacecraft_alias: dict[str, str] | None = None  # e.g. {"Progress": "Prog"}


DEFAULT_STYLE = TimelineStyle()


def event_cells(i: int, e: Event, style: TimelineStyle = DEFAULT_STYLE) -> list[str]:
    """The eight cells of event row ``i`` (1-based)."""
    t = lambda m: fmt_time(m, short_hour=style.short_hour)  # noqa: E731
    when = t(e.start) if e.stop is None else f"{t(e.start)} {t(e.stop)}"
    return [
        str(i), when, e.full_name, str(e.beta), f"{e.yaw:.1f} {e.pitch:.1f} {e.roll:.1f}",
        f"{e.attitude}{style.attitude_sep}{e.frame}", "Y" if e.contingency else "N",
        str(e.sarj_rate),
    ]


def thruster_cells(i: int, r: ThrusterRow, style: TimelineStyle = DEFAULT_STYLE) -> list[str]:
    """The six cells of thruster row ``i`` (1-based)."""
    t = lambda m: fmt_time(m, short_hour=style.short_hour)  # noqa: E731
    when = t(r.start) if r.stop is None else f"{t(r.start)} {t(r.stop)}"
    alias = style.spacecraft_alias or {}
    sc = alias.get(r.spacecraft, r.spacecraft) if r.spacecraft else "N/A"
    return [str(i), when, r.axis, r.thruster, sc, r.port or "N/A"]


def _table(header: Sequence[str], rows: list[list[str]]) -> Table:
    data = [list(header)] + rows
    widths = []
    for j in range(len(header)):
        w = max(stringWidth(str(row[j]) if j < len(row) else "", FONT_BOLD if k == 0 else FONT,
                            FONT_SIZE) for k, row in enumerate(data))
        widths.append(w + 12)
    tab = Table(data, colWidths=widths, repeatRows=1, hAlign="LEFT")
    tab.setStyle(TableStyle([
        ("FONT", (0, 0), (-1, -1), FONT, FONT_SIZE),
        ("FONT", (0, 0), (-1, 0), FONT_BOLD, FONT_SIZE),
        ("BACKGROUND", (0, 0), (-1, 0), colors.HexColor("#D9E1F2")),
        ("GRID", (0, 0), (-1, -1), 0.5, colors.black),
        ("VALIGN", (0, 0), (-1, -1), "MIDDLE"),
        ("TOPPADDING", (0, 0), (-1, -1), 2),
        ("BOTTOMPADDING", (0, 0), (-1, -1), 3),
    ]))
    return tab


def write_timeline_pdf(
    path: str | Path,
    events: Sequence[Event | Sequence[str]],
    thrusters: Sequence[ThrusterRow | Sequence[str]],
    title: str = "ISS Solar Array Planning - Input Timelines",
    *,
    instance: str | None = None,
    note: str | None = None,
    style: TimelineStyle = DEFAULT_STYLE,
    event_header: Sequence[str] = EVENT_HEADER,
    thruster_header: Sequence[str] = THRUSTER_HEADER,
) -> None:
    """Write ``timeline.pdf``: title block, event timeline table, thruster table.

    Rows may be ``Event`` / ``ThrusterRow`` objects or ready-made string cells (written
    verbatim, so tests can craft malformed rows); headers can be overridden for the same reason.
    """
    ev_rows = [event_cells(i, e, style) if isinstance(e, Event) else [str(c) for c in e]
               for i, e in enumerate(events, 1)]
    th_rows = [thruster_cells(i, r, style) if isinstance(r, ThrusterRow) else [str(c) for c in r]
               for i, r in enumerate(thrusters, 1)]
    styles = getSampleStyleSheet()
    story: list = [Paragraph(title, styles["Title"])]
    if instance:
        story.append(Paragraph(f"Instance: <b>{instance}</b>", styles["Normal"]))
    if note:
        story.append(Paragraph(note, styles["Normal"]))
    story += [Spacer(1, 4 * mm), Paragraph("Event Timeline", styles["Heading2"]),
              _table(event_header, ev_rows), Spacer(1, 6 * mm),
              Paragraph("Thruster Configuration Timeline", styles["Heading2"]),
              _table(thruster_header, th_rows)]
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    doc = SimpleDocTemplate(
        str(path), pagesize=landscape(A4), invariant=1, title=title,
        author="sacoplan tools/generate_instances.py", subject=instance or "",
        creator="sacoplan", leftMargin=15 * mm, rightMargin=15 * mm, topMargin=15 * mm,
        bottomMargin=15 * mm,
    )
    doc.build(story)
