# The panel's buttons: Guess, Lip-sync selected (speaku2 in the background, progress in the
# status bar, Esc or Cancel stops it), Import corrections, Open in editor.
import os
import re
import subprocess

import bpy
from bpy.props import StringProperty

from . import binary, job as jobs, run

# The run in progress (one at a time), for the Cancel button and the panel.
current = None
# The progress of the last run that ended, (fraction, stage) as speaku2 reported it.
last_history = []
# The browser editor's process, stopped when the add-on is disabled.
editor_process = None
TIMER_SEC = 0.1


def _status_text(j):
    filled = int(j.fraction * 20)
    return "Speak U2: %s  [%s%s] %d%%  %.0f s  (Esc or Cancel to stop)" % (
        j.stage, "#" * filled, "." * (20 - filled), int(j.fraction * 100), j.elapsed())


class SPEAKU2_OT_guess_map(bpy.types.Operator):
    bl_idname = "speaku2.guess_map"
    bl_label = "Guess from Names"
    bl_description = "Fill the map list from the shape keys' names (the demo head's, ARKit's, the thesis' viseme1...)"
    bl_options = {'REGISTER', 'UNDO'}

    def execute(self, context):
        try:
            obj = run.face_mesh(context)
        except run.RunError as e:
            self.report({'ERROR'}, str(e))
            return {'CANCELLED'}
        g = run.apply_guess(obj)
        found = any(key for _, key in g.rows)
        self.report({'INFO'} if found else {'WARNING'}, "Speak U2: mesh %r: %s" % (obj.name, g.note))
        return {'FINISHED'}


class SPEAKU2_OT_lip_sync(bpy.types.Operator):
    bl_idname = "speaku2.lip_sync"
    bl_label = "Lip-sync Selected"
    bl_description = ("Run speaku2 on the recording and script and key the selected mesh's shape "
                      "keys (replacing its earlier Speak U2 curves); adds the sound and sets the frame range")
    bl_options = {'REGISTER', 'UNDO'}

    corrections: StringProperty(name="Corrections", subtype='FILE_PATH',
                                description="A corrected TextGrid, labels or chart for sync --corrections")

    def _prepare(self, context):
        global current
        if current is not None:
            raise run.RunError("Speak U2 is already running; wait for it or press Cancel")
        plan = run.prepare(context, self.corrections)
        return plan, jobs.Job(plan.command)

    def _finish(self, context, plan, j):
        if j.cancelled:
            self.report({'WARNING'}, "Speak U2: cancelled; the mesh is unchanged")
            return {'CANCELLED'}
        if j.returncode != 0:
            self.report({'ERROR'}, run.failure_message(j))
            return {'CANCELLED'}
        try:
            self.report({'INFO'}, run.finish(context, plan, j))
        except (run.RunError, ValueError, OSError) as e:
            self.report({'ERROR'}, "Speak U2: %s" % e)
            return {'CANCELLED'}
        return {'FINISHED'}

    def execute(self, context):
        """Runs speaku2 and waits (scripts, tests, and Blender without a window)."""
        try:
            plan, j = self._prepare(context)
        except (run.RunError, binary.BinaryError, ValueError) as e:
            self.report({'ERROR'}, "Speak U2: %s" % e)
            return {'CANCELLED'}
        j.wait()
        return self._finish(context, plan, j)

    def invoke(self, context, event):
        global current
        if context.window is None:
            return self.execute(context)
        try:
            self._plan, j = self._prepare(context)
        except (run.RunError, binary.BinaryError, ValueError) as e:
            self.report({'ERROR'}, "Speak U2: %s" % e)
            return {'CANCELLED'}
        current = j
        wm = context.window_manager
        self._timer = wm.event_timer_add(TIMER_SEC, window=context.window)
        wm.progress_begin(0, 100)
        wm.modal_handler_add(self)
        context.workspace.status_text_set(_status_text(j))
        return {'RUNNING_MODAL'}

    def modal(self, context, event):
        j = current
        if event.type == 'ESC' and event.value == 'PRESS':
            j.cancel()
        elif event.type != 'TIMER':
            return {'PASS_THROUGH'}
        if j.poll() is None:
            context.window_manager.progress_update(int(j.fraction * 100))
            context.workspace.status_text_set(_status_text(j))
            for area in context.screen.areas:
                if area.type == 'VIEW_3D':
                    area.tag_redraw()
            return {'PASS_THROUGH'}
        self._end(context)
        return self._finish(context, self._plan, j)

    def _end(self, context):
        global current, last_history
        last_history = list(current.history)
        wm = context.window_manager
        wm.event_timer_remove(self._timer)
        wm.progress_end()
        context.workspace.status_text_set(None)
        current = None
        for area in context.screen.areas:
            area.tag_redraw()


