# Renders a row of demo-head visemes into one PNG with Blender's Cycles (CPU), for the README.
# Usage: blender -b --factory-startup --python tools/render_visemes.py -- HEAD.glb OUT.png \
#        [TARGET ...] [--size WxH] [--samples N]
# With no targets: rest, MPB, FV, TH, LTD, OW, AA, IY (the 16-group schema's names).
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_row  # noqa: E402  (after the path it lives on)

args, options = blender_row.script_args(
    "blender -b --python render_visemes.py -- HEAD.glb OUT.png [TARGET...]", 2)
glb, out = args[0], args[1]
targets = args[2:] or ["rest", "MPB", "FV", "TH", "LTD", "OW", "AA", "IY"]
width, height = options["size"] or (1600, 330)

head = blender_row.import_head(glb)
missing = blender_row.missing_keys(head, [t for t in targets if t != "rest"])
if missing:
    raise SystemExit("render_visemes: the head has no shape keys %s; it has %s"
                     % (missing, [b.name for b in head.data.shape_keys.key_blocks]))
blender_row.lay_out(head, [(t, {t: 1.0}) for t in targets])
blender_row.render_row(len(targets), out, width, height, options["samples"])
print("render_visemes: wrote", out)
