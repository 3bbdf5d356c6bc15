# Speak U2 for Blender: a panel in the 3D View's sidebar that runs speaku2 on a recording and its
# script and keys the selected mesh's shape keys (docs/blender.md).
bl_info = {
    "name": "Speak U2 Lip Sync",
    "author": "Speak U2",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "3D View > Sidebar > Speak U2",
    "description": "Lip-sync a face mesh's shape keys from a speech recording and its script with speaku2",
    "category": "Animation",
}

import bpy
from bpy.props import StringProperty

from . import binary, operators, panel, props


class SpeakU2Preferences(bpy.types.AddonPreferences):
    bl_idname = __package__

    binary_path: StringProperty(
        name="speaku2 program", subtype='FILE_PATH',
        description="Full path of the speaku2 program; empty: speaku2 on PATH")

    def draw(self, context):
        layout = self.layout
        layout.prop(self, "binary_path")
        try:
            caps = binary.probe(binary.find(self.binary_path))
            layout.label(text="Using %s (speaku2 %s)" % (caps.path, ".".join(map(str, caps.version))), icon='CHECKMARK')
        except binary.BinaryError as e:
            layout.label(text=str(e), icon='ERROR')


CLASSES = (SpeakU2Preferences,) + operators.CLASSES + panel.CLASSES


def register():
    props.register()
    for c in CLASSES:
        bpy.utils.register_class(c)


def unregister():
    operators.unregister_processes()
    for c in reversed(CLASSES):
        bpy.utils.unregister_class(c)
    props.unregister()
