# robograde SELF-CHECK for a student's project on GitLab. Copy to .gitlab-ci.yml in each student's
# project (ee368-2026/hw4/USERNAME). Feedback on every push, NOT a grade: the student controls this
# project; the grade of record is computed by the course project (grade-of-record.gitlab-ci.yml).
#
# The project holds the sealed packs (no answer key inside), made by the instructor with
#   robograde seal problems/hw4-q1.yaml -o template/course/hw4-q1.rgpack
# and robograde is installed from the course's pinned wheel, never from the student's tree.
variables:
  # the course's wheel and its sha256, which pip checks (put yours: sha256sum robograde-0.1.0-py3-none-any.whl)
  ROBOGRADE_WHEEL: https://course.example.edu/ee368/robograde-0.1.0-py3-none-any.whl#sha256=0000000000000000000000000000000000000000000000000000000000000000
  # the versions of sympy, numpy... robograde computes with, pinned (docs/ci/robograde-constraints.txt)
  ROBOGRADE_CONSTRAINTS: course/robograde-constraints.txt
self-check:
  image: python:3.11
  before_script:
    - python -m pip install --constraint "$ROBOGRADE_CONSTRAINTS" "$ROBOGRADE_WHEEL"
    - STUDENT="${CI_PROJECT_PATH##*/}"
  script:
    - robograde check course/hw4-q1.rgpack answers/hw4-q1.yaml --student "$STUDENT" --no-color
    - robograde check course/hw4-q2.rgpack answers/hw4-q2.yaml --student "$STUDENT" --no-color
