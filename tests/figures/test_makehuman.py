"""The MakeHuman body on the joint tree: fitting, weights, skinning, builds and people, masses."""

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from figures import human
from figures.anthropometry import segments as dempster_segments
from figures.makehuman import body as mh_body
from figures.makehuman import data, fit, measure
from figures.makehuman.figure import _END, mass_report
from figures.makehuman.readers import read_obj, read_target
from kinematics.errors import DataFileError, LimitError, UnknownNameError

HERE = Path(__file__).resolve().parent.parent / "data" / "makehuman"


@pytest.fixture(scope="module")
def natural():
    """The young average man: the base mesh plus MakeHuman's male-young shape, no height target,
    scale 1."""
    return mh_body.build_body(None, "male", 25, "average")


def _male_young():
    """The race-averaged male-young offsets of the body vertices (metres, engine axes)."""
    idx, d = data.load().targets["macro-male-young"]
    out = np.zeros((13380, 3))
    body = idx < 13380
    out[idx[body]] = d[body]
    return out


def test_bind_pose_reproduces_the_original_mesh(natural):
    mesh = read_obj(HERE / "base.obj")
    # metres, Z up, facing +X: the original mesh plus the one target this person has
    original = data.to_engine(mesh.vertices[:13380]) + _male_young() + natural.offset
    assert np.abs(_male_young()).max() > 0.005  # the man's shape does move the mesh
    for method in ("lbs", "dqs"):
        v = natural.deform_poses(natural.bind_pose, method)
        assert np.abs(v - original).max() < 1e-6
    # the unit change is a proper rotation (no mirror): the figure faces +X, its left is +Y
    eyes = natural.eye_centres
    assert eyes["left"][1] > 0.02 and eyes["right"][1] < -0.02
    nose = natural.skin.vertices[natural.skin.vertices[:, 2] > 1.45]
    assert nose[:, 0].max() > eyes["left"][0]  # the face is at +X


def test_joint_centres_are_the_cube_means_after_any_morph():
    mesh = read_obj(HERE / "base.obj")
    cubes = mesh.joint_centres()
    assets = data.load()
    b = mh_body.build_body(None, "male", 25, "average")
    sk = b.skeleton
    w = sk.fk(b.bind_pose)
    idx, d = assets.targets["macro-male-young"]
    morphed = assets.vertices.copy()
    morphed[idx] += d
    # our elbow is MakeHuman's lowerarm01 head = the l-elbow cube; knee = l-knee cube
    head = dict(zip(assets.bones, assets.bone_head))
    for ours, cube, bone in (("left_elbow", "l-elbow", "lowerarm01.L"), ("right_knee", "r-knee", "lowerleg01.R"),
                             ("left_ankle", "l-ankle", "foot.L")):
        vid = assets.joints[head[bone]]
        # the archive's cube vertices are the OBJ's cube, and the joint follows them when morphed
        assert np.abs(assets.vertices[vid].mean(axis=0) - data.to_engine(cubes[cube])).max() < 1e-6
        expect = morphed[vid].mean(axis=0) + b.offset
        assert np.abs(w[sk.joint_index(ours), :3, 3] - expect).max() < 1e-6
    # a tall body (the height target moves the joint cubes with the mesh) moves the skeleton too
    tall = mh_body.build_body(2.10, "male", 25, "average")
    assert tall.height_modifier > 0.3 and tall.scale == pytest.approx(1.0)
    idx, d = assets.targets["height-male-young-averagemuscle-averageweight-maxheight"]
    v = morphed.copy()
    v[idx] += tall.height_modifier * d
    v += tall.offset
    c = fit.joint_centres(assets, v)
    wt = tall.skeleton.fk(tall.bind_pose)
    for j in ("left_shoulder", "left_knee", "vertebra_3", "head"):
        assert np.allclose(wt[tall.skeleton.joint_index(j), :3, 3], c[j], atol=1e-9)
    # the legs got longer in proportion than the trunk (MakeHuman's tall proportions)
    knee = lambda bb: bb.skeleton.fk(bb.bind_pose)[bb.skeleton.joint_index("left_knee"), 2, 3]
    assert knee(tall) / tall.stature > knee(b) / b.stature


