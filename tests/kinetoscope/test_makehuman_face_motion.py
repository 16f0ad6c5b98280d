"""The face rig's expressions move what one sees on the surface (MakeHuman) figure.

For a smile (AU12), the jaw ("aa" viseme), a brow raise (AU1+AU2) and a blink, the displacement of
a landmark on the rig's own mesh (the oracle: ``face.api.deform``, scaled into the head) is
compared with what the surface figure draws there: the MakeHuman skin vertex nearest the fitted
landmark (lips, chin, brow skin) or the rig part drawn in MakeHuman's eye socket (lids, brows). The
head is turned, pitched and tilted, so the displacement must also turn with the head."""

import numpy as np
import pytest

from face.api import deform
from face.rig import default_model
from kinetoscope.bodies import build_figure
from kinetoscope.makehuman_face import face_on_body

HEAD_TURN = {"head.twist": 0.45, "head.flexion": 0.2, "head.pivot": -0.15, "neck.twist": 0.2}


@pytest.fixture(scope="module")
def rigged():
    fig = build_figure(surface="makehuman")
    model = default_model()
    fob = face_on_body(fig, model)
    sk = fig.skeleton
    pose = np.array(fig.surface.bind_pose, float)
    for name, value in HEAD_TURN.items():
        pose[sk.dof_index(name)] += value
    world = sk.fk(pose)[None]
    skinned = fig.surface.deform(world)
    head_r = world[0, sk.joint_index("head"), :3, :3]

    def drawn(controls):
        fv = deform(controls, model=model)[None]
        return fob.skin_points(skinned, fv, world)[0], fob.parts_points(fv, world)[0], fv[0]

    return fig, model, fob, head_r, drawn


def _in_head(d, head_r):
    """A world displacement (3,) in the head joint's axes."""
    return head_r.T @ d


# (controls, landmark, where it is drawn: MakeHuman "skin" or the rig "part", min fraction kept)
CASES = [({"au12": 1.0}, "mouth_corner_left", "skin", 0.7),
         ({"au12": 1.0}, "mouth_corner_right", "skin", 0.7),
         ({"viseme_aa": 1.0}, "chin", "skin", 0.7),
         ({"viseme_aa": 1.0}, "lower_lip", "skin", 0.7),
         ({"au1": 1.0, "au2": 1.0}, "brow_middle_left", "skin", 0.5),
         ({"au1": 1.0, "au2": 1.0}, "brow_middle_left", "part", 0.95),
         ({"blink": 1.0}, "upper_lid_left", "part", 0.95),
         ({"blink": 1.0}, "upper_lid_right", "part", 0.95)]


def _skin_vertex(fig, model, fob, vi):
    """The MakeHuman vertex drawn at rig vertex ``vi``: the nearest to the rig's rest vertex as
    fitted onto the head (``fob.fitted``), among MakeHuman's lower face (the vertices MakeHuman
    gives to the jaw) for a rig vertex on the jaw, else among the rest (at the lip seam both
    lips are within a millimetre)."""
    sk = fig.skeleton
    w0 = sk.fk(fig.surface.bind_pose)[sk.joint_index("head")]
    bind = (fig.surface.skin.vertices - w0[:3, 3]) @ w0[:3, :3]
    d = np.linalg.norm(bind - fob.fitted[vi], axis=1)
    d[fob.lower_face != (np.asarray(model.mesh.jaw_weight)[vi] > 0.5)] = np.inf
    return int(np.argmin(d))


@pytest.mark.parametrize(("controls", "landmark", "where", "kept"), CASES,
                         ids=[f"{'+'.join(c)}-{lm}-{w}" for c, lm, w, _ in CASES])
def test_expression_moves_the_surface_figures_face(rigged, controls, landmark, where, kept):
    fig, model, fob, head_r, drawn = rigged
    body0, parts0, rig0 = drawn({})
    body1, parts1, rig1 = drawn(controls)
    vi = model.mesh.landmarks[landmark]
    # the rig's own motion, at the head's size (each eye is drawn scaled uniformly)
    want = (rig1[vi] - rig0[vi]) * (fob.vertex_scale[vi] if where == "part" else fob.scale)
    assert np.linalg.norm(want) > 0.004                 # the expression does move the landmark
    if where == "part":
        # the rig part (lid, brow) is drawn: its triangles are in the drawn set
        assert np.any(fob.parts_faces == vi)
        got = _in_head(parts1[vi] - parts0[vi], head_r)
    else:
        k = _skin_vertex(fig, model, fob, vi)
        got = _in_head(body1[k] - body0[k], head_r)
    cos = got @ want / (np.linalg.norm(got) * np.linalg.norm(want))
    assert cos > 0.95, (got, want)                      # same direction, in the turned head
    assert kept <= np.linalg.norm(got) / np.linalg.norm(want) <= 1.2, (got, want)


