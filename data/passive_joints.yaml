# Passive joint properties of the relaxed body, for the ragdoll (dynamics.passive_joints, used by
# `kinetoscope simulate --mode passive` only: tracking keeps the model's own damping and no springs).
#
# Angles in DEGREES in the formulas below (as the sources print them), moments in N m, positive in
# the direction named by `moment`. Each curve is applied to a "tendon": a fixed linear combination
# of our DOFs (`angle`: [[dof, coefficient], ...], our DOF signs, degrees), as MuJoCo fixed tendons
# with dead-band springs (a piecewise-linear fit of the curve, knots every `knot_step_deg`).
#
# Sources:
#   riener_edrich: Riener R, Edrich T (1999) "Identification of passive elastic joint moments in the
#     lower extremities", J Biomech 32:539-544, the double-exponential model of their Table 2:
#       M = sum_k s_k exp(a_k + sum_j b_kj phi_j) + c
#     phi_H hip flexion +, phi_K knee flexion +, phi_A ankle PLANTAR flexion + (the paper's sign;
#     our ankle.flexion is dorsiflexion +, hence the -1 in `angle`); hip and knee moments are
#     flexing +, the ankle's plantar-flexing +. The coefficients as reprinted in the public
#     implementation used by Miller et al. 2012 (sprinting). Its knee's hyperextension term reads
#     exp(2.220 - 1.50 phi_K); we use -0.150 (the term then acts over the first ~15 deg of flexion,
#     not the first 1.5 deg; our knee cannot hyperextend, so the term only matters near 0 deg).
#     Adjacent joints of the bi-articular terms are held at `adjacent` (deg): the curves are
#     mono-articular sections of the paper's coupled model (the hamstrings' hip-knee coupling is
#     the joint group `left/right hamstrings` in dynamics.groups instead).
#   anderson: the exponential limit moments M = k1 exp(k2 (q - t2)) + k3 exp(k4 (q - t1)) (q in
#     RADIANS here), Anderson FC (1999) PhD thesis, Univ. of Texas at Austin, Table G.2 / Anderson &
#     Pandy (2001) J Biomech Eng 123:381-390, with the parameter values (hip adduction and rotation,
#     trunk extension, bending and rotation) of Falisse A et al. (2019) "Rapid predictive
#     simulations with complex musculoskeletal models ..." J R Soc Interface 16:20190402 (their
#     3dpredictsim PassiveMomentsData.m).
# Damping: the same linear damping for every joint, 0.1 N m s/rad, as in the passive joint torques
# of Falisse et al. 2019 (relaxed muscle is lightly damped: this is NOT the tracking model's
# simulation damping, which is 2-14 N m s/rad).
# Joints without a literature curve (arms, neck, head, toes, clavicles, hip tilt) keep their
# per-DOF range limits and the damping only.
damping_Nms_per_rad: 0.1
# every DOF also keeps an armature (rotor inertia, kg m^2) for the explicit integrator; the model's
# own (dynamics.model.build_model's armature) is used.
knot_step_deg: 10.0
# the fitted springs' slope is capped here (explicit springs need sqrt(k / I) * h well below 1; the
# group limits, soft constraints, take over at the ends of the range), N m / rad
max_stiffness_Nm_per_rad: 300.0
curves:
  left hip flexion:
    model: riener_edrich
    angle: [[left_thigh.flexion, 1.0], [left_hip.flexion, -1.0]]   # femur on pelvis, flexion +
    moment: flexion
    variable: phi_H
    adjacent: {phi_K: 0.0}
    range_deg: [-30.0, 125.0]
    terms: [[1.0, 1.4655, {phi_K: -0.0034, phi_H: -0.0750}], [-1.0, 1.3403, {phi_K: -0.0226, phi_H: 0.0305}]]
    constant: 8.072
  right hip flexion:
    model: riener_edrich
    angle: [[right_thigh.flexion, 1.0], [right_hip.flexion, -1.0]]
    moment: flexion
    variable: phi_H
    adjacent: {phi_K: 0.0}
    range_deg: [-30.0, 125.0]
    terms: [[1.0, 1.4655, {phi_K: -0.0034, phi_H: -0.0750}], [-1.0, 1.3403, {phi_K: -0.0226, phi_H: 0.0305}]]
    constant: 8.072
  left knee flexion:
    model: riener_edrich
    angle: [[left_knee.flexion, 1.0]]
    moment: flexion
    variable: phi_K
    adjacent: {phi_H: 0.0, phi_A: 0.0}
    range_deg: [0.0, 130.0]
    terms: [[1.0, 1.800, {phi_A: -0.0460, phi_K: -0.0352, phi_H: 0.0217}],
            [-1.0, -3.971, {phi_A: -0.0004, phi_K: 0.0495, phi_H: -0.0128}],
            [1.0, 2.220, {phi_K: -0.150}]]
    constant: -4.820
  right knee flexion:
    model: riener_edrich
    angle: [[right_knee.flexion, 1.0]]
    moment: flexion
    variable: phi_K
    adjacent: {phi_H: 0.0, phi_A: 0.0}
    range_deg: [0.0, 130.0]
    terms: [[1.0, 1.800, {phi_A: -0.0460, phi_K: -0.0352, phi_H: 0.0217}],
            [-1.0, -3.971, {phi_A: -0.0004, phi_K: 0.0495, phi_H: -0.0128}],
            [1.0, 2.220, {phi_K: -0.150}]]
    constant: -4.820
  left ankle:
    model: riener_edrich
    angle: [[left_ankle.flexion, -1.0]]   # plantar flexion +
    moment: plantar flexion
    variable: phi_A
    adjacent: {phi_K: 0.0}
    range_deg: [-20.0, 45.0]
    terms: [[1.0, 2.1016, {phi_A: -0.0843, phi_K: -0.0176}], [-1.0, -7.9763, {phi_A: 0.1949, phi_K: 0.0008}]]
    constant: -1.792
  right ankle:
    model: riener_edrich
    angle: [[right_ankle.flexion, -1.0]]
    moment: plantar flexion
    variable: phi_A
    adjacent: {phi_K: 0.0}
    range_deg: [-20.0, 45.0]
    terms: [[1.0, 2.1016, {phi_A: -0.0843, phi_K: -0.0176}], [-1.0, -7.9763, {phi_A: 0.1949, phi_K: 0.0008}]]
    constant: -1.792
  left hip adduction:
    model: anderson
    angle: [[left_thigh.pivot, 1.0]]
    range_deg: [-45.0, 45.0]
    k: [-0.03, 14.94, 0.03, -14.94]
    theta: [-0.5, 0.5]
  right hip adduction:
    model: anderson
    angle: [[right_thigh.pivot, 1.0]]
    range_deg: [-45.0, 45.0]
    k: [-0.03, 14.94, 0.03, -14.94]
    theta: [-0.5, 0.5]
  left hip rotation:
    model: anderson
    angle: [[left_thigh.twist, 1.0]]
    range_deg: [-45.0, 45.0]
    k: [-0.03, 14.94, 0.03, -14.94]
    theta: [-0.92, 0.92]
  right hip rotation:
    model: anderson
    angle: [[right_thigh.twist, 1.0]]
    range_deg: [-45.0, 45.0]
    k: [-0.03, 14.94, 0.03, -14.94]
    theta: [-0.92, 0.92]
  trunk extension:
    model: anderson
    # the five vertebrae together, extension + (our flexion is forward +)
    angle: [[vertebra_1.flexion, -1.0], [vertebra_2.flexion, -1.0], [vertebra_3.flexion, -1.0],
            [vertebra_4.flexion, -1.0], [vertebra_5.flexion, -1.0]]
    range_deg: [-80.0, 25.0]
    k: [-0.35, 30.72, 0.25, -20.36]
    theta: [-0.5235987755982988, 0.17]
  trunk bending:
    model: anderson
    angle: [[vertebra_1.pivot, 1.0], [vertebra_2.pivot, 1.0], [vertebra_3.pivot, 1.0],
            [vertebra_4.pivot, 1.0], [vertebra_5.pivot, 1.0]]
    range_deg: [-30.0, 30.0]
    k: [-0.25, 20.36, 0.25, -20.36]
    theta: [-0.3490658503988659, 0.3490658503988659]
  trunk rotation:
    model: anderson
    angle: [[vertebra_1.twist, 1.0], [vertebra_2.twist, 1.0], [vertebra_3.twist, 1.0],
            [vertebra_4.twist, 1.0], [vertebra_5.twist, 1.0]]
    range_deg: [-30.0, 30.0]
    k: [-0.25, 20.36, 0.25, -20.36]
    theta: [-0.3490658503988659, 0.3490658503988659]
