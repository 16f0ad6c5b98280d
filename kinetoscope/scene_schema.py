"""The scene-file schema: the fields of a scene, their validation and their documentation.

A scene file is YAML, read by :func:`kinetoscope.located_yaml.load_located` so that every value
keeps the line it was written on; the field specs are :mod:`kinetoscope.schema_fields`'.
:func:`validate` checks the document against :data:`SCENE_SCHEMA` and
returns a plain, normalised dictionary (defaults filled in, colours as RGB triples, sizes as
``(W, H)``). Every problem raises :class:`kinematics.errors.SceneError` whose message names the
file, the line, the field path, the bad value and what would be valid::

    demo.yaml:7: figure.build: 'slimm' is not valid (did you mean 'slim'?); valid: slim, average, ...

Names that need the figure or the face (``joint.dof`` channels, pose names, effectors) are checked
later by :mod:`kinetoscope.scene`, with the same line map.

:func:`schema_markdown` renders the schema as the field-by-field table of the README.

Scenes are read with YAML 1.2's core-schema booleans: only ``true`` / ``false`` are booleans, so
the words a choice field offers work as written (``dynamics: {mode: off}`` is the string
``off``, which YAML 1.1 would read as false). Boolean fields still take YAML 1.1's ``yes`` /
``no`` / ``on`` / ``off``.

Lists of valid names come from the code that owns them: representations from
:mod:`figures.representations` (``skin`` is accepted for ``surface``), builds from
:mod:`figures.anthropometry`, interpolations and extrapolations from :mod:`kinematics.curves`.
"""

from __future__ import annotations

from typing import Any

from dynamics.names import CONTROLLERS, ROOT_MODES, SIMULATION_MODES
from figures.anthropometry import BUILDS
from figures.representations import REPRESENTATION_ALIASES, REPRESENTATIONS
from kinematics.clip import LOOP_MODES
from kinematics.curves import EXTRAPOLATIONS
from kinematics.errors import SceneError

from .camera_presets import PRESETS
from .located_yaml import Located, yaml11_bool
from .schema_fields import INTERPOLATIONS, Field, ListOf, MapOf, Struct, short_repr

__all__ = ["validate", "SCENE_SCHEMA", "schema_markdown", "REPRESENTATIONS", "BUILDS",
           "DYNAMICS_MODES", "CAMERA_TYPES", "PROP_TYPES", "IK_TASKS", "EXTRAPOLATIONS",
           "INTERPOLATIONS", "LIGHT_TYPES"]

DYNAMICS_MODES = ("off", *SIMULATION_MODES, "compare")  # the scene adds off and compare
CAMERA_TYPES = ("fixed", "orbit", "follow", "look_at")
#: ``camera.preset`` names (owned by kinetoscope.camera_presets)
CAMERA_PRESETS = PRESETS
PROP_TYPES = ("box", "sphere", "cylinder", "mesh")
IK_TASKS = ("reach", "look_at", "pin")
LIGHT_TYPES = ("headlight", "camera", "scene")
#: Metres: the largest coordinate or extent a scene may use (the floor's largest size).
FAR = 1000.0



# --------------------------------------------------------------------------------------------
# Keys: the long form {time, value, interpolation, ...} and the short form [time, value, interp?]
# --------------------------------------------------------------------------------------------

_KEY = Struct({
    "time": Field("number", "key time in seconds (or give `frame`)", lo=0.0),
    "frame": Field("number", "key time in frames at the scene's fps", lo=0.0),
    "value": Field("any", "degrees for rotations, metres for translations, 0..1 for face "
                          "controls, a name for `face.viseme`", required=True),
    "interpolation": Field("interpolation", "interpolation of the segment starting here",
                           default="bezier"),
    "easing": Field("easing", "an easing name from kinematics.easing (e.g. `sine_in_out`)"),
    "in_slope": Field("number", "hermite in slope (value units per second)", lo=-1e6, hi=1e6),
    "out_slope": Field("number", "hermite out slope (value units per second)", lo=-1e6, hi=1e6),
    "tension": Field("number", "TCB / cardinal tension", default=0.0, lo=-1.0, hi=1.0),
    "continuity": Field("number", "TCB continuity", default=0.0, lo=-1.0, hi=1.0),
    "bias": Field("number", "TCB bias", default=0.0, lo=-1.0, hi=1.0),
}, doc="one key")


