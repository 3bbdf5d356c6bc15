# Renders the animated demo head at chosen frames of its lip-sync, side by side, into one PNG
# with Blender's Cycles (CPU), for the README: the head as the animation leaves it at each frame.
# Usage: blender -b --factory-startup --python tools/render_frames.py -- ANIMATED.glb OUT.png \
#        LABEL:FRAME [LABEL:FRAME ...] [--size WxH] [--samples N]
# It prints each frame's shape-key weights as Blender evaluates the imported animation (the lip
# gap they give is checked in tests/formats/demo_head_test.cpp).
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_row  # noqa: E402  (after the path it lives on)

args, options = blender_row.script_args(
    "blender -b --python render_frames.py -- HEAD.glb OUT.png LABEL:FRAME ...", 3)
glb, out = args[0], args[1]
width, height = options["size"] or (1200, 330)
shots = []
for arg in args[2:]:
    label, _, frame = arg.rpartition(":")
    shots.append((label, float(frame)))

head = blender_row.import_head(glb)
# The animation's weights at each shot's frame, read through Blender's own F-curve evaluation
# (the importer puts the glTF animation on the shape keys; glTF time t is scene frame t * fps).
anim = head.data.shape_keys.animation_data
if anim is None or anim.action is None:
    raise SystemExit("render_frames: %s has no shape-key animation" % glb)
curves = {fc.data_path.split('"')[1]: fc for fc in anim.action.fcurves if fc.data_path.startswith("key_blocks")}
poses = []
for label, frame in shots:
    weights = {name: fc.evaluate(frame) for name, fc in curves.items()}
    print("render_frames: %s frame %g weights: %s" % (
        label, frame, ", ".join("%s %.2f" % (k, v) for k, v in sorted(weights.items()) if v > 0.05)))
    poses.append(("%s\nframe %d" % (label, frame), weights))
blender_row.lay_out(head, poses, label_size=0.02)
blender_row.render_row(len(shots), out, width, height, options["samples"])
print("render_frames: wrote", out)
