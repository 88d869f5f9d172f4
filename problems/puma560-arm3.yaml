# PUMA 560 arm (joints 1-3: waist, shoulder, elbow) with SYMBOLIC parameters.
#
# SOURCE of the layout and of the sample ranges' centre values:
#   Armstrong, Khatib & Burdick 1986, "The Explicit Dynamic Model and Inertial
#   Parameters of the PUMA 560 Arm" (AKB), as given in Peter Corke's Robotics Toolbox
#   for MATLAB, petercorke/robotics-toolbox-matlab models/mdl_puma560akb.m. The same
#   source is used by problems/puma560.yaml; see that file for the full citation.
#
# UNITS: SI (m, kg, kg*m^2, m/s^2, rad).
#
# CONVENTION: modified DH (Craig), row i = (alpha_{i-1}, a_{i-1}, d_i, theta_i).
#
# KINEMATIC LAYOUT (Craig's book layout for the first three Puma rows):
#   rows (0, 0, 0, theta1), (-90deg, 0, 0, theta2), (0, a2, d3, theta3).
#   The AKB model splits the shoulder offset in two, d2 = 0.2435 and d3 = -0.0934. Here
#   it is one symbol d3 (~ 0.2435 - 0.0934 = 0.1501 m; Craig gives 0.15005 m), with
#   d2 = 0. Frames {0}, {1} and {3} are then identical to AKB's. Frame {2} has the same
#   axes but its origin is moved 0.2435 m along -Z2, back onto the joint-1 axis.
#   a2 ~ 0.4318 m (AKB and Craig agree).
#   a3 (~ 0.0203 m in Craig; -0.0203 in AKB's frames) is a_3. It belongs to row 4
#   (alpha_3, a_3, d_4, theta_4), so it appears nowhere in this three-joint model.
#   It is therefore not declared (robograde refuses declared parameters that are never used).
#   (Checked numerically: with the AKB values substituted, this layout and AKB's own
#   rows give the same M(q) and G(q) for links 1-3.)
#
# SYMBOLIC COM LAYOUT (a generalisation of AKB's numbers; components that are zero in
#   AKB stay zero):
#   link 1: AKB COM = [0, 0, 0] with m1 = 0 (AKB did not identify m1). We keep the
#           COM at the origin of {1}, on the joint-1 axis, with a positive symbol m1.
#           Such a COM never moves and gravity acts along the axis, so m1 (and Ixx1,
#           Iyy1) drop out of M, V and G. Only Izz1 appears, as in AKB.
#   link 2: AKB COM = [0.068, 0.006, -0.016] in AKB's {2}; in this {2} that is
#           [0.068, 0.006, 0.2275] (z moved by +0.2435) -> [x2c, y2c, z2c], all positive.
#   link 3: AKB COM = [0, -0.070, 0.014] in {3} -> [0, -y3c, z3c] with y3c, z3c > 0.
#           The COM sits y3c along -Y3, i.e. toward the wrist: the forearm points
#           along -Y3.
#   Inertias: diagonal about the COM, axes parallel to {i} (AKB gives no products of
#   inertia). Centre values: I1 = (0, 0, 0.35), I2 = (0.13, 0.524, 0.539),
#   I3 = (0.066, 0.0125, 0.066). For Izz3 the toolbox's standard-DH Puma suggests 0.086;
#   see the CAUTION in puma560.yaml. The sample range covers both values.
#   Motor/rotor inertias (Jm, gear ratios) are not part of this format and are left out.
#
# BASE FRAME: Z0 points vertically up along the joint-1 axis, so gravity = [0, 0, -g].
id: puma560-arm3
title: PUMA 560 arm, first three joints, symbolic parameters
convention: modified
parameters:
  # lengths [m]
  a2:   {positive: true, sample: [0.3, 0.5]}     # 0.4318
  d3:   {positive: true, sample: [0.1, 0.2]}     # 0.1501 (AKB d2 + d3); Craig: 0.15005
  # masses [kg]
  m1:   {positive: true, sample: [5, 20]}       # AKB: not identified (model uses 0); drops out of every answer
  m2:   {positive: true, sample: [10, 25]}      # 17.4
  m3:   {positive: true, sample: [2, 8]}        # 4.8
  # COM components [m]
  x2c:  {positive: true, sample: [0.03, 0.1]}    # 0.068
  y2c:  {positive: true, sample: [0.002, 0.02]}  # 0.006
  z2c:  {positive: true, sample: [0.15, 0.3]}    # 0.2275 = 0.2435 - 0.016
  y3c:  {positive: true, sample: [0.04, 0.1]}    # 0.070 (COM y-component is -y3c)
  z3c:  {positive: true, sample: [0.005, 0.03]}  # 0.014
  # principal inertias about the COM [kg m^2]
  Ixx1: {positive: true, sample: [0.05, 0.5]}    # AKB: 0 (not given); drops out
  Iyy1: {positive: true, sample: [0.05, 0.5]}    # AKB: 0 (not given); drops out
  Izz1: {positive: true, sample: [0.2, 0.5]}     # 0.35
  Ixx2: {positive: true, sample: [0.05, 0.25]}   # 0.13
  Iyy2: {positive: true, sample: [0.3, 0.7]}     # 0.524
  Izz2: {positive: true, sample: [0.3, 0.7]}     # 0.539
  Ixx3: {positive: true, sample: [0.03, 0.1]}    # 0.066
  Iyy3: {positive: true, sample: [0.005, 0.02]}  # 0.0125
  Izz3: {positive: true, sample: [0.03, 0.12]}   # 0.066 in mdl_puma560akb.m (0.086 per mdl_puma560.m)
  # gravity [m/s^2]
  g:    {positive: true, sample: [9.7, 9.9]}     # 9.81
joints:
  - {type: revolute, variable: theta1, alpha: 0,      a: 0,  d: 0,  theta: theta1}
  - {type: revolute, variable: theta2, alpha: -90deg, a: 0,  d: 0,  theta: theta2}
  - {type: revolute, variable: theta3, alpha: 0,      a: a2, d: d3, theta: theta3}
links:
  - {mass: m1, com: [0, 0, 0],          inertia: [Ixx1, Iyy1, Izz1]}
  - {mass: m2, com: [x2c, y2c, z2c],    inertia: [Ixx2, Iyy2, Izz2]}
  - {mass: m3, com: [0, -y3c, z3c],     inertia: [Ixx3, Iyy3, Izz3]}
gravity: [0, 0, -g]           # in {0}; Z0 up
tool: {position: [0, 0, 0]}   # the origin of frame {3} (on the elbow axis), for J0
questions:
  - {id: M, ask: mass_matrix, points: 4}
  - {id: V, ask: velocity_terms, points: 3}
  - {id: G, ask: gravity_terms, points: 3}
  - {id: J0, ask: jacobian, frame: 0, points: 2}
