"""Make the worked example of data/README.md ("Bring your own campaign"): 24 events of wheel type A taken from the
SYNTHETIC campaign (data/synthetic/campaign_events.csv) and written as a European spreadsheet exports a table:
semicolon-separated, decimal commas, the columns a user's campaign has (no generator 'mode' column).

Run from the repository root: ``python data/examples/make_examples.py`` (reproduces the file byte for byte).
"""
from __future__ import annotations

import csv
from pathlib import Path

HERE = Path(__file__).resolve().parent
SOURCE = HERE.parent / "synthetic" / "campaign_events.csv"
TARGET = HERE / "own_campaign_semicolon.csv"
COLUMNS = ["event_id", "wheel_type", "diameter [mm]", "wheel_load [kN]", "frequency [Hz]", "speed [km/h]", "site",
           "time"]
PICK = {"(2,C)": 16, "(6,R)": 4, "(7,R)": 4}      # the first events of each generator mode, in file order


def main() -> None:
    lines = [ln for ln in SOURCE.read_text(encoding="utf-8").splitlines() if not ln.startswith("#")]
    rows = list(csv.DictReader(lines))
    taken, left = [], dict(PICK)
    for r in rows:
        if r["wheel_type"] == "A" and left.get(r["mode"], 0) > 0:
            left[r["mode"]] -= 1
            taken.append(r)
    comma = lambda v: v.replace(".", ",")  # noqa: E731 - the decimal mark of the export
    out = ["# SYNTHETIC DATA - worked example of a campaign file of one's own (data/README.md, 'Bring your own "
           "campaign')",
           "# made by data/examples/make_examples.py from data/synthetic/campaign_events.csv (24 events of wheel "
           "type A); not measured",
           "# written as a European spreadsheet exports: ';' between columns, ',' as the decimal mark",
           ";".join(COLUMNS)]
    for r in taken:
        out.append(";".join(comma(r[c]) if c in ("diameter [mm]", "wheel_load [kN]", "frequency [Hz]",
                                                 "speed [km/h]") else r[c] for c in COLUMNS))
    TARGET.write_text("\n".join(out) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