def test_zero_pose_is_the_rest_pose(natural):
    sk = natural.skeleton
    w = sk.fk(sk.defaults)
    assert np.allclose(w[:, :3, :3], np.eye(3), atol=1e-12)  # every joint frame world-aligned
    for s in ("left", "right"):
        sh, el = w[sk.joint_index(f"{s}_shoulder"), :3, 3], w[sk.joint_index(f"{s}_elbow"), :3, 3]
        assert np.allclose(sh[:2], el[:2], atol=1e-9) and el[2] < sh[2]  # the upper arm hangs down
        th, an = w[sk.joint_index(f"{s}_thigh"), :3, 3], w[sk.joint_index(f"{s}_ankle"), :3, 3]
        assert abs(th[1] - an[1]) < 1e-9  # the legs stand straight (the A-pose spread taken out)
    # the A-pose as our angles: arms abducted tens of degrees, elbows bent
    q = dict(zip(sk.dofs, np.rad2deg(natural.bind_pose)))
    assert 30 < q["left_shoulder.pivot"] < 60 and np.isclose(q["left_shoulder.pivot"], q["right_shoulder.pivot"])
    assert 30 < q["left_elbow.flexion"] < 60
    # the soles stand on the floor at the rest pose
    v0 = natural.deform_poses(sk.defaults)
    assert abs(v0[:, 2].min()) < 1e-9  # pelvis.tz rests the straightened legs on the floor


def test_weights_sum_to_one_after_the_float_cast(natural):
    w, j = natural.skin.weights, natural.skin.joints
    assert w.shape == (13380, fit.MAX_INFLUENCES) and np.all(w >= 0)
    assert np.abs(w.astype(np.float32).sum(axis=1, dtype=np.float32) - 1).max() <= 1e-6
    assert np.all(np.diff(w, axis=1) <= 0)  # largest first
    names = natural.skeleton.joint_names
    # the fingertips ride on the wrist; the lips and eyelids on the head; a knee vertex on the knee
    tip = natural.skeleton.site_positions(natural.bind_pose, ["left_fingertip"])[0]
    k = np.argmin(np.linalg.norm(natural.skin.vertices - tip, axis=1))
    assert names[j[k, 0]] == "left_wrist"
    eye = natural.eye_centres["left"]
    near_eye = np.linalg.norm(natural.skin.vertices - eye, axis=1) < 0.02
    assert {names[i] for i in j[near_eye, 0]} == {"head"}


def test_merged_columns_equal_the_sum_of_makehuman_bones():
    """upperarm01 + upperarm02 + shoulder01 weights, normalised, are the shoulder's weight."""
    assets = data.load()
    names = human.build_skeleton().joint_names
    col = fit.bone_to_joint(assets, names)
    bones = {b: k for k, b in enumerate(assets.bones)}
    assert names[col[bones["spine05"]]] == "vertebra_1" and names[col[bones["spine01"]]] == "vertebra_5"
    assert names[col[bones["finger3-3.L"]]] == "left_wrist" and names[col[bones["jaw"]]] == "head"
    assert names[col[bones["lowerarm02.R"]]] == "right_elbow" and names[col[bones["toe5-3.L"]]] == "left_toe"
    nb = assets.n_body
    raw = np.zeros((nb, len(assets.bones)))
    np.add.at(raw, (assets.weight_vertex, assets.weight_bone), assets.weight_value)
    arm = raw[:, [bones["upperarm01.L"], bones["upperarm02.L"], bones["shoulder01.L"]]].sum(axis=1) / raw.sum(axis=1)
    j, w = fit.merge_weights(assets, names)
    # vertices with at most 4 merged influences keep the exact normalised sums
    dense = np.zeros((nb, len(names)))
    np.add.at(dense, (np.repeat(np.arange(nb), 4), j.ravel()), w.ravel())
    merged_count = (np.add.reduceat(raw[:, np.argsort(col)], np.r_[0, np.flatnonzero(np.diff(np.sort(col))) + 1],
                                    axis=1) > 0).sum(axis=1)
    exact = merged_count <= 4
    assert exact.mean() > 0.9
    assert np.allclose(dense[exact, names.index("left_shoulder")], arm[exact], atol=1e-12)