def _key_shorthand(value: Any) -> Any:
    # [time, value] or [time, value, interpolation]
    if isinstance(value, list) and len(value) in (2, 3):
        out = {"time": value[0], "value": value[1]}
        if len(value) == 3:
            out["interpolation"] = value[2]
        return out
    return value


_KEY.shorthand = _key_shorthand


class _ChannelSpec:
    """A channel: ``{extrapolation, keys: [...]}`` or directly a list of keys."""

    doc = "a channel"
    struct = Struct({
        "extrapolation": Field("choice", "before and after the keys", default="constant",
                               choices=EXTRAPOLATIONS),
        "keys": ListOf(_KEY, "the keys, in increasing time"),
    })

    def check(self, value: Any, path: tuple, loc: Located) -> dict:
        if isinstance(value, list):
            # the short form: the list *is* the keys (line numbers shift one level)
            for p in list(loc.lines):
                if p[:len(path)] == path and len(p) > len(path):
                    loc.lines.setdefault(path + ("keys",) + p[len(path):], loc.lines[p])
            value = {"keys": value}
        out = self.struct.check(value, path, loc)
        if not out["keys"]:
            raise loc.error(path + ("keys",), "a channel needs at least one key")
        return out


_FFD = Struct({
    "degrees": Field("any", "[l, m, n]: Bernstein degrees of the lattice along x, y, z (1..8)",
                     default=[2, 2, 2]),
    "interpolation": Field("interpolation", "between lattice keys", default="catmull_rom"),
    "keys": ListOf(Struct({
        "time": Field("number", "key time in seconds (or give `frame`)", lo=0.0),
        "frame": Field("number", "key time in frames at the scene's fps", lo=0.0),
        "move": ListOf(Struct({
            "point": Field("any", "lattice point [i, j, k]", required=True),
            "offset": Field("vec3", "metres it moves from its rest place", required=True, lo=-FAR, hi=FAR),
        }), "lattice points moved at this key (the others at rest)"),
    }), "lattice keys, in increasing time"),
}, doc="free-form deformation over time: a lattice over the prop's bounding box, keyed")

_PROP = Struct({
    "name": Field("str", "name other fields refer to (IK targets, look-at, camera)"),
    "type": Field("choice", "primitive or a mesh file", required=True, choices=PROP_TYPES),
    "position": Field("vec3", "centre in metres (box/cylinder: the centre of the bottom face)",
                      default=[0.0, 0.0, 0.0], lo=-FAR, hi=FAR),
    "rotation": Field("vec3", "XYZ Euler angles in degrees", default=[0.0, 0.0, 0.0], lo=-360.0,
                      hi=360.0),
    "size": Field("vec3", "box edge lengths in metres", default=[0.5, 0.5, 0.5], lo=1e-4, hi=FAR),
    "radius": Field("number", "sphere / cylinder radius in metres", default=0.1, lo=1e-4, hi=FAR),
    "height": Field("number", "cylinder height in metres", default=0.2, lo=1e-4, hi=FAR),
    "file": Field("str", "mesh file (OBJ, PLY, STL, GLB via trimesh), relative to the scene"),
    "scale": Field("number", "mesh scale factor", default=1.0, lo=1e-6),
    "color": Field("colour", "colour", default="lightsteelblue"),
    "avoid": Field("bool", "IK keeps the body's volumes out of it (set false for what the hand grasps)",
                   default=True),
    "ffd": _FFD,
})

_IK = Struct({
    "task": Field("choice", "what the task does", required=True, choices=IK_TASKS),
    "effector": Field("str", "effector name (`right_hand`, `left_foot`, ...); `look_at` uses the head"),
    "target": Field("any", "[x, y, z] in metres, or a prop point: `cup` (its centre), `cup.top`"),
    "offset": Field("vec3", "metres added to the target (grasp beside a prop)", default=[0.0, 0.0, 0.0],
                    lo=-FAR, hi=FAR),
    "start": Field("number", "task start time in seconds", default=0.0, lo=0.0),
    "end": Field("number", "task end time in seconds (default: the scene's end)", lo=0.0),
    "blend": Field("number", "seconds to fade the task in and out", default=0.4, lo=0.0),
    "weight": Field("number", "task weight", default=1.0, lo=0.0),
    "method": Field("str", "solver method (see `kinetoscope reach --help`)"),
})

