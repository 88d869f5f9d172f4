"""robograde: grade and check robot-manipulator dynamics coursework (Craig conventions)."""

__version__ = "0.1.0"