def _segments_world(b, poses):
    """Per joint, its segment (start, end) in the world for each pose (F, J, 2, 3)."""
    sk = b.skeleton
    w = sk.fk(sk.defaults)
    ends = np.zeros((sk.n_joints, 3))
    for jn, target in _END.items():
        j = sk.joint_index(jn)
        p = sk.site_positions(sk.defaults, [target[1:]])[0] if target.startswith("@") \
            else w[sk.joint_index(target), :3, 3]
        ends[j] = w[j, :3, :3].T @ (p - w[j, :3, 3])
    W = sk.fk(poses)
    start = W[..., :3, 3]
    end = np.einsum("fjab,jb->fja", W[..., :3, :3], ends) + start
    return start, end


def _dist_to_segment(p, a, b):
    ab = b - a
    t = np.clip(np.sum((p - a) * ab, -1) / np.maximum(np.sum(ab * ab, -1), 1e-12), 0, 1)
    return np.linalg.norm(p - (a + t[..., None] * ab), axis=-1)


#: The bound: a skinned vertex stays within its bind distance from its dominant bone's segment
#: plus this much (metres). Blending towards a neighbour bone moves a vertex by up to about the
#: distance between the two segments at the joint (measured worst over 200 poses: LBS 0.07 m at
#: the armpit, DQS 0.12 m -- dual quaternions bulge where the shoulder meets the chest).
FLY_MARGIN = {"lbs": 0.10, "dqs": 0.15}


def _random_poses(sk, n, seed):
    rng = np.random.default_rng(seed)
    q = np.tile(sk.defaults, (n, 1))
    rot = ~sk.dof_is_translation
    lo = np.where(np.isfinite(sk.lower), sk.lower, -np.pi)
    hi = np.where(np.isfinite(sk.upper), sk.upper, np.pi)
    q[:, rot] = rng.uniform(lo[rot], hi[rot], (n, rot.sum()))
    return q


@pytest.mark.parametrize("method,n", [("lbs", 1000), ("dqs", 100)])
def test_no_flying_vertices_in_random_in_limit_poses(method, n):
    b = mh_body.build_body(1.75, "female", 40, "heavy")
    sk = b.skeleton
    dom = b.skin.joints[:, 0]
    s0, e0 = _segments_world(b, b.bind_pose[None])
    rest = _dist_to_segment(b.skin.vertices, s0[0, dom], e0[0, dom]).astype(np.float32)
    assert rest.max() < 0.25  # the trunk's skin is at most a quarter metre from the spine
    q = _random_poses(sk, n, seed=7)
    assert not sk.violations(q)
    worst = 0.0
    groups = [(j, np.flatnonzero(dom == j)) for j in np.unique(dom)]
    for a in range(0, n, 100):
        v = b.deform_poses(q[a:a + 100], method)
        s, e = _segments_world(b, q[a:a + 100])
        for j, vid in groups:  # one joint's vertices at a time: its segment broadcasts
            d = _dist_to_segment(v[:, vid], s[:, j, None], e[:, j, None])
            worst = max(worst, float((d - rest[vid]).max()))
    assert worst < FLY_MARGIN[method], f"{method}: a vertex moved {worst:.3f} m further from its bone"