_CAMERA = Struct({
    "type": Field("choice", "how the camera moves", default="fixed", choices=CAMERA_TYPES),
    "preset": Field("choice", "a named camera framed on the figure (`face`: a close-up that follows "
                    "the head; `full`, `side`: the whole figure); replaces type, position and target",
                    choices=CAMERA_PRESETS),
    "position": Field("vec3", "camera position in metres (fixed, look_at; orbit's start)",
                      default=[3.2, -2.4, 1.5], lo=-FAR, hi=FAR),
    "target": Field("any", "point looked at: [x, y, z], a prop name, or a joint name",
                    default=[0.0, 0.0, 0.95]),
    "up": Field("vec3", "up vector", default=[0.0, 0.0, 1.0]),
    "fov": Field("number", "vertical field of view in degrees", default=30.0, lo=5.0, hi=120.0),
    "joint": Field("str", "joint followed (follow)", default="pelvis"),
    "offset": Field("vec3", "camera offset from the followed joint (follow)",
                    default=[3.2, -2.4, 0.6], lo=-FAR, hi=FAR),
    "stiffness": Field("number", "spring stiffness of the follow camera (1/s²)", default=20.0, lo=0.0),
    "damping": Field("number", "damping ratio of the follow camera", default=1.0, lo=0.0),
    "radius": Field("number", "orbit radius in metres", default=4.0, lo=0.1, hi=FAR),
    "height": Field("number", "orbit height in metres", default=1.4, lo=-FAR, hi=FAR),
    "period": Field("number", "orbit period in seconds", default=10.0, lo=0.1),
})

_LIGHT = Struct({
    "type": Field("choice", "VTK light kind", default="scene", choices=LIGHT_TYPES),
    "position": Field("vec3", "light position (scene lights)", default=[2.0, -2.0, 4.0], lo=-FAR,
                      hi=FAR),
    "color": Field("colour", "light colour", default="white"),
    "intensity": Field("number", "0..1", default=0.8, lo=0.0, hi=5.0),
})

_SPEECH = Struct({
    "phonemes": ListOf(Field("any"), "timed phonemes: [start, end, phoneme] in seconds, ARPAbet"),
    "file": Field("str", "a phoneme file (`start end phoneme` per line), relative to the scene"),
    "offset": Field("number", "seconds added to every phoneme time", default=0.0),
})

_FACE = Struct({
    "enabled": Field("bool", "draw the face on the head", default=True),
    "conformation": MapOf(Field("number"), "conformation parameter -> value (this person's shape)"),
    "expression": MapOf(Field("number"), "constant face controls: `au12: 0.6`, `happiness: 0.5`, "
                                         "`jaw_rotation: 8` (degrees)"),
    "color": Field("colour", "skin colour of the face (default: the figure's)"),
    "blinks": Field("bool", "automatic blinks at seeded random intervals", default=True),
    "seed": Field("int", "seed of the automatic blinks", default=0, lo=0),
    "gaze": Field("any", "a point [x, y, z] or prop name the eyes look at"),
    "speech": _SPEECH,
})

_FIGURE = Struct({
    "height": Field("number", "stature in metres", default=1.75, lo=1.0, hi=2.5),
    "mass": Field("number", "body mass in kg", default=70.0, lo=20.0, hi=250.0),
    "build": Field("choice", "body build", default="average", choices=BUILDS),
    "representation": Field("choice", "how the body is drawn", default="volume",
                            choices=REPRESENTATIONS, aliases=dict(REPRESENTATION_ALIASES)),
    "color": Field("colour", "body colour", default="#e0b48c"),
    "joint_color": Field("colour", "joint colour (stick figure)", default="#37474f"),
    "pose": Field("str", "base pose from the pose library (default: the rest pose)"),
})

_AIDS = Struct({
    "trails": ListOf(Field("str"), "joints / sites whose path is drawn as a trail"),
    "pcurves": ListOf(Field("str"), "joints / sites drawn as P-curves (markers equally spaced in time)"),
    "pcurve_step": Field("number", "time between P-curve markers in seconds", default=0.1, lo=1e-3),
    "onion": Field("int", "number of ghost frames either side (onion skin)", default=0, lo=0, hi=8),
    "onion_step": Field("int", "frames between ghosts", default=4, lo=1),
    "axes": ListOf(Field("str"), "joints whose axes are drawn"),
    "ik_targets": Field("bool", "mark the IK targets", default=True),
    "contacts": Field("bool", "mark feet touching the floor", default=False),
    "time": Field("bool", "draw the time in a corner", default=True),
})

