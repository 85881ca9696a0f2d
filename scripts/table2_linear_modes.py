"""Table 2/3 (linear): modal frequencies and damping ratios with and without absorber."""
import sys
from pathlib import Path

from rail_mbs.io import write_text
from rail_mbs.studies.linear import modal_table_markdown

out = Path(sys.argv[1] if len(sys.argv) > 1 else "out/figures")
table = modal_table_markdown()
write_text(out / "table2_linear_modes.md", table)
print(table)