def test_neutral_face_leaves_the_body_as_skinned_but_for_the_opened_lids(rigged):
    """The oracle of the comparison above: no expression, no displacement of the body, except
    the lids opened onto the rig's margins: only vertices within 25 mm of an eyeball centre, by
    at most 7.5 mm (0.3 rad at 25 mm), turned with the head."""
    fig, _model, fob, head_r, drawn = rigged
    body0, _, _ = drawn({})
    sk = fig.skeleton
    pose = np.array(fig.surface.bind_pose, float)
    for name, value in HEAD_TURN.items():
        pose[sk.dof_index(name)] += value
    skinned = fig.surface.deform(sk.fk(pose)[None])[0]
    moved = np.flatnonzero(np.linalg.norm(body0 - skinned, axis=1) > 1e-9)
    assert set(moved) <= set(fob.lid_vertices.tolist()) and len(moved) > 50
    w0 = sk.fk(fig.surface.bind_pose)[sk.joint_index("head")]
    bind = (fig.surface.skin.vertices - w0[:3, 3]) @ w0[:3, :3]
    eyes = np.array([w0[:3, :3].T @ (fig.surface.eye_centres[s] - w0[:3, 3]) for s in ("left", "right")])
    assert np.linalg.norm(bind[moved, None] - eyes[None], axis=2).min(axis=1).max() < 0.025
    got = (body0 - skinned)[fob.lid_vertices] @ head_r          # back in the head's axes
    assert np.allclose(got, fob.lid_offsets, atol=1e-9)
    assert np.linalg.norm(fob.lid_offsets, axis=1).max() < 0.0075


def test_the_lids_open_as_wide_as_the_rigs(rigged):
    """Above and below each pupil, MakeHuman's lid rim (the skin nearest the eye's forward axis
    there, in angle about the eyeball centre) is on the rig's drawn lid margin within 0.05 rad
    (about 1 mm) above, 0.08 rad below, where MakeHuman's own upper rim reaches 0.08 rad or more
    nearer the pupil."""
    fig, model, fob, _head_r, _drawn = rigged
    sk = fig.skeleton
    w0 = sk.fk(fig.surface.bind_pose)[sk.joint_index("head")]
    bind = (fig.surface.skin.vertices - w0[:3, 3]) @ w0[:3, :3]
    opened = bind.copy()
    opened[fob.lid_vertices] += fob.lid_offsets
    drawn_rest = fob.parts_points(deform({}, model=model)[None], sk.fk(fig.surface.bind_pose)[None])[0]
    drawn_rest = (drawn_rest - w0[:3, 3]) @ w0[:3, :3]
    head = np.where(fig.surface.skin.joints == sk.joint_index("head"), fig.surface.skin.weights, 0).sum(1) > 0.5
    for s in ("left", "right"):
        c = w0[:3, :3].T @ (fig.surface.eye_centres[s] - w0[:3, 3])

        def theta(p, up, c=c):
            q = p - c
            phi = np.arctan2(q[:, 2], q[:, 1])
            col = np.abs(phi - (np.pi / 2 if up else -np.pi / 2)) < 0.25   # above / below the pupil
            th = np.arccos(np.clip(q[:, 0] / np.linalg.norm(q, axis=1), -1, 1))
            return th[col & (q[:, 0] > 0) & (np.linalg.norm(q, axis=1) < 0.025)].min()

        # the upper lid opened onto the rig's margin; the lower one left as MakeHuman has it,
        # already within about a millimetre of the rig's (moving it creased the skin under the eye)
        for up, lid, tol in ((True, f"upper_lid_{s}", 0.05), (False, f"lower_lid_{s}", 0.08)):
            margin = theta(drawn_rest[model.mesh.part_mask(lid)], up)
            assert abs(theta(opened[head], up) - margin) < tol, (s, up)
        # MakeHuman's own upper lid reaches nearer the pupil (smaller angle): the slit it was
        assert theta(drawn_rest[model.mesh.part_mask(f"upper_lid_{s}")], True) - theta(bind[head], True) > 0.08