_FLOOR = Struct({
    "enabled": Field("bool", "draw the floor", default=True),
    "grid": Field("bool", "draw a grid on it", default=True),
    "size": Field("number", "edge length in metres", default=6.0, lo=0.1, hi=FAR),
    "color": Field("colour", "floor colour", default="#d8d8d0"),
}, shorthand=lambda v: {"enabled": yaml11_bool(v)} if yaml11_bool(v) is not None else v)

_DYNAMICS = Struct({
    "mode": Field("choice", "physics: off, passive (ragdoll), track (PD on the keys) or compare",
                  default="off", choices=DYNAMICS_MODES),
    "timestep": Field("number", "simulation step in seconds", default=0.002, lo=1e-5, hi=0.05),
    "kp": Field("number", "tracking stiffness scale", default=1.0, lo=0.0),
    "kd": Field("number", "tracking damping scale", default=1.0, lo=0.0),
    # physics issue 12: the free root, its controller, pushes and contact-schedule overrides
    "root": Field("choice", "track: free (nothing holds the pelvis) or assisted (a support spring)",
                  default=ROOT_MODES[0], choices=ROOT_MODES),
    "controller": Field("choice", "track: wbc (whole-body QP controller, free root) or pd (servos)",
                        default="wbc", choices=CONTROLLERS),
    "pushes": ListOf(Struct({
        "body": Field("str", "body (joint) name, e.g. pelvis", required=True),
        "force": Field("vec3", "world force in newtons", required=True, lo=-1e5, hi=1e5),
        "time": Field("number", "start, seconds", default=0.0, lo=0.0),
        "duration": Field("number", "seconds", default=0.1, lo=1e-4, hi=3600.0),
    }), "external pushes during the simulation"),
    "contacts": ListOf(Struct({
        "foot": Field("str", "left or right", required=True),
        "start": Field("number", "seconds", default=0.0, lo=0.0),
        "end": Field("number", "seconds (default: the end)", lo=0.0),
        "stance": Field("bool", "true: planted; false: in the air", default=True),
    }), "overrides of the contact schedule derived from the keys (whole-body controller)"),
}, shorthand=lambda v: {"mode": v} if isinstance(v, str) else v)