def test_skinning_follows_rigid_segments(natural):
    """A vertex weighted only to one joint moves exactly with it (scipy's rotation as oracle)."""
    sk = natural.skeleton
    q = natural.bind_pose.copy()
    q[sk.dof_index("left_elbow.flexion")] += 0.7
    v = natural.deform_poses(q, "dqs")
    only = (natural.skin.joints[:, 0] == sk.joint_index("left_wrist")) & (natural.skin.weights[:, 0] == 1)
    assert only.sum() > 100
    w0, w1 = sk.fk(natural.bind_pose), sk.fk(q)
    el = sk.joint_index("left_elbow")
    axis = w0[el, :3, :3] @ np.array([0.0, -1.0, 0.0])  # left elbow flexion axis
    r = Rotation.from_rotvec(axis * 0.7)
    c = w0[el, :3, 3]
    expect = r.apply(natural.skin.vertices[only] - c) + c
    assert np.allclose(v[only], expect, atol=1e-9)
    assert np.allclose(w1[el, :3, 3], c)


@pytest.mark.parametrize("sex,build,age,height", [("male", "average", 25, 1.75), ("female", "heavy", 60, 1.62),
                                                   ("male", "muscled", 90, 1.93), ("female", "slim", 30, 1.50),
                                                   ("female", "average", 12, 1.45)])
def test_stature_met_to_a_millimetre(sex, build, age, height):
    fig = human.build(height=height, mass=70, build=build, sex=sex, age=age)
    v = fig.surface.deform_poses(fig.surface.bind_pose)
    assert abs((v[:, 2].max() - v[:, 2].min()) - height) < 1e-3
    assert fig.height == height and fig.surface.stature == pytest.approx(height, abs=1e-9)


def _target_girth_change(b, name, target):
    """The girth change the target's own offsets (read from the text file) give the skin vertices
    in a 2 cm band around the cut: hull perimeter of the band's vertices after minus before."""
    from scipy.spatial import ConvexHull
    point, normal, radius = measure.section_axis(b, name)
    idx, d = read_target(HERE / f"{target}.target")
    keep = idx < 13380
    delta = np.zeros((13380, 3))
    delta[idx[keep]] = data.to_engine(d[keep]) * b.scale
    v = b.skin.vertices
    rel = v - point
    along = rel @ normal
    band = (np.abs(along) < 0.01) & (np.linalg.norm(rel - along[:, None] * normal, axis=1) < radius)
    u = np.cross(normal, [1.0, 0.0, 0.0] if abs(normal[0]) < 0.9 else [0.0, 1.0, 0.0])
    u /= np.linalg.norm(u)
    t = np.cross(normal, u)

    def perimeter(p):
        r = p - point
        return ConvexHull(np.stack([r @ u, r @ t], axis=1)).area

    return perimeter(v[band] + delta[band]) - perimeter(v[band])


@pytest.mark.parametrize("build,target", [("muscled", "universal-male-young-maxmuscle-averageweight"),
                                          ("heavy", "universal-male-young-averagemuscle-maxweight")])
def test_builds_change_girths_as_their_targets_do(build, target):
    avg = mh_body.build_body(1.75, "male", 25, "average")
    b = mh_body.build_body(1.75, "male", 25, build)
    assert b.scale == pytest.approx(avg.scale) and b.height_modifier == pytest.approx(avg.height_modifier)
    g0, g1 = measure.girths(avg), measure.girths(b)
    for name in measure.GIRTHS:
        change = g1[name] - g0[name]
        expect = _target_girth_change(avg, name, target)
        if abs(expect) > 0.005:  # the target moves this girth by more than 5 mm
            assert np.sign(change) == np.sign(expect), (name, change, expect)
            assert 0.5 < change / expect < 2.0, (name, change, expect)
    # the heavy build thickens all three; the muscled one the upper arm
    if build == "heavy":
        assert all(g1[n] > g0[n] + 0.01 for n in measure.GIRTHS)
    else:
        assert g1["left_upper_arm"] > g0["left_upper_arm"]


