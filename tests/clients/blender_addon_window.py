# Run by blender_addon_window_test.sh in a real Blender window (under Xvfb):
#   blender --factory-startup --enable-event-simulate --python THIS -- SPEAKU2 ZIP HEAD.glb CLIP TAKES OUT.png [DURING.png]
# As a user: installs and enables the add-on, imports the demo head, opens the sidebar on the
# Speak U2 tab (show_speaku2_tab says how), fills the panel and presses "Lip-sync Selected" the way the
# button does (INVOKE: the modal operator with its timer), checks that the run showed progress
# while speaku2 ran and keyed the head when it ended, and saves a screenshot of the 3D View with
# the panel (docs/blender.md's) and, with DURING.png, one of the whole window during the run
# (the status bar's progress). Prints "blender_addon_window: OK" and quits; on a failure it
# prints FAIL lines and quits with exit code 1.
import json
import os
import sys
import time
import traceback

import bpy
import numpy

if not hasattr(numpy, "bool"):  # Blender 3.4's glTF importer on Debian 12's numpy 1.24
    numpy.bool = numpy.bool_

args = sys.argv[sys.argv.index("--") + 1:]
speaku2, zip_path, head_glb, clip, takes, shot = args[:6]
during_shot = args[6] if len(args) > 6 else ""
STEP_SEC = 0.1
TIMEOUT_SEC = 240
state = {"step": 0, "seen": [], "t0": time.monotonic(), "during": False, "errors": []}


def say(text):
    print("blender_addon_window: " + text, flush=True)


def window_and_view():
    win = bpy.context.window_manager.windows[0]
    area = max((a for a in win.screen.areas if a.type == 'VIEW_3D'), key=lambda a: a.width * a.height)
    return win, area, {r.type: r for r in area.regions}


def setup():
    bpy.ops.preferences.addon_install(filepath=zip_path, overwrite=True)
    bpy.ops.preferences.addon_enable(module="speaku2_addon")
    bpy.context.preferences.addons["speaku2_addon"].preferences.binary_path = speaku2
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj, do_unlink=True)
    bpy.ops.import_scene.gltf(filepath=head_glb)
    head = [o for o in bpy.context.scene.objects if o.type == 'MESH' and o.data.shape_keys][0]
    head.select_set(True)
    bpy.context.view_layer.objects.active = head
    scene = bpy.context.scene
    scene.render.fps = 24
    s = scene.speaku2
    s.audio, s.script_mode, s.script_file = clip + ".wav", 'FILE', clip + ".txt"
    s.out_dir = takes
    win, area, regions = window_and_view()
    space = area.spaces.active
    space.show_region_ui = True
    space.shading.type = 'SOLID'
    space.shading.color_type = 'VERTEX'
    with bpy.context.temp_override(window=win, area=area, region=regions['WINDOW']):
        bpy.ops.view3d.view_axis(type='FRONT')
        bpy.ops.view3d.view_selected()
    bpy.ops.speaku2.guess_map()


def show_speaku2_tab():
    """Makes Speak U2 the sidebar's tab on show. Blender 3.4 has no Python access to the active
    tab and simulated clicks do not reach the tabs under Xvfb, so for the picture the sidebar
    holds only Speak U2: the Tool and View tabs' panels are unregistered and the head is
    selected but not active (the Item tab's Transform panel shows only for an active object; the
    add-on keys the selected mesh)."""

    def walk(cls):
        for sub in cls.__subclasses__():
            yield sub
            yield from walk(sub)

    for cls in list(walk(bpy.types.Panel)):
        if (getattr(cls, "bl_space_type", "") == 'VIEW_3D' and getattr(cls, "bl_region_type", "") == 'UI'
                and getattr(cls, "bl_category", "") != "Speak U2" and cls.is_registered):
            bpy.utils.unregister_class(cls)
    bpy.context.view_layer.objects.active = None


def press_lip_sync():
    win, area, regions = window_and_view()
    with bpy.context.temp_override(window=win, area=area, region=regions['UI']):
        result = bpy.ops.speaku2.lip_sync('INVOKE_DEFAULT')
    if 'RUNNING_MODAL' not in result:
        state["errors"].append("Lip-sync Selected did not start a background run: %s" % result)


def screenshot(path, whole_window):
    win, area, regions = window_and_view()
    if whole_window:
        with bpy.context.temp_override(window=win, area=area):
            bpy.ops.screen.screenshot(filepath=path)
    else:
        with bpy.context.temp_override(window=win, area=area, region=regions['WINDOW']):
            bpy.ops.screen.screenshot_area(filepath=path)


def check_result():
    from speaku2_addon import operators
    errors = state["errors"]
    state["seen"] = operators.last_history
    fractions = [f for f, _ in state["seen"]]
    if not any(0.0 < f < 1.0 for f in fractions):
        errors.append("no progress between 0 and 100%% read from speaku2's bar during the run: %s" % state["seen"])
    if operators.current is not None:
        errors.append("the run is still marked as running")
    head = [o for o in bpy.context.selected_objects if o.type == 'MESH'][0]
    take = os.path.join(head.speaku2.take_dir, head.speaku2.take_name + ".keys.json")
    if not os.path.exists(take):
        errors.append("no take written (%s)" % take)
        return
    keys = json.load(open(take))
    action = head.data.shape_keys.animation_data.action
    curves = {fc.data_path for fc in action.fcurves if fc.group and fc.group.name == "Speak U2"}
    keyed = len(keys["targets"]) + len(keys.get("expressions", {}))
    if len(curves) != keyed:
        errors.append("%d Speak U2 curves, keys.json has %d targets and expressions" % (len(curves), keyed))
    say("modal run: progress %s; %d curves keyed"
        % (", ".join("%d%% %s" % (100 * f, st) for f, st in state["seen"]), len(curves)))


def tick():
    try:
        return _tick()
    except Exception:
        traceback.print_exc()
        state["errors"].append("exception in the window script")
        return finish()


def finish():
    for e in state["errors"]:
        say("FAIL: " + e)
    if not state["errors"]:
        say("OK")
    sys.stdout.flush()
    os._exit(1 if state["errors"] else 0)


def _tick():
    step = state["step"]
    state["step"] += 1
    if time.monotonic() - state["t0"] > TIMEOUT_SEC:
        state["errors"].append("timed out after %d s at step %d" % (TIMEOUT_SEC, step))
        return finish()
    if step == 0:
        # A click outside the splash screen (Blender's first start shows it) closes it: here on
        # the status bar, where a click does nothing else.
        win, area, _ = window_and_view()
        for value in ('PRESS', 'RELEASE'):
            win.event_simulate(type='LEFTMOUSE', value=value, x=area.x + 10, y=5)
        return 0.5
    if step == 1:
        setup()
        return 1.0
    if step == 2:
        show_speaku2_tab()
        press_lip_sync()
        return STEP_SEC
    from speaku2_addon import operators
    if operators.current is not None:
        j = operators.current
        if during_shot and not state["during"] and j.fraction >= 0.3:
            state["during"] = True
            screenshot(during_shot, True)
        return STEP_SEC
    if "done" not in state:
        state["done"] = True
        check_result()
        frame = 29 if bpy.context.scene.frame_end > 29 else bpy.context.scene.frame_end // 2
        bpy.context.scene.frame_set(frame)  # the o of "only" in the demo
        return 1.0  # let the window redraw the keyed head and the filled panel
    screenshot(shot, False)
    return finish()


bpy.app.timers.register(tick, first_interval=1.0)