SCENE_SCHEMA = Struct({
    "name": Field("str", "scene title"),
    "description": Field("str", "free text"),
    "fps": Field("int", "frames per second", default=24, lo=1, hi=240),
    "duration": Field("number", "seconds (default: the last key's time)", lo=0.01, hi=3600.0),
    "still": Field("number", "seconds: the frame a single .png shows (default: mid-shot)",
                   lo=0.0, hi=3600.0),
    "size": Field("size", "image size in pixels", default=[640, 480]),
    "background": Field("colour", "background colour", default="white"),
    "figure": _FIGURE,
    "face": _FACE,
    "poses": ListOf(Struct({
        "time": Field("number", "seconds", lo=0.0),
        "frame": Field("number", "frames at the scene's fps", lo=0.0),
        "pose": Field("str", "pose name from the pose library", required=True),
        "interpolation": Field("interpolation", "interpolation to the next key", default="bezier"),
        "easing": Field("easing", "easing name"),
    }), "whole-body pose keys by name (applied under the per-DOF keys)"),
    "keys": MapOf(_ChannelSpec(), "channel name -> keys: `joint.dof` in degrees (`pelvis.tx/ty/tz`: "
                                  "metres, offsets from the base pose), any face control "
                                  "`face.<name>` (`face.au12`, `face.happiness`, `face.viseme_PP`, "
                                  "`face.jaw_rotation` in degrees)"),
    "ik": ListOf(_IK, "IK tasks over time"),
    "motion": Struct({
        "file": Field("str", "motion file (.bvh), relative to the scene file (required in a motion block)"),
        "retarget": Field("str", "joint map: cmu, mixamo, kinect or a map YAML file", default="cmu"),
        "scale": Field("number", "metres per unit of the file", default=1.0, lo=1e-9, hi=FAR),
        "start": Field("number", "scene time (s) where the motion's first frame plays", default=0.0,
                       lo=-3600.0, hi=3600.0),
        "in_place": Field("bool", "remove the root's horizontal travel", default=False),
        "rom": Field("choice", "frames outside the limits", default="clamp", choices=("clamp", "keep")),
        "loop": Field("choice", "repeat the motion", choices=LOOP_MODES),
    }, doc="a motion file played as the base motion (retargeted onto the figure; keys and IK on top)"),
    "props": ListOf(_PROP, "objects in the scene"),
    # the hands (issue 16): finger shape, grasps and carries (kinetoscope.scene_grasp)
    "hands": Struct({
        "enabled": Field("bool", "fingers on the figure (physics scenes use the plain joint table)",
                         default=True),
        "pose": Field("str", "shape of both hands: relaxed, fist, point, open, pinch or power",
                      default="relaxed"),
        "grasp": ListOf(Struct({
            "object": Field("str", "the prop grasped", required=True),
            "hand": Field("choice", "which hand", default="right", choices=("left", "right")),
            "kind": Field("choice", "power (palm and fingers), pinch (thumb and index) or auto",
                          default="auto", choices=("power", "pinch", "auto")),
            "start": Field("number", "seconds: the hand sets off", default=0.0, lo=0.0),
            "blend": Field("number", "seconds to reach the object and close the fingers", default=1.2,
                           lo=0.05),
            "end": Field("number", "seconds: the hand lets go (default: holds to the end)", lo=0.0),
        }), "grasp a prop: the hand reaches it and its fingers close until they touch"),
        "carry": ListOf(Struct({
            "object": Field("str", "a grasped prop", required=True),
            "hand": Field("choice", "the hand holding it", default="right", choices=("left", "right")),
            "start": Field("number", "seconds: the object starts to move with the hand", required=True,
                           lo=0.0),
            "end": Field("number", "seconds: it arrives", required=True, lo=0.0),
            "offset": Field("vec3", "metres the object moves (from where it was grasped)",
                            default=[0.0, 0.0, 0.1], lo=-FAR, hi=FAR),
        }), "the grasped object moves with the hand between two times"),
    }),
    "floor": _FLOOR,
    "dynamics": _DYNAMICS,
    "camera": _CAMERA,
    "lights": ListOf(_LIGHT, "lights (default: pyvista's light kit)"),
    "aids": _AIDS,
    # the animator's principles and procedural channels (kinetoscope.operators; issue 15)
    "operators": ListOf(Field("any"), "motion operators applied in order, each `{op: NAME, ...}`: "
                        "cartoon, overlap, exaggerate, arcs, idle, retime, on_twos, slow_in_out, "
                        "expression, oscillator, noise, squash (see docs/principles.md); holds get a "
                        "default idle unless an `idle` is listed (`{op: idle, amount: 0}` freezes)"),
})


