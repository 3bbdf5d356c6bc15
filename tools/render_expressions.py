# Renders the demo head's expressions in a row into one PNG with Blender's Cycles (CPU), for the
# README: each pose a set of shape-key weights from a table.
# Usage: blender -b --factory-startup --python tools/render_expressions.py -- HEAD.glb OUT.png \
#        [LABEL ...] [--poses FILE.tsv] [--emotions DIR] [--columns N] [--size WxH] [--samples N]
# --poses (default tools/expression_poses.tsv): rows label<TAB>target=weight ...; with no LABELs
# every row is rendered in file order. --emotions (default core/data/emotions/ when it exists):
# a row whose label is the name of an emotion file there (happy.tsv) takes its weights from that
# file, whose lines are `target<TAB>weight` or `target=weight` pairs ('#' comments).
# --columns: heads per row (default 4: two rows for the seven poses, large enough to read).
import os
import sys

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, here)
import blender_row  # noqa: E402  (after the path it lives on)


def pairs(text, source):
    """target -> weight from `target=weight` pairs or `target<TAB>weight` lines."""
    weights = {}
    for n, line in enumerate(text.splitlines(), 1):
        line = line.split("#", 1)[0].strip()
        if not line or line.startswith("@"):  # an emotion file's settings (@aliases ...)
            continue
        fields = line.split()
        if all("=" in f for f in fields):
            items = fields
        elif len(fields) == 2:
            items = ["=".join(fields)]
        else:
            raise SystemExit("render_expressions: %s: line %d: expected target=weight pairs or "
                             "target<TAB>weight, got %r" % (source, n, line))
        for item in items:
            name, _, value = item.partition("=")
            try:
                weights[name] = float(value)
            except ValueError:
                raise SystemExit("render_expressions: %s: line %d: weight %r of %s is not a number"
                                 % (source, n, value, name))
    return weights


def read_poses(path):
    rows = []
    with open(path, encoding="utf-8") as f:
        for n, line in enumerate(f, 1):
            line = line.split("#", 1)[0].rstrip()
            if not line.strip():
                continue
            label, _, rest = line.partition("\t")
            rows.append((label.strip(), pairs(rest, "%s: line %d" % (path, n))))
    return rows


args, options = blender_row.script_args(
    "blender -b --python render_expressions.py -- HEAD.glb OUT.png [LABEL...] [--poses TSV] [--emotions DIR]", 2)
poses_path = os.path.join(here, "expression_poses.tsv")
emotions_dir = os.path.join(here, "..", "core", "data", "emotions")
labels = []
columns = 4
i = 2
while i < len(args):
    if args[i] == "--columns":
        columns = int(args[i + 1])
        i += 2
    elif args[i] == "--poses":
        poses_path = args[i + 1]
        i += 2
    elif args[i] == "--emotions":
        emotions_dir = args[i + 1]
        i += 2
    else:
        labels.append(args[i])
        i += 1
glb, out = args[0], args[1]
rows = read_poses(poses_path)
if os.path.isdir(emotions_dir):
    for k, (label, _) in enumerate(rows):
        for name in os.listdir(emotions_dir):
            if os.path.splitext(name)[0].lower() == label.lower():
                path = os.path.join(emotions_dir, name)
                rows[k] = (label, pairs(open(path, encoding="utf-8").read(), path))
                print("render_expressions: %s from %s" % (label, path))
if labels:
    by_label = dict(rows)
    unknown = [l for l in labels if l not in by_label]
    if unknown:
        raise SystemExit("render_expressions: no pose %s in %s; it has %s"
                         % (unknown, poses_path, [l for l, _ in rows]))
    rows = [(l, by_label[l]) for l in labels]
columns = min(columns, len(rows))
row_count = (len(rows) + columns - 1) // columns
width, height = options["size"] or (
    1200, round(1200 * (row_count * blender_row.ROW_SPACING + 0.02) / (columns * blender_row.SPACING * 1.02)))

head = blender_row.import_head(glb)
missing = blender_row.missing_keys(head, sorted({t for _, w in rows for t in w}))
if missing:
    raise SystemExit("render_expressions: the head has no shape keys %s; it has %s"
                     % (missing, [b.name for b in head.data.shape_keys.key_blocks]))
for label, weights in rows:
    print("render_expressions: %s: %s" % (label, ", ".join("%s %.2f" % kv for kv in sorted(weights.items()))))
blender_row.lay_out(head, rows, columns=columns)
blender_row.render_row(columns, out, width, height, options["samples"])
print("render_expressions: wrote", out)
