# Unimation PUMA 560, all six joints, numeric parameters.
#
# SOURCE (every number in this file comes from this one model):
#   B. Armstrong, O. Khatib and J. Burdick, "The Explicit Dynamic Model and
#   Inertial Parameters of the PUMA 560 Arm", Proc. IEEE Int. Conf. Robotics
#   and Automation, 1986 (AKB), as transcribed by Peter Corke in the Robotics
#   Toolbox for MATLAB:
#     petercorke/robotics-toolbox-matlab  models/mdl_puma560akb.m  (the p560m model,
#     'modified' DH, named 'Puma560-AKB')
#   The same numbers appear in the toolbox's older copies: puma560akb.m (RTB 7/8,
#   e.g. Trass3r/rmvt-robot puma560akb.m) and the early Python port
#   petercorke/robotics-toolbox-python robot/puma560akb.py (Lara Tobar & Corke).
#   Kinematics, masses, COMs and inertias are all taken from that model, so the
#   COM positions and inertia axes refer to the same frames as the DH rows below.
#
# UNITS: SI. Lengths in m, masses in kg, inertias in kg*m^2, g in m/s^2, angles in rad.
#
# CONVENTION: modified DH (Craig). Row i = (alpha_{i-1}, a_{i-1}, d_i, theta_i);
#   the toolbox's MDH recursion (@SerialLink/rne_mdh.m) is Craig's, so
#   link.r = ^iP_{C_i} (the COM in frame {i}) and link.I is the inertia about the COM,
#   axes parallel to {i}, which is what this format takes.
#
# KINEMATICS: AKB's frames, not the ones in Craig's book. Craig gives a2 = 0.4318,
#   a3 = 0.0203, d3 = 0.15005, d4 = 0.4318. The AKB model puts the shoulder offset
#   in two pieces, d2 = 0.2435 and d3 = -0.0934 (which add up to 0.1501), and has
#   a3 = -0.0203, d4 = 0.4331. Its twists from joint 4 on are the negatives of Craig's
#   (alpha3 = +90deg, alpha4 = -90deg, alpha5 = +90deg). The AKB COM/inertia data are
#   expressed in these AKB frames, so we use the AKB rows unchanged and do not mix
#   in Craig's numbers.
#
# BASE FRAME: Z0 points vertically UP along the joint-1 axis, and {0} is at shoulder
#   height (d1 = 0; the pedestal is not modelled). Evidence: the toolbox's default
#   gravity is [0;0;9.81], the base acceleration used in Craig's "accelerate the base
#   upward" trick. The model's pose qr = [0 -90deg 90deg 0 0 0] is documented as
#   "ready pose, arm up", and with these rows it does put the upper arm and forearm
#   along +Z0. So gravity, given as an acceleration in {0}, is [0, 0, -9.81].
#   (Check: at q = 0 this model gives a static joint-2 gravity torque of about 37 N*m.)
#
# LEFT OUT (not part of this format):
#   - motor/rotor (armature) inertias Jm = 291e-6, 409e-6, 299e-6, 35e-6, 35e-6, 35e-6
#     and gear ratios G = -62.6111, 107.815, -53.7063, 76.0364, 71.923, 76.686.
#     Their reflected inertia G^2*Jm would add to the diagonal of M. It is NOT included.
#   - friction (the AKB model lists viscous and Coulomb friction as "unknown").
#   - off-diagonal (product) inertias: the AKB model gives them all as 0.
#
# ASSUMPTIONS / NOTES ON PARTICULAR VALUES:
#   - Link 1 mass: AKB do not identify m1. Link 1 only turns about its own vertical
#     axis, so m1 has no effect once its inertia is taken about that axis. The source
#     sets m1 = 0 with COM at the origin of {1} and Izz1 = 0.35 (Ixx1 = Iyy1 = 0).
#     We use those values. So link 1 contributes only Izz1 = 0.35 to M(1,1).
#   - Link 3 inertia: the source gives [Ixx, Iyy, Izz] = [0.066, 0.0125, 0.066] and we
#     use it as given. CAUTION: the toolbox's standard-DH Puma (models/mdl_puma560.m,
#     Corke & Armstrong-Helouvry) lists link 3 as [0.066, 0.086, 0.0125]. Its comments
#     say that for links 3-5 the Y and Z axes are swapped relative to AKB. Swapping back
#     gives Izz3 = 0.086, and that swap matches links 4 and 5 exactly. So Izz3 = 0.066
#     here may be a transcription slip in mdl_puma560akb.m. We could not check it
#     against the AKB paper's own table.
#   - Wrist links 4-6: AKB estimated these from the wrist's mass and outside dimensions
#     (thin shells), not by taking the wrist apart to measure each link.
#   - tool: not needed (no Jacobian question). Frame {6} is at the wrist centre.
id: puma560
title: PUMA 560 (Armstrong-Khatib-Burdick 1986 parameters), six joints with gravity
convention: modified
joints:
  #  alpha_{i-1}      a_{i-1}     d_i          theta_i         (source: mdl_puma560akb.m, Link([theta d a alpha sigma],'modified'))
  - {type: revolute, variable: theta1, alpha: 0,       a: 0,       d: 0,       theta: theta1}
  - {type: revolute, variable: theta2, alpha: -90deg,  a: 0,       d: 0.2435,  theta: theta2}
  - {type: revolute, variable: theta3, alpha: 0,       a: 0.4318,  d: -0.0934, theta: theta3}
  - {type: revolute, variable: theta4, alpha: 90deg,   a: -0.0203, d: 0.4331,  theta: theta4}
  - {type: revolute, variable: theta5, alpha: -90deg,  a: 0,       d: 0,       theta: theta5}
  - {type: revolute, variable: theta6, alpha: 90deg,   a: 0,       d: 0,       theta: theta6}
links:
  # mass [kg]; com = ^iP_{C_i} [m] in frame {i}; inertia = diag(Ixx, Iyy, Izz) [kg m^2] about the COM, axes parallel to {i}
  - {mass: 0,    com: [0, 0, 0],              inertia: [0, 0, 0.35]}             # link 1: m1 not identified by AKB; source uses 0 (see notes)
  - {mass: 17.4, com: [0.068, 0.006, -0.016], inertia: [0.13, 0.524, 0.539]}     # link 2 (upper arm)
  - {mass: 4.8,  com: [0, -0.070, 0.014],     inertia: [0.066, 0.0125, 0.066]}   # link 3 (forearm); Izz3 as in source, see CAUTION above
  - {mass: 0.82, com: [0, 0, -0.019],         inertia: [0.0018, 0.0018, 0.0013]} # link 4; source: 1.8e-3, 1.8e-3, 1.3e-3
  - {mass: 0.34, com: [0, 0, 0],              inertia: [0.0003, 0.0003, 0.0004]} # link 5; source: .3e-3, .3e-3, .4e-3
  - {mass: 0.09, com: [0, 0, 0.032],          inertia: [0.00015, 0.00015, 0.00004]}  # link 6; source: .15e-3, .15e-3, .04e-3
gravity: [0, 0, -9.81]        # in {0}; Z0 points up (see BASE FRAME above)
questions:
  - {id: M, ask: mass_matrix, points: 4}
  - {id: V, ask: velocity_terms, points: 3}
  - {id: G, ask: gravity_terms, points: 3}
  - {id: tau, ask: joint_torques, points: 2}