def validate(loc: Located) -> dict:
    """Check a located document against :data:`SCENE_SCHEMA`; return it normalised.

    Besides the per-field checks: key times increase within each channel, ``frame`` and
    ``time`` are not both given, IK tasks name a target (except pins) and end after they start.

    Raises
    ------
    SceneError
        Naming file, line, field, bad value and valid choices.
    """
    if loc.data is None:
        raise SceneError(f"{loc.file}:1: the scene file is empty; it needs at least a `keys`, "
                         "`poses` or `ik` section")
    out = SCENE_SCHEMA.check(loc.data, (), loc)
    fps = out["fps"]
    for name, ch in out["keys"].items():
        last = -1.0
        for i, key in enumerate(ch["keys"]):
            path = ("keys", name, "keys", i)
            key["time"] = _key_time(key, path, fps, loc)
            if key["time"] <= last:
                raise loc.error(path + ("time",), f"key time {key['time']:g} s is not after the "
                                f"previous key's ({last:g} s); keys must be in increasing time")
            last = key["time"]
    last = -1.0
    for i, pk in enumerate(out["poses"]):
        pk["time"] = _key_time(pk, ("poses", i), fps, loc)
        if pk["time"] <= last:
            raise loc.error(("poses", i, "time"), f"pose key time {pk['time']:g} s is not after "
                            f"the previous one ({last:g} s)")
        last = pk["time"]
    for i, task in enumerate(out["ik"]):
        if task["task"] != "pin" and task["target"] is None:
            raise loc.error(("ik", i, "target"), f"a {task['task']} task needs a target: "
                            "[x, y, z] or a prop name")
        if task["task"] != "look_at" and not task["effector"]:
            raise loc.error(("ik", i, "effector"), f"a {task['task']} task needs an effector")
        if task["task"] == "look_at" and task["effector"] not in (None, "head"):
            raise loc.error(("ik", i, "effector"), f"{task['effector']!r}: a look_at task turns "
                            "the head; it takes no effector (remove it)")
        if task["task"] == "pin" and task["target"] is not None:
            raise loc.error(("ik", i, "target"), f"{short_repr(task['target'])}: a pin holds its "
                            "effector where the keyed pose puts it; it takes no target (remove it)")
        if task["end"] is not None and task["end"] <= task["start"]:
            raise loc.error(("ik", i, "end"), f"end {task['end']:g} s is not after start "
                            f"{task['start']:g} s")
    up = out["camera"]["up"]
    if sum(c * c for c in up) < 1e-12:
        raise loc.error(("camera", "up"), f"{up!r} has no direction; valid: a non-zero [x, y, z] "
                        "such as [0, 0, 1]")
    names = [p["name"] for p in out["props"] if p["name"]]
    for i, prop in enumerate(out["props"]):
        if prop["type"] == "mesh" and not prop["file"]:
            raise loc.error(("props", i, "file"), "a mesh prop needs a file")
        if prop["name"] and "." in prop["name"]:
            raise loc.error(("props", i, "name"), f"{prop['name']!r}: a prop name cannot contain "
                            "'.' (`cup.top` means the top of the prop `cup`)")
        if prop["name"] and names.count(prop["name"]) > 1:
            raise loc.error(("props", i, "name"), f"prop name {prop['name']!r} is used twice")
    for i, ph in enumerate(out["face"]["speech"]["phonemes"]):
        if not (isinstance(ph, list) and len(ph) == 3 and all(isinstance(v, (int, float))
                                                              for v in ph[:2])
                and isinstance(ph[2], str) and ph[0] < ph[1]):
            raise loc.error(("face", "speech", "phonemes", i),
                            f"{short_repr(ph)} is not [start, end, phoneme] with start < end")
    return out


def _key_time(key: dict, path: tuple, fps: int, loc: Located) -> float:
    if key.get("frame") is not None:
        if key.get("time") is not None:
            raise loc.error(path, "give either `time` or `frame`, not both")
        return float(key["frame"]) / fps
    if key.get("time") is None:
        raise loc.error(path + ("time",), "is required (or give `frame`)")
    return float(key["time"])


# --------------------------------------------------------------------------------------------
# Documentation
# --------------------------------------------------------------------------------------------

def _rows(spec: Any, prefix: str) -> list[tuple[str, str, str, str]]:
    if isinstance(spec, _ChannelSpec):
        return _rows(spec.struct, prefix + ".<channel>")
    if isinstance(spec, Struct):
        out = []
        for name, sub in spec.fields.items():
            out += _rows(sub, f"{prefix}.{name}" if prefix else name)
        return out
    if isinstance(spec, ListOf):
        if isinstance(spec.item, Field):
            return [(prefix, f"list of {spec.item.type_text()}", "[]", spec.doc)]
        return [(prefix, "list", "[]", spec.doc)] + _rows(spec.item, prefix + "[]")
    if isinstance(spec, MapOf):
        return [(prefix, "mapping", "{}", spec.doc)] + (
            [] if isinstance(spec.item, Field) else _rows(spec.item, prefix + ".<name>"))
    default = "required" if spec.required else ("" if spec.default is None else f"`{spec.default}`")
    return [(prefix, spec.type_text(), default, spec.doc)]


def schema_markdown() -> str:
    """The scene schema as a Markdown table (field, type, default, meaning)."""
    lines = ["| field | type | default | meaning |", "|---|---|---|---|"]
    for name, typ, default, doc in _rows(SCENE_SCHEMA, ""):
        lines.append(f"| `{name}` | {typ} | {default} | {doc} |")
    return "\n".join(lines)
