"""sacogen: the seeded generator of sacoplan's bundled ISS solar-array instances.

Reusable writers (tests import them to craft deliberately broken inputs)::

    from sacogen.pdf import write_timeline_pdf
    from sacogen.xlsx import write_headers_xlsx
    from sacogen.png import write_table_png

(with ``tools/`` on ``sys.path``; ``tools.sacogen...`` works from the repository root too).
"""

from .model import Event, HeaderRow, ThrusterRow
from .pdf import write_timeline_pdf
from .png import write_table_png
from .xlsx import write_headers_xlsx

__all__ = ["Event", "HeaderRow", "ThrusterRow", "write_headers_xlsx", "write_table_png",
           "write_timeline_pdf"]
