"""What the result scripts share: reading a run folder's summaries and writing a table.

Imported by mu-sweep.py and paired-success.py (Python 3 standard library only).
"""
import json
import pathlib
import sys


def load_summaries(run_dir):
    """{episode id: summary} of DIR/episodes/*/summary.json; exits naming DIR when none."""
    out = {}
    for f in sorted(pathlib.Path(run_dir).glob("episodes/*/summary.json")):
        with open(f) as fh:
            out[f.parent.name] = json.load(fh)
    if not out:
        sys.exit(f"{run_dir}: no episodes/*/summary.json")
    return out


def emit(lines, out=None):
    """Prints the table's lines and, with `out`, writes them there too."""
    text = "\n".join(lines) + "\n"
    if out:
        pathlib.Path(out).write_text(text)
    sys.stdout.write(text)
