# EE 368 Assignment #4, Q-1 (transcribed from the course's reference solutions).
#
# "The single-degree-of-freedom manipulator in Fig. Q-1 has total mass m = 1, with
# the center of mass at 1P_C = [2 0 0]^T, and has inertia tensor CI_1 = diag{1 2 2}.
# From rest at t = 0, the joint angle theta1 moves in accordance with the time
# function theta1(t) = b t + c t^2 in radians. Give the angular acceleration of the
# link and the linear acceleration of the center of mass in terms of frame {1} as
# a function of t."
#
# Assumptions (the figure is missing):
# - one revolute joint about Z0 = Z1, frame {1} attached to the link with X1
#   pointing from the axis to the centre of mass (so 1P_C = [2, 0, 0]);
# - gravity plays no part in the asked (kinematic) quantities, so none is given;
# - "from rest at t = 0" is not literally consistent with theta1_dot(0) = b; the
#   trajectory as written is used, with b and c any real constants.
# The reference solution writes the constants as B and C; the aliases below accept
# that notation.
id: seed-q1-one-link
title: "Q-1: one-link manipulator on a prescribed trajectory"
parameters:
  b: {description: "linear coefficient of theta1(t), rad/s"}
  c: {description: "quadratic coefficient of theta1(t), rad/s^2"}
aliases: {B: b, C: c}
joints:
  - {type: revolute, variable: theta1, alpha: 0, a: 0, d: 0, theta: theta1}
links:
  - {mass: 1, com: [2, 0, 0], inertia: [1, 2, 2]}
trajectory:
  theta1: "b*t + c*t**2"
questions:
  - {id: wd1, ask: angular_acceleration, link: 1, frame: 1, points: 2,
     title: "angular acceleration of the link, 1wd_1"}
  - {id: vdc1, ask: com_acceleration, link: 1, frame: 1, points: 3,
     title: "linear acceleration of the centre of mass, 1vd_C1"}
