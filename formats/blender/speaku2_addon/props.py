# The panel's settings: the take (recording, script, options) on the scene, the map on the mesh.
import bpy
from bpy.props import (BoolProperty, CollectionProperty, EnumProperty, FloatProperty, IntProperty,
                       StringProperty)

from . import mapping


class MapRow(bpy.types.PropertyGroup):
    channel: StringProperty(name="Group", description="Viseme group (or ARKit blendshape) speaku2 keys")
    shape_key: StringProperty(name="Shape key", description="The mesh's shape key that plays it; "
                              "empty: not keyed")


class ObjectSettings(bpy.types.PropertyGroup):
    mode: EnumProperty(
        name="Rig", default='NONE',
        items=[('NONE', "Not guessed", "Press Guess to read the map from the shape keys' names"),
               ('VISEME', "Viseme shapes", "One shape key per viseme group of a schema"),
               ('ARKIT', "ARKit blendshapes", "Shape keys named after ARKit's 52 blendshapes "
                         "(jawOpen, mouthFunnel ...), keyed from speaku2's ARKit weights")])
    schema: StringProperty(name="Schema", description="speaku2's viseme schema the map follows")
    note: StringProperty(name="Guess", description="What the guess found")
    rows: CollectionProperty(type=MapRow)
    rows_index: IntProperty()
    take_dir: StringProperty(name="Take folder", subtype='DIR_PATH',
                             description="Where the last run's files are (keys, TextGrid, labels)")
    take_name: StringProperty(name="Take", description="NAME of the last run's files")
    last_command: StringProperty(name="Command", description="The last speaku2 command run (JSON list)")


class SceneSettings(bpy.types.PropertyGroup):
    audio: StringProperty(name="Recording", subtype='FILE_PATH',
                          description="The speech recording (WAV, FLAC, OGG; any rate)")
    script_mode: EnumProperty(name="Script", default='FILE',
                              items=[('FILE', "File", "The script in a text file"),
                                     ('TEXT', "Text", "The words typed here")])
    script_file: StringProperty(name="Script file", subtype='FILE_PATH',
                                description="The words spoken in the recording, as a text file")
    script_text: StringProperty(name="Words", description="The words spoken in the recording")
    strategy: EnumProperty(
        name="Strategy", default='natural',
        items=[('natural', "Natural", "Coarticulated motion from the aligned phones: shapes blend "
                "and anticipate, lips close on every p, b, m"),
               ('classic', "Classic", "The 2002 thesis' algorithm: each word's phonemes spread "
                "evenly over its frames")])
    use_dominance: BoolProperty(name="Dominance", default=False,
                                description="Set the peak weight of the visemes (else the strategy's "
                                "default: 1.0 natural, 0.6 classic)")
    dominance: FloatProperty(name="Dominance", default=0.6, min=0.0, max=1.0,
                             description="Peak weight in [0, 1] of a word's visemes")
    lead_ms: FloatProperty(name="Lead (ms)", default=0.0, min=0.0, max=200.0,
                           description="Natural: mouth shapes ahead of the sound by this many ms")
    emotion: EnumProperty(
        name="Emotion", default='script',
        description="The expression of the whole line (brows, eyes, cheeks, mouth corners); "
        "words the script tags with {happy} ... {neutral} keep their own",
        items=[('script', "From the script", "Only the script's {emotion} markup (else neutral)")] +
              [(e, e.capitalize(), "Every word the script does not tag: %s (core/data/emotions/%s.tsv)" % (e, e))
               for e in mapping.emotion_names()])
    blinks: EnumProperty(name="Blinks", default='on',
                         items=[('on', "Blinks", "Eye blinks every 2-6 s, at pauses and phrase starts"),
                                ('off', "No blinks", "No eye blinks")])
    question_cue: EnumProperty(name="Question cue", default='on',
                               items=[('on', "Question brows", "Raise the brows over a question's last words"),
                                      ('off', "No question cue", "No brow raise on questions")])
    brows: EnumProperty(name="Brows", default='off',
                        items=[('off', "No brow raises", "Brows move only with the emotions and questions"),
                               ('prosody', "Brows on stressed words", "Raise the brows on the words the "
                                "recording stresses (pitch and loudness), at most one every 1.5 s")])
    aligner: EnumProperty(
        name="Aligner", default='auto',
        items=[('auto', "Auto", "Acoustic when the script is English and the model is installed, "
                "else energy"),
               ('acoustic', "Acoustic", "PocketSphinx forced alignment"),
               ('energy', "Energy", "Speech energy only (any language, less precise)")])
    out_dir: StringProperty(name="Output", subtype='DIR_PATH', default="//speaku2",
                            description="Folder for the take's files (// is the .blend's folder)")


CLASSES = (MapRow, ObjectSettings, SceneSettings)


def register():
    for c in CLASSES:
        bpy.utils.register_class(c)
    bpy.types.Object.speaku2 = bpy.props.PointerProperty(type=ObjectSettings)
    bpy.types.Scene.speaku2 = bpy.props.PointerProperty(type=SceneSettings)


def unregister():
    del bpy.types.Scene.speaku2
    del bpy.types.Object.speaku2
    for c in reversed(CLASSES):
        bpy.utils.unregister_class(c)