class SPEAKU2_OT_cancel(bpy.types.Operator):
    bl_idname = "speaku2.cancel"
    bl_label = "Cancel"
    bl_description = "Stop the running speaku2 (its files are left as before the run)"

    @classmethod
    def poll(cls, context):
        return current is not None

    def execute(self, context):
        current.cancel()
        return {'FINISHED'}


class SPEAKU2_OT_import_corrections(bpy.types.Operator):
    bl_idname = "speaku2.import_corrections"
    bl_label = "Import Corrections..."
    bl_description = ("Re-sync with a corrected TextGrid (Praat), labels file (Audacity) or chart: "
                      "the corrected words keep their times, the rest is re-aligned")
    bl_options = {'REGISTER', 'UNDO'}

    filepath: StringProperty(subtype='FILE_PATH')
    filter_glob: StringProperty(default="*.TextGrid;*.textgrid;*.txt;*.tsv;*.json", options={'HIDDEN'})

    def invoke(self, context, event):
        obj = run.selected_mesh(context)
        take = obj.speaku2.take_dir if obj is not None else ""
        if take and not self.filepath:
            self.filepath = os.path.join(take, "")
        context.window_manager.fileselect_add(self)
        return {'RUNNING_MODAL'}

    def execute(self, context):
        how = 'INVOKE_DEFAULT' if context.window is not None and not bpy.app.background else 'EXEC_DEFAULT'
        return bpy.ops.speaku2.lip_sync(how, corrections=self.filepath)


def editor_unavailable(context):
    """Why the editor button is disabled, or '' when the binary has `speaku2 edit`."""
    try:
        caps = run.binary_caps(context)
    except binary.BinaryError as e:
        return str(e)
    if not caps.has_command("edit"):
        return ("this speaku2 (%s) has no `edit` command (the browser editor); install a newer "
                "speaku2 to use it" % ".".join(map(str, caps.version)))
    return ""


class SPEAKU2_OT_open_editor(bpy.types.Operator):
    bl_idname = "speaku2.open_editor"
    bl_label = "Open in Editor"
    bl_description = "Open this take in speaku2's browser editor (waveform, word and phone tiers, 3D preview)"

    @classmethod
    def poll(cls, context):
        why = editor_unavailable(context)
        if why:
            cls.poll_message_set(why)
        return not why

    def execute(self, context):
        global editor_process
        settings = context.scene.speaku2
        command = [run.binary_caps(context).path, "edit", bpy.path.abspath(settings.audio)]
        command += (["--script", bpy.path.abspath(settings.script_file)] if settings.script_mode == 'FILE'
                    else ["--script-text", settings.script_text])
        command += ["-o", run.output_dir(settings)]
        if editor_process is not None and editor_process.poll() is None:
            editor_process.terminate()
        editor_process = subprocess.Popen(command, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                                          stderr=subprocess.STDOUT)
        os.set_blocking(editor_process.stdout.fileno(), False)
        # The editor prints its URL (with its token) when it is serving; open it then.
        # Its later output is read and dropped, so a full pipe never stops it.
        proc, seen = editor_process, {"text": b"", "opened": False}

        def open_when_ready():
            try:
                data = os.read(proc.stdout.fileno(), 65536)
            except (BlockingIOError, ValueError, OSError):
                data = b""
            if not seen["opened"]:
                seen["text"] += data
                m = re.search(r"https?://\S+", seen["text"].decode("utf-8", "replace"))
                if m:
                    seen["opened"] = True
                    bpy.ops.wm.url_open(url=m.group(0))
            if proc.poll() is not None:
                return None
            return 1.0 if seen["opened"] else 0.2

        bpy.app.timers.register(open_when_ready, first_interval=0.2)
        self.report({'INFO'}, "Speak U2: starting the editor: " + " ".join(command))
        return {'FINISHED'}


CLASSES = (SPEAKU2_OT_guess_map, SPEAKU2_OT_lip_sync, SPEAKU2_OT_cancel, SPEAKU2_OT_import_corrections,
           SPEAKU2_OT_open_editor)


def unregister_processes():
    if current is not None:
        current.cancel()
    if editor_process is not None and editor_process.poll() is None:
        editor_process.terminate()
