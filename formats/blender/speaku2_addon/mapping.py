# Which shape key of the rig plays which viseme group (or ARKit blendshape): guessed from the
# shape keys' names against the schemas and maps speaku2 ships (core/data/schemas, core/data/maps,
# copied into the add-on's data/ folder when the zip is built) and ARKit's 52 names.
import os
import re

_HERE = os.path.dirname(os.path.abspath(__file__))
# In the zip: data/ holds copies of core/data/schemas, core/data/maps and core/data/emotions. Run from a checkout
# (formats/blender/speaku2_addon), the repository's own core/data is used.
_DATA_DIRS = [os.path.join(_HERE, "data"), os.path.join(_HERE, "..", "..", "..", "core", "data")]

# A viseme guess must cover at least this share of the schema's groups; below it an ARKit rig
# (at least ARKIT_MIN_MATCHES mouth shapes) wins, and below both nothing is guessed.
MIN_VISEME_SHARE = 0.5
ARKIT_MIN_MATCHES = 3


def _data_file(*parts):
    for d in _DATA_DIRS:
        path = os.path.join(d, *parts)
        if os.path.exists(path):
            return path
    raise FileNotFoundError("Speak U2 add-on: data file %s is missing; reinstall the add-on "
                            "(speaku2 blender-addon -o DIR writes it)" % "/".join(parts))


def _lines(path):
    with open(path, encoding="utf-8") as f:
        for line in f:
            line = line.rstrip("\r\n")
            if line.strip() and not line.lstrip().startswith("#"):
                yield line


def normalized(name):
    """'Jaw_Open' and 'jawOpen' alike: lower case, letters and digits only."""
    return re.sub(r"[^0-9a-z]", "", name.lower())


def load_schemas():
    """{schema name: [group, ...]} in the order a map lists them (docs/schemas.md)."""
    folder = os.path.dirname(_data_file("schemas", "sixteen.tsv"))
    out = {}
    for file in sorted(os.listdir(folder)):
        if file.endswith(".tsv"):
            out[file[:-4]] = [line.split("\t")[0].strip() for line in _lines(os.path.join(folder, file))]
    return out


def load_maps(schemas):
    """[(map name, schema name, [target per group])] for the built-in maps: a map with a group
    column belongs to the schema with those groups, a positional one (the thesis' map16.txt) to
    the schema whose name starts its file name."""
    folder = os.path.dirname(_data_file("maps", "sixteen-mouth.tsv"))
    out = []
    for file in sorted(os.listdir(folder)):
        if not file.endswith(".tsv"):
            continue
        rows = [line.split("\t") for line in _lines(os.path.join(folder, file))]
        name = file[:-4]
        for schema, groups in schemas.items():
            if all(len(r) >= 2 for r in rows):
                by_group = {r[0].strip(): r[1].strip() for r in rows}
                if set(by_group) == set(groups):
                    out.append((name, schema, [by_group[g] for g in groups]))
            elif name.startswith(schema + "-") and len(rows) == len(groups):
                out.append((name, schema, [r[0].strip() for r in rows]))
    return out


def arkit_names():
    return list(_lines(_data_file("arkit_names.txt")))


class Guess:
    """mode 'VISEME' (schema, rows [(group, shape key or '')]) or 'ARKIT' (rows [(ARKit name,
    shape key)]); note says what was found. Nothing matching gives the sixteen schema's groups
    with no shape key picked."""

    def __init__(self, mode, schema, rows, note):
        self.mode, self.schema, self.rows, self.note = mode, schema, rows, note


def _match(targets, keys):
    """For each target, the shape key with the same normalized name, or ''."""
    by_norm = {}
    for k in keys:
        by_norm.setdefault(normalized(k), k)
    return [by_norm.get(normalized(t), "") for t in targets]


def guess(shape_keys):
    """Guesses the map for a rig from its shape key names (the Basis excluded by the caller)."""
    schemas = load_schemas()
    candidates = [(schema, "group names", groups, groups) for schema, groups in schemas.items()]
    candidates += [(schema, "map " + name, schemas[schema], targets) for name, schema, targets in load_maps(schemas)]
    best = None
    for schema, how, groups, targets in candidates:
        matched = _match(targets, shape_keys)
        hits = sum(1 for m in matched if m)
        score = (hits / len(groups), hits)
        if best is None or score > best[0]:
            best = (score, schema, how, groups, matched, hits)
    score, schema, how, groups, matched, hits = best
    if score[0] >= MIN_VISEME_SHARE:
        note = "%d of %d groups of schema %s found (%s)" % (hits, len(groups), schema, how)
        return Guess("VISEME", schema, list(zip(groups, matched)), note)
    names = arkit_names()
    arkit = [(n, k) for n, k in zip(names, _match(names, shape_keys)) if k]
    if len(arkit) >= ARKIT_MIN_MATCHES:
        return Guess("ARKIT", "", arkit, "%d of ARKit's 52 blendshapes found" % len(arkit))
    # Nothing matched: the default schema's groups, for the user to pick shape keys for.
    return Guess("VISEME", "sixteen", [(g, "") for g in schemas["sixteen"]], no_match_note(shape_keys))


def no_match_note(shape_keys):
    shown = ", ".join(shape_keys[:20]) + (" ... (%d in all)" % len(shape_keys) if len(shape_keys) > 20 else "")
    return ("no shape key names a viseme group or an ARKit blendshape (shape keys found: %s); pick "
            "the shape key that plays each group in the map list, or rename them (docs/blender.md)"
            % (shown or "none"))


def targets_to_keys(rows):
    """{viseme group: shape key} for the mapped rows. speaku2 is run without --map, so its
    targets are the groups' names and any shape key name works (a --map target must be a Maya
    name). Raises ValueError when one shape key is given two groups: its curve would be keyed
    twice."""
    out, seen = {}, {}
    for group, key in rows:
        if not key:
            continue
        if key in seen:
            raise ValueError("shape key %r plays both %s and %s; a shape key can play one group "
                             "(clear one of them in the map list)" % (key, seen[key], group))
        seen[key] = group
        out[group] = key
    return out


def emotion_names():
    """The built-in emotions speaku2 keys (core/data/emotions: one file each), neutral first."""
    folder = os.path.dirname(_data_file("emotions", "neutral.tsv"))
    names = sorted(os.path.splitext(f)[0] for f in os.listdir(folder) if f.endswith(".tsv"))
    return ["neutral"] + [n for n in names if n != "neutral"]
