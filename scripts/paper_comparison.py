"""Print the fidelity summary (the paper beside the reproduction) of a report run as Markdown.

    python scripts/paper_comparison.py out/report/results.json

Table 3's 24 cells are grouped by column and status (with the range of the deviations); every
other quoted number is one row. The rows are `results.json`'s `paper_comparison`, as the report
shows them.
"""

import json
import sys

from rail_mbs.report.paper import (EXPLAINED_ANY, STATUSES, comparison_table_markdown,
                                   status_counts)
from rail_mbs.tables import markdown_table

rows = json.load(open(sys.argv[1] if len(sys.argv) > 1 else "out/report/results.json"))[
    "paper_comparison"]
counts = status_counts(rows)
counts.pop(EXPLAINED_ANY)  # both kinds of explained together: the two are printed
print(", ".join(f"{n} {s}" for s, n in counts.items() if n) + f" ({len(rows)} numbers)\n")
groups = {}
for r in rows:
    if r["item"] == "table3":
        column = r["quantity"].split(", ", 1)[1]
        groups.setdefault((column, r["status"]), []).append(r)
body = []
for (column, status), rs in sorted(groups.items(), key=lambda kv: (kv[0][0],
                                                                    STATUSES.index(kv[0][1]))):
    key = "deviation_percent" if rs[0]["unit"] == "Hz" else "deviation"
    unit = " %" if rs[0]["unit"] == "Hz" else " points"
    lo, hi = min(r[key] for r in rs), max(r[key] for r in rs)
    body.append([f"Table 3: {column}", ", ".join(r["quantity"].split(",")[0] for r in rs),
                 f"{lo:+.2f} … {hi:+.2f}{unit}", rs[0]["tolerance"], status])
print(markdown_table(["quantity", "modes", "deviation", "tolerance", "status"], body))
print()
print(comparison_table_markdown([r for r in rows if r["item"] != "table3"], with_item=True))
