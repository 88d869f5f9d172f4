"""The reference engine: pure functions from a :class:`~robograde.spec.Robot` to sympy matrices.

- :func:`newton_euler`, :func:`dynamics_ne`: Craig's iterative Newton-Euler, and M, V, G from it
- :func:`lagrange`: M, V, G from the Lagrangian (independent second formulation)
- :func:`transform`, :func:`rotation`, :func:`position`, :func:`link_vector`: kinematics in any frame
- :func:`jacobian`, :func:`jacobian_derivative`, :func:`cartesian_dynamics`
- :mod:`.numeric`: the same dynamics evaluated with numpy, without symbolic expressions
- :func:`reference`, :func:`answer_key`: the answer to each kind of question
"""

from .answers import AnswerKey, answer_key, expected_shape, reference
from .cartesian import cartesian_dynamics, generalized_inverse
from .jacobian import jacobian, jacobian_derivative
from .kinematics import link_vector, position, rotation, transform
from .lagrange import lagrange
from .newton_euler import dynamics_ne, link_motion, newton_euler
from .simplify import is_zero, tidy, trig_normal_form

__all__ = [
    "AnswerKey",
    "answer_key",
    "cartesian_dynamics",
    "dynamics_ne",
    "expected_shape",
    "generalized_inverse",
    "is_zero",
    "jacobian",
    "jacobian_derivative",
    "lagrange",
    "link_motion",
    "link_vector",
    "newton_euler",
    "position",
    "reference",
    "rotation",
    "tidy",
    "transform",
    "trig_normal_form",
]