def test_the_brows_lie_on_the_makehuman_skin(rigged):
    """Every drawn brow vertex is outside MakeHuman's forehead (none sunk in it) and within the
    rig brow's own thickness of it (none floating), along the forehead's normal (trimesh's
    closest points on the posed head, the head turned): a brow that follows the forehead round
    to the temple."""
    import trimesh
    fig, model, fob, head_r, drawn = rigged
    body0, parts0, _ = drawn({})
    sk = fig.skeleton
    h = sk.joint_index("head")
    w = np.where(fig.surface.skin.joints == h, fig.surface.skin.weights, 0).sum(axis=1)
    tri = np.asarray(fig.surface.skin.faces)
    head = trimesh.Trimesh(body0, tri[np.all(w[tri] > 0.5, axis=1)], process=False)
    for side in ("left", "right"):
        brow = model.mesh.part_mask(f"eyebrow_{side}")
        assert np.isin(np.flatnonzero(brow), fob.parts_faces).all()   # drawn
        q = parts0[brow]
        on, dist, t = trimesh.proximity.closest_point(head, q)
        n = head.face_normals[t]
        n *= np.where((n @ head_r[:, 0]) < 0, -1.0, 1.0)[:, None]   # the forehead faces forward
        height = np.einsum("ij,ij->i", q - on, n)
        assert height.min() > 0.0, height.min()
        assert dist.max() < 0.010, dist.max()


@pytest.mark.parametrize(("sex", "age", "height"), [("female", 25, 1.65), ("male", 10, 1.40),
                                                    ("male", 90, 1.70), ("female", 90, 1.60)])
def test_the_smile_and_the_jaw_move_every_persons_face(sex, age, height):
    """The ties are made to the rig warped onto each morphed face, so the woman, the child and
    the old people keep the rig's mouth-corner and chin motion as the man does (the bound the
    neutral body of session 5 met; the man's unwarped ties kept 48 %)."""
    from figures import human
    fig = human.build(height=height, sex=sex, age=age, surface="makehuman")
    model = default_model()
    fob = face_on_body(fig, model)
    world = fig.skeleton.fk(fig.surface.bind_pose)[None]
    skinned = fig.surface.deform(world)
    rest = deform({}, model=model)[None]
    for controls, landmarks in (({"au12": 1.0}, ("mouth_corner_left", "mouth_corner_right")),
                                ({"viseme_aa": 1.0}, ("chin", "lower_lip"))):
        moved = deform(controls, model=model)[None]
        body0 = fob.skin_points(skinned, rest, world)[0]
        body1 = fob.skin_points(skinned, moved, world)[0]
        head_r = world[0, fig.skeleton.joint_index("head"), :3, :3]
        for name in landmarks:
            vi = model.mesh.landmarks[name]
            want = (moved[0, vi] - rest[0, vi]) * fob.scale
            k = _skin_vertex(fig, model, fob, vi)
            got = _in_head(body1[k] - body0[k], head_r)
            assert got @ want / (np.linalg.norm(got) * np.linalg.norm(want)) > 0.95, (name, got, want)
            assert 0.7 <= np.linalg.norm(got) / np.linalg.norm(want) <= 1.2, (name, got, want)


def test_the_fitted_rig_lies_on_the_makehuman_face(rigged):
    """The warp carries the rig's rest skin onto MakeHuman's face: most of the face's vertices
    (in front of the eyes, from the menton to 3 cm above the eyes) are within the transfer's
    full-strength distance (10 mm) of the fitted rig skin (trimesh's closest points, the
    oracle), where the per-axis fit alone leaves about a quarter; and the landmarks the warp
    goes through are met."""
    import trimesh
    fig, model, fob, _head_r, _drawn = rigged
    sk = fig.skeleton
    w0 = sk.fk(fig.surface.bind_pose)[sk.joint_index("head")]
    bind = (fig.surface.skin.vertices - w0[:3, 3]) @ w0[:3, :3]
    faces = np.asarray(model.mesh.faces)
    skin = model.mesh.part_mask("skin")
    rig_skin = faces[np.all(skin[faces], axis=1)]
    lm = fob.landmarks
    face = ((bind[:, 0] > lm["eye_left"][0])
            & (bind[:, 2] < lm["eye_left"][2] + 0.03) & (bind[:, 2] > lm["menton"][2]))
    face &= np.where(fig.surface.skin.joints == sk.joint_index("head"), fig.surface.skin.weights, 0).sum(1) > 0.5
    near = {}
    for name, pts in (("fitted", fob.fitted), ("per-axis", fob.aligned)):
        _, d, _ = trimesh.proximity.closest_point(trimesh.Trimesh(pts, rig_skin, process=False), bind[face])
        near[name] = float(np.mean(d < 0.010))
    assert near["fitted"] > 0.8, near
    assert near["per-axis"] < 0.4, near
    for name in ("mouth_corner_left", "mouth_corner_right", "chin", "nose_tip"):
        got = fob.fitted[model.mesh.landmarks[name]]
        want = lm[{"chin": "menton"}.get(name, name)]
        assert np.linalg.norm(got - want) < 1e-4, (name, got, want)
