"""The reproduction report: what a run is (settings), its items (items, registry), their
context, the provenance, the rendering (render) and the run loop (run).

Every public name of these modules is importable from here; a module is imported on first use
of one of its names (importing the package costs nothing).
"""

from __future__ import annotations

from ..lazy import lazy_exports

#: Public name -> the module of this package that defines it.
_HOME = {
    # context
    "ItemOutput": "context",
    "Item": "context",
    "ItemOutcome": "context",
    "ItemSkipped": "context",
    "ReportContext": "context",
    "paper_rows": "context",
    "fmt": "context",
    # labels
    "readable_label": "labels",
    "readable_value": "labels",
    "readable_pair": "labels",
    "readable_range": "labels",
    # page
    "render_html": "page",
    "markdown_to_html": "page",
    # paper
    "AGREES": "paper",
    "EXPLAINED": "paper",
    "AGREES_ONE_ROUTE": "paper",
    "EXPLAINED_BY_FIT": "paper",
    "EXPLAINED_ANY": "paper",
    "HEADLINE_KEYS": "paper",
    "headline_rows": "paper",
    "grid_tolerance": "paper",
    "OPEN": "paper",
    "STATUSES": "paper",
    "Tolerance": "paper",
    "TOLERANCES": "paper",
    "load_reference": "paper",
    "vehicle_digest": "paper",
    "is_paper_vehicle": "paper",
    "sperling_routes": "paper",
    "peak_reduction_routes": "paper",
    "fit_primary_damping": "paper",
    "compare": "paper",
    "status_counts": "paper",
    "comparison_table_markdown": "paper",
    "table3_markdown": "paper",
    "modes_json": "paper",
    "PAPER_VEHICLE": "paper",
    # provenance
    "package_versions": "provenance",
    "git_state": "provenance",
    "run_provenance": "provenance",
    # registry
    "ITEMS": "registry",
    # render
    "Report": "render",
    "clean": "render",
    "status_cell": "render",
    "report_blocks": "render",
    "render_markdown": "render",
    "render_report_html": "render",
    "headline_blocks": "render",
    "key_number_rows": "render",
    "provenance_blocks": "render",
    # run
    "reproduce": "run",
    "select_items": "run",
    "run_item": "run",
    "missing_module": "run",
    "earlier_report_files": "run",
    # settings
    "PAPER_ITEMS": "settings",
    "Settings": "settings",
    "FULL": "settings",
    "QUICK": "settings",
    "REPORT_DPI": "settings",
}

__all__ = sorted(_HOME)

__getattr__, __dir__ = lazy_exports(__name__, _HOME)
