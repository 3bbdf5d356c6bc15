# Finding the speaku2 program, checking that it can do what the add-on asks, and the command
# lines the add-on runs. Nothing here imports bpy: the panel passes its settings in.
import os
import re
import shutil
import subprocess

# The oldest speaku2 this add-on works with: the first that has `blender-addon` (the command
# that writes this add-on) and keys JSON with smooth keys.
MIN_VERSION = (0, 1, 0)
REQUIRED_COMMAND = "blender-addon"
PROBE_TIMEOUT_SEC = 20

# How to get a speaku2 (the message of a missing or too old binary ends with it).
WHAT_TO_DO = ("install speaku2 (see docs/blender.md: build it, then `cmake --install build`) so that "
              "it is on PATH, or set its full path in Edit > Preferences > Add-ons > Speak U2")


class Option:
    """One speaku2 sync option the panel sets: the settings property `prop` passed as `flag`.
    `when(settings)` says whether it applies (default: always); a value of `skip` is left out
    (speaku2's own default applies). Adding an option is one property and one Option line."""

    def __init__(self, prop, flag, when=None, skip=None):
        self.prop, self.flag, self.when, self.skip = prop, flag, when, skip

    def args(self, settings):
        if self.when is not None and not self.when(settings):
            return []
        value = getattr(settings, self.prop)
        if self.skip is not None and value == self.skip:
            return []
        if isinstance(value, bool):
            return [self.flag] if value else []
        if isinstance(value, float):
            value = repr(round(value, 6))
        return [self.flag, str(value)]


# The sync options of the panel, in the order it shows them (each a property of
# props.SceneSettings).
SYNC_OPTIONS = [
    Option("strategy", "--strategy"),
    Option("dominance", "--dominance", when=lambda s: s.use_dominance),
    Option("lead_ms", "--lead-ms", when=lambda s: s.strategy == 'natural'),
    Option("emotion", "--emotion", skip="script"),
    Option("blinks", "--blinks"),
    Option("question_cue", "--question-cue"),
    Option("brows", "--brows", skip="off"),
    Option("aligner", "--aligner"),
]


class BinaryError(Exception):
    """A speaku2 that is missing, does not run, or is too old; the message says what to do."""


def find(preferences_path):
    """The speaku2 to run: the path set in the add-on's preferences, else speaku2 on PATH."""
    if preferences_path:
        path = os.path.abspath(os.path.expanduser(preferences_path))
        if not os.path.isfile(path):
            raise BinaryError("the speaku2 set in the add-on's preferences, %s, does not exist; %s"
                              % (path, WHAT_TO_DO))
        if not os.access(path, os.X_OK):
            raise BinaryError("the speaku2 set in the add-on's preferences, %s, is not executable "
                              "(chmod +x it); %s" % (path, WHAT_TO_DO))
        return path
    path = shutil.which("speaku2")
    if path is None:
        raise BinaryError("speaku2 was not found on PATH (%s); %s" % (os.environ.get("PATH", ""), WHAT_TO_DO))
    return path


class Capabilities:
    """What one speaku2 binary says about itself: version, commands, sync's options."""

    def __init__(self, path, version, commands, sync_help):
        self.path, self.version, self.commands, self.sync_help = path, version, commands, sync_help

    def has_command(self, name):
        return name in self.commands

    def has_sync_option(self, flag):
        return re.search(r"(^|[\s,])%s([\s=,]|$)" % re.escape(flag), self.sync_help, re.M) is not None


_cache = {}


def _run(path, args):
    try:
        done = subprocess.run([path] + args, capture_output=True, text=True, timeout=PROBE_TIMEOUT_SEC)
    except OSError as e:
        raise BinaryError("%s does not run (%s); %s" % (path, e.strerror or e, WHAT_TO_DO))
    except subprocess.TimeoutExpired:
        raise BinaryError("%s %s did not answer in %d s" % (path, " ".join(args), PROBE_TIMEOUT_SEC))
    return done.returncode, done.stdout


def probe(path):
    """Capabilities of the binary at path (cached while the file is unchanged). Raises
    BinaryError when it is not speaku2 or older than MIN_VERSION / without REQUIRED_COMMAND."""
    st = os.stat(path)
    stamp = (path, st.st_mtime_ns, st.st_size)
    if stamp in _cache:
        return _cache[stamp]
    code, out = _run(path, ["--version"])
    m = re.match(r"speaku2 (\d+)\.(\d+)\.(\d+)", out.strip())
    if code != 0 or m is None:
        raise BinaryError("%s is not speaku2 (`--version` said %r); %s" % (path, out.strip()[:80], WHAT_TO_DO))
    version = tuple(int(g) for g in m.groups())
    _, top_help = _run(path, ["--help"])
    commands = set(re.findall(r"^  ([a-z][a-z0-9-]*)\s", top_help.split("Subcommands:")[-1], re.M))
    if version < MIN_VERSION or REQUIRED_COMMAND not in commands:
        raise BinaryError("%s is speaku2 %s, older than this add-on (it needs %s or later, with the "
                          "`%s` command); %s" % (path, ".".join(map(str, version)),
                                                 ".".join(map(str, MIN_VERSION)), REQUIRED_COMMAND, WHAT_TO_DO))
    _, sync_help = _run(path, ["sync", "--help"])
    caps = Capabilities(path, version, commands, sync_help)
    _cache.clear()
    _cache[stamp] = caps
    return caps


def check_options(caps, args):
    """Raises BinaryError when args use a sync option this binary does not have."""
    for a in args:
        if a.startswith("--") and not caps.has_sync_option(a):
            raise BinaryError("%s (speaku2 %s) has no sync option %s: it is older than this add-on; %s"
                              % (caps.path, ".".join(map(str, caps.version)), a, WHAT_TO_DO))


def sync_command(caps, settings, audio, script_file, script_text, out_dir, fps, formats, schema="",
                 corrections=""):
    """The `speaku2 sync` command line for the panel's settings."""
    args = ["sync", audio]
    args += ["--script", script_file] if script_file else ["--script-text", script_text]
    args += ["-o", out_dir, "--fps", repr(fps), "--format", ",".join(formats)]
    if schema:
        args += ["--schema", schema]
    for option in SYNC_OPTIONS:
        args += option.args(settings)
    if corrections:
        args += ["--corrections", corrections]
    check_options(caps, [a for a in args if a.startswith("--")])
    return [caps.path] + args
