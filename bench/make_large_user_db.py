#!/usr/bin/env python3
"""Generates a large user materials database for bench_plan (docs/PERFORMANCE.md, "Plan with a
large user database"): the shipped rows (grainscale materials export --origin shipped), copied
COPIES times, renamed "<name> #<copy>" without aliases (names and aliases must be unique across
the shipped and user rows, docs/materials.md), with Young's modulus and density scaled by
deterministic factors in [0.95, 1.05] (a fixed linear congruential sequence: the same file on
every run). Everything else is kept, so every row is valid by the database's own row validation,
which `grainscale materials import` applies to each row.

Usage: make_large_user_db.py GRAINSCALE_BINARY OUT.db [COPIES = 1000]   (76 shipped rows: 76,000)
"""
import csv
import io
import os
import subprocess
import sys
import tempfile


def main() -> int:
    if len(sys.argv) not in (3, 4):
        print(__doc__.strip().splitlines()[-1], file=sys.stderr)
        return 2
    binary, out = sys.argv[1], sys.argv[2]
    copies = int(sys.argv[3]) if len(sys.argv) == 4 else 1000
    if os.path.exists(out):
        print(f"make_large_user_db: {out} exists; remove it first", file=sys.stderr)
        return 2
    shipped = subprocess.run([binary, "materials", "export", "--format", "csv", "--origin", "shipped"],
                             check=True, capture_output=True, text=True).stdout
    reader = csv.DictReader(io.StringIO(shipped))
    rows = list(reader)
    state = 20010701

    def factor() -> float:  # in [0.95, 1.05], 4 decimals
        nonlocal state
        state = (state * 6364136223846793005 + 1442695040888963407) % 2**64
        return 0.95 + (state >> 33) % 1001 / 10000.0

    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "rows.csv")
        with open(path, "w", newline="", encoding="utf-8") as f:
            writer = csv.DictWriter(f, fieldnames=reader.fieldnames, lineterminator="\n")
            writer.writeheader()
            for copy in range(1, copies + 1):
                for row in rows:
                    r = dict(row)
                    r["name"] = f"{row['name']} #{copy:04d}"
                    r["aliases"] = ""
                    r["youngs_modulus_pa"] = repr(float(row["youngs_modulus_pa"]) * factor())
                    r["density_kg_m3"] = repr(float(row["density_kg_m3"]) * factor())
                    writer.writerow(r)
        subprocess.run([binary, "materials", "--db", out, "import", path], check=True)
    print(f"make_large_user_db: {out}: {copies * len(rows)} user rows")
    return 0


if __name__ == "__main__":
    sys.exit(main())
