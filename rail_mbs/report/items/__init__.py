"""The report's items, one module per part of the study; each item is ``f(ctx, out) -> None``
(:class:`rail_mbs.report.context.ReportContext`, :class:`rail_mbs.report.context.ItemOutput`).
The list and order of items is :data:`rail_mbs.report.registry.ITEMS`.
"""
