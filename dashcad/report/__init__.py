"""HTML pages a person reads instead of a manifest: the build report
(``out/<design>/report.html``) and the diff page (``dashcad diff A B --html FILE``).

Each is one self-contained file (three.js, the viewer, the model as GLB, the pictures all
inline) that opens from disk with no network; the same inputs give the same bytes."""

from dashcad.report.build_report import REPORT, Draft, draft_report, finish_report, write_report
from dashcad.report.diff_page import diff_html, write_diff_html

__all__ = ["REPORT", "Draft", "diff_html", "draft_report", "finish_report", "write_diff_html", "write_report"]