def test_sex_and_age_blend_the_universal_targets():
    from figures.makehuman import morph
    m = morph.macros(0.25, 57.5, "heavy")
    w = morph.target_weights(m)
    # female 0.75 x male 0.25, young 0.5 x old 0.5, weight max 1; the gender/age shapes sex x age
    assert w == pytest.approx({"universal-female-young-averagemuscle-maxweight": 0.375,
                               "universal-female-old-averagemuscle-maxweight": 0.375,
                               "universal-male-young-averagemuscle-maxweight": 0.125,
                               "universal-male-old-averagemuscle-maxweight": 0.125,
                               "macro-female-young": 0.375, "macro-female-old": 0.375,
                               "macro-male-young": 0.125, "macro-male-old": 0.125})
    w = morph.target_weights(morph.Macros(1.0, 25.0, 0.75, 0.25))
    # bilinear between muscle average/max and weight min/average
    assert w == pytest.approx({"universal-male-young-averagemuscle-minweight": 0.25,
                               "universal-male-young-averagemuscle-averageweight": 0.25,
                               "universal-male-young-maxmuscle-minweight": 0.25,
                               "universal-male-young-maxmuscle-averageweight": 0.25,
                               "macro-male-young": 1.0})
    # MakeHuman's age map: 10 years is its child (slider 0.1875), 25 young, 90 old; the height
    # targets (adult ones only) fade out towards the child
    assert morph.age_weights(10) == {"child": 1.0, "young": 0.0, "old": 0.0}
    assert morph.age_weights(13) == pytest.approx({"child": 0.8, "young": 0.2, "old": 0.0})
    assert morph.age_weights(38) == pytest.approx({"child": 0.0, "young": 0.8, "old": 0.2})
    w = morph.target_weights(morph.macros("female", 13, "slim"), height=0.5)
    assert w == pytest.approx({"macro-female-child": 0.8, "macro-female-young": 0.2,
                               "universal-female-child-averagemuscle-minweight": 0.8,
                               "universal-female-young-averagemuscle-minweight": 0.2,
                               "height-female-young-averagemuscle-averageweight-maxheight": 0.1})
    assets = data.load()
    assert set(w) <= set(assets.targets)
    old = mh_body.build_body(1.75, "female", 90, "heavy")
    young = mh_body.build_body(1.75, "female", 25, "heavy")
    assert np.abs(old.skin.vertices - young.skin.vertices).max() > 0.005


@pytest.fixture(scope="module")
def people():
    """Female and male, 25 and 90 years, average build, all 1.70 m tall."""
    return {(s, a): mh_body.build_body(1.70, s, a, "average") for s in ("female", "male") for a in (25, 90)}


def test_women_and_men_differ_as_people_do(people):
    """MakeHuman's gender shapes: at the same stature the woman has the larger hip-to-waist
    ratio and hips, the man the broader shoulders and the larger chest."""
    for age in (25, 90):
        f, m = people["female", age], people["male", age]
        tf, tm = measure.trunk_girths(f), measure.trunk_girths(m)
        assert tf["hip"] / tf["waist"] > tm["hip"] / tm["waist"] + 0.05, (tf, tm)
        assert measure.shoulder_breadth(m) > measure.shoulder_breadth(f) + 0.02
        assert tm["chest"] > tf["chest"] + 0.02
        assert abs(f.stature - m.stature) < 1e-9
        for b in (f, m):  # the skin weights do not depend on the person
            assert np.abs(b.skin.weights.astype(np.float32).sum(axis=1, dtype=np.float32) - 1).max() <= 1e-6
    f, m = people["female", 25], people["male", 25]
    assert measure.trunk_girths(f)["hip"] > measure.trunk_girths(m)["hip"]
    # a sex between the two is between them
    mid = mh_body.build_body(1.70, 0.5, 25, "average")
    assert measure.shoulder_breadth(f) < measure.shoulder_breadth(mid) < measure.shoulder_breadth(m)


