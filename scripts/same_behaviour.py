#!/usr/bin/env python3
"""Is the controller's behaviour unchanged by a structural change?

    python3 scripts/same_behaviour.py record DIR [--sensed]
    python3 scripts/same_behaviour.py compare OLD NEW

`record` runs, with the release binary of this tree (`cargo build --release`
first; or the binary `$SNAKECROSS` names), every scenario under scenarios/ (log.csv, summary.txt), the family
sweeps `paper`, `n7` (seed 1 each, as in their files) and, with `--sensed`,
`paper_sensed` (about 20 minutes on two cores), and `snakecross faults`
(the fault table), into DIR.

`compare` says whether NEW behaves as OLD did:
- a sweep's `sweep.csv` and the fault table must be byte-identical;
- a scenario's `log.csv` must hold every column OLD's has, each cell
  byte-identical. Columns NEW adds (a record of which rules acted, say)
  are listed, not judged: they are new output, not a change of behaviour.
  `COLUMN_NOW` names old columns that a change split into several: the old
  cell must equal what its function computes from the new row.
- a scenario's `summary.txt` must be byte-identical.

To check a change: record the commit before it (`git worktree add`, build,
record), record the change, compare. Exit 1 on any difference.
"""

import csv
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
FAMILIES = ["paper", "n7"]


def as_bool(cell):
    return cell == "1"


def cell(flag):
    return "1" if flag else "0"


# An old column that is now computed from several new ones: old name ->
# function of the new row giving the old cell. `head_floor` used to flag the
# head floor of the head adaptive motion and the overhang floor of the
# approach alike; the rule record keeps them apart.
COLUMN_NOW = {
    "head_floor": lambda row: None
    if row.get("rule_head_floor") is None
    else cell(as_bool(row["rule_head_floor"]) or as_bool(row["rule_overhang_floor"])),
    "landing_row": lambda row: row.get("rule_landing_row"),
    "corner_floor": lambda row: row.get("rule_corner_floor"),
}


def run(args, out):
    exe = os.environ.get("SNAKECROSS", ROOT / "target" / "release" / "snakecross")
    result = subprocess.run(
        [str(exe), *args], cwd=ROOT, capture_output=True, text=True
    )
    out.write_text(result.stdout)
    return result.returncode


def record(directory, sensed):
    directory = Path(directory).resolve()
    for scenario in sorted((ROOT / "scenarios").glob("*.toml")):
        out = directory / "scenarios" / scenario.stem
        out.mkdir(parents=True, exist_ok=True)
        code = run(
            ["run", str(scenario), "--out", str(out), "--report-only"],
            out / "stdout.txt",
        )
        print(f"scenario {scenario.stem}: exit {code}")
    for family in FAMILIES + (["paper_sensed"] if sensed else []):
        out = directory / "families" / family
        out.mkdir(parents=True, exist_ok=True)
        code = run(
            ["sweep", f"families/{family}.toml", "--out", str(out)],
            out / "stdout.txt",
        )
        print(f"family {family}: exit {code}")
    directory.mkdir(parents=True, exist_ok=True)
    code = run(["faults"], directory / "faults.txt")
    print(f"faults: exit {code}")


def compare_logs(old, new):
    """Differences between two log.csv files (old columns only)."""
    with open(old, newline="") as f:
        old_rows = list(csv.DictReader(f))
    with open(new, newline="") as f:
        reader = csv.DictReader(f)
        new_columns = reader.fieldnames or []
        new_rows = list(reader)
    problems = []
    if len(old_rows) != len(new_rows):
        problems.append(f"{len(old_rows)} rows before, {len(new_rows)} now")
    old_columns = list(old_rows[0].keys()) if old_rows else []
    added = [c for c in new_columns if c not in old_columns]
    for i, (a, b) in enumerate(zip(old_rows, new_rows)):
        for column in old_columns:
            now = COLUMN_NOW[column](b) if column in COLUMN_NOW else None
            if now is None:
                now = b.get(column)
            if now != a[column]:
                problems.append(
                    f"row {i + 2}, column {column}: {a[column]!r} before, {now!r} now"
                )
                if len(problems) > 5:
                    return problems, added
    return problems, added


def compare(old, new):
    old, new = Path(old), Path(new)
    failed = False
    for log in sorted(old.glob("scenarios/*/log.csv")):
        name = log.parent.name
        problems, added = compare_logs(log, new / "scenarios" / name / "log.csv")
        summary_same = (log.parent / "summary.txt").read_bytes() == (
            new / "scenarios" / name / "summary.txt"
        ).read_bytes()
        if not summary_same:
            problems.append("summary.txt differs")
        state = "same" if not problems else "DIFFERENT"
        extra = f" (new columns: {', '.join(added)})" if added else ""
        print(f"scenario {name}: {state}{extra}")
        for p in problems:
            print(f"    {p}")
        failed |= bool(problems)
    for table in sorted(old.glob("families/*/sweep.csv")):
        name = table.parent.name
        other = new / "families" / name / "sweep.csv"
        same = other.exists() and table.read_bytes() == other.read_bytes()
        print(f"family {name}: {'same' if same else 'DIFFERENT'}")
        failed |= not same
    same = (new / "faults.txt").exists() and (
        (old / "faults.txt").read_bytes() == (new / "faults.txt").read_bytes()
    )
    print(f"fault table: {'same' if same else 'DIFFERENT'}")
    failed |= not same
    print("behaviour unchanged" if not failed else "behaviour CHANGED")
    return 1 if failed else 0


def main(argv):
    if argv in (["-h"], ["--help"]):
        print(__doc__)
        return 0
    if len(argv) >= 2 and argv[0] == "record" and set(argv[2:]) <= {"--sensed"}:
        record(argv[1], "--sensed" in argv[2:])
        return 0
    if len(argv) == 3 and argv[0] == "compare":
        return compare(argv[1], argv[2])
    print(__doc__, file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
