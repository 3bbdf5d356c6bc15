# The sidebar panel (3D View > Sidebar > Speak U2), laid out like the thesis' window: the
# recording and script, the map, the keyframing options, one button.
import os
import textwrap

import bpy

from . import binary, operators, run


class SPEAKU2_UL_map(bpy.types.UIList):
    """One row per viseme group (or ARKit blendshape): the group, and the shape key that plays it."""

    def draw_item(self, context, layout, data, item, icon, active_data, active_propname, index):
        obj = run.selected_mesh(context)
        key = obj.data.shape_keys if obj is not None else None
        row = layout.split(factor=0.35)
        row.label(text=item.channel)
        if key is not None:
            row.prop_search(item, "shape_key", key, "key_blocks", text="")
        else:
            row.prop(item, "shape_key", text="")


def _wrapped(layout, text, icon, region_width):
    """A long line as several labels that fit the sidebar (labels do not wrap)."""
    chars = max(20, int(region_width / 8))
    for i, line in enumerate(textwrap.wrap(text, chars)):
        layout.label(text=line, icon=icon if i == 0 else 'BLANK1')


def _draw_options(layout, settings, fps):
    """The speaku2 options (binary.SYNC_OPTIONS), in its order; a new option shows up here too."""
    col = layout.column(align=True)
    for option in binary.SYNC_OPTIONS:
        if option.prop == "strategy":
            col.row().prop(settings, "strategy", expand=True)
        elif option.prop == "dominance":
            row = col.row(align=True)
            row.prop(settings, "use_dominance", text="")
            sub = row.row(align=True)
            sub.active = settings.use_dominance
            sub.prop(settings, "dominance")
        elif option.when is None or option.when(settings):
            col.prop(settings, option.prop)
    col.label(text="Frame rate: %g fps (the scene's)" % fps)


class SPEAKU2_PT_panel(bpy.types.Panel):
    bl_label = "Speak U2 Lip Sync"
    bl_idname = "SPEAKU2_PT_panel"
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "Speak U2"

    def draw(self, context):
        layout = self.layout
        settings = context.scene.speaku2
        obj = run.selected_mesh(context)

        box = layout.box()
        box.label(text="Recording")
        box.prop(settings, "audio", text="")
        row = box.row()
        row.label(text="Script")
        row.prop(settings, "script_mode", expand=True)
        box.prop(settings, "script_file" if settings.script_mode == 'FILE' else "script_text", text="")

        box = layout.box()
        if obj is None or obj.data.shape_keys is None:
            box.label(text="Select the face mesh (with shape keys)", icon='INFO')
        else:
            s = obj.speaku2
            row = box.row()
            shown = {'NONE': "not guessed", 'ARKIT': "ARKit"}.get(s.mode, s.schema)
            row.label(text="Map: " + shown)
            row.operator("speaku2.guess_map", text="Guess", icon='VIEWZOOM')
            if s.note:
                found = any(r.shape_key for r in s.rows)
                _wrapped(box, s.note, 'INFO' if found else 'ERROR', context.region.width)
            box.template_list("SPEAKU2_UL_map", "", s, "rows", s, "rows_index", rows=6)

        _draw_options(layout.box(), settings, context.scene.render.fps / context.scene.render.fps_base)
        layout.label(text="Output folder")
        layout.prop(settings, "out_dir", text="")

        if operators.current is not None:
            j = operators.current
            row = layout.row(align=True)
            row.label(text="%s: %d%%" % (j.stage, int(j.fraction * 100)), icon='SORTTIME')
            row.operator("speaku2.cancel", icon='CANCEL')
        else:
            layout.operator("speaku2.lip_sync", text="Lip-sync Selected", icon='PLAY_SOUND')
        col = layout.column(align=True)
        col.operator("speaku2.import_corrections", icon='IMPORT')
        col.operator("speaku2.open_editor", icon='URL')
        if obj is not None and obj.speaku2.take_dir:
            _wrapped(layout, "Take: %s.*" % os.path.join(obj.speaku2.take_dir, obj.speaku2.take_name),
                     'FILE_FOLDER', context.region.width)


CLASSES = (SPEAKU2_UL_map, SPEAKU2_PT_panel)