def test_old_people_differ_from_young_ones(people):
    """MakeHuman's old shapes: at the same stature the belly thickens and the limbs thin; the
    old person's own stature (no height asked) is lower; the child's head is a larger part of it."""
    for sex in ("female", "male"):
        y, o = measure.girths(people[sex, 25]), measure.girths(people[sex, 90])
        assert o["waist"] > y["waist"] + 0.02, (y, o)
        assert o["left_upper_arm"] < y["left_upper_arm"] - 0.01
        assert o["left_thigh"] < y["left_thigh"]
        own = {a: mh_body.build_body(None, sex, a, "average") for a in (10, 25, 90)}
        assert own[90].stature < own[25].stature - 0.01
        assert own[10].stature < own[25].stature - 0.2  # MakeHuman's ten-year-old

        def head_fraction(b):
            v, dom = b.skin.vertices, b.skin.joints[:, 0]
            head = v[dom == b.skeleton.joint_index("head")]
            return (v[:, 2].max() - head[:, 2].min()) / b.stature

        assert head_fraction(own[10]) > head_fraction(own[25]) + 0.01


def test_bad_people_are_named():
    with pytest.raises(UnknownNameError, match=r"unknown sex 'femal' \(did you mean 'female'"):
        human.build(sex="femal")
    with pytest.raises(UnknownNameError, match=r"unknown build 'fat'.*slim, average, muscled, heavy"):
        human.build(build="fat", sex="male")
    with pytest.raises(UnknownNameError, match=r"unknown surface 'nurbs'.*volumes, makehuman"):
        human.build(surface="nurbs")
    with pytest.raises(LimitError, match=r"age.*5 years outside \[10, 90\]"):
        human.build(age=5)
    with pytest.raises(LimitError, match=r"sex.*1\.5 outside \[0, 1\]"):
        human.build(sex=1.5)


def test_archive_missing_is_a_project_error(tmp_path):
    with pytest.raises(DataFileError, match="build it with python -m figures.makehuman.build_data"):
        data.load(str(tmp_path / "none.npz"))


def test_masses_from_the_mesh_volume():
    fig = human.build(height=1.75, mass=70.0, build="average", sex="male")
    segs = fig.segments
    assert sum(s.mass for s in segs.values()) == pytest.approx(70.0, abs=1e-9)
    assert set(segs) == set(dempster_segments(1.75, 70.0, "average"))
    info = fig.mass_info
    assert 0.045 < info["volume"] < 0.09 and info["skipped"] < 0.01 and not info["missing"]
    rep = {r["segment"]: r for r in mass_report(fig)}
    # the big limb segments land within a factor 1.6 of Dempster's fractions; the man's upper arm
    # within 2 (MakeHuman weights the deltoid and the armpit to the shoulder: 5.1 % against 2.8 %)
    for n in ("left_thigh", "left_shank", "left_upper_arm", "left_forearm", "head", "left_foot"):
        f = 2.0 if n == "left_upper_arm" else 1.6
        assert 1 / f < rep[n]["mesh"] / rep[n]["dempster"] < f, (n, rep[n])
    # inertia: symmetric, positive definite, triangle inequality (what MuJoCo checks)
    for s in segs.values():
        ev = np.linalg.eigvalsh(s.inertia)
        assert np.allclose(s.inertia, s.inertia.T) and ev.min() > 0
        assert ev[0] + ev[1] >= ev[2] * (1 - 1e-9)
    # the thigh's COM lies along its axis, about 40-50 % of the way down (Dempster 43 %)
    t = segs["left_thigh"]
    frac = np.dot(t.com - t.start, t.end - t.start) / np.dot(t.end - t.start, t.end - t.start)
    assert 0.3 < frac < 0.55
    # left and right are mirror images
    assert segs["left_thigh"].mass == pytest.approx(segs["right_thigh"].mass, rel=0.02)


def test_documented_examples_print_what_they_say():
    import doctest

    import figures.makehuman.body
    root = Path(__file__).resolve().parents[2]
    res = doctest.testfile(str(root / "docs" / "makehuman.md"), module_relative=False)
    assert res.attempted >= 4 and res.failed == 0
    res = doctest.testmod(figures.makehuman.body)
    assert res.attempted >= 2 and res.failed == 0
