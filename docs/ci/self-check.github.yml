# robograde SELF-CHECK for a student's repository (GitHub Classroom template repository).
# Copy to .github/workflows/self-check.yml in the template. Feedback on every push, NOT a grade:
# the student controls this repository and this workflow; the grade of record is computed by the
# course repository (grade-of-record.github.yml), where students cannot write.
#
# The template holds the sealed packs (no answer key inside), made by the instructor with
#   robograde seal problems/hw4-q1.yaml -o template/course/hw4-q1.rgpack
# and robograde is installed from the course's pinned wheel, never from the student's tree.
name: robograde self-check
on:
  push:
  workflow_dispatch:
permissions:
  contents: read
env:
  # the course's wheel and its sha256, which pip checks (put yours: sha256sum robograde-0.1.0-py3-none-any.whl)
  ROBOGRADE_WHEEL: https://course.example.edu/ee368/robograde-0.1.0-py3-none-any.whl#sha256=0000000000000000000000000000000000000000000000000000000000000000
  # the versions of sympy, numpy... robograde computes with, pinned (docs/ci/robograde-constraints.txt)
  ROBOGRADE_CONSTRAINTS: course/robograde-constraints.txt
  ASSIGNMENT_PREFIX: hw4-
jobs:
  self-check:
    runs-on: ubuntu-latest
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        with:
          python-version: "3.11"
      - name: Install the course's robograde (pinned)
        run: python -m pip install --constraint "$ROBOGRADE_CONSTRAINTS" "$ROBOGRADE_WHEEL"
      - name: The student this repository belongs to (GitHub Classroom names it hw4-USERNAME)
        run: |
          repository="${GITHUB_REPOSITORY#*/}"
          echo "STUDENT=${repository#"$ASSIGNMENT_PREFIX"}" >> "$GITHUB_ENV"
      - name: Self-check hw4-q1 (feedback, not a grade)
        run: robograde check course/hw4-q1.rgpack answers/hw4-q1.yaml --student "$STUDENT" --no-color
      - name: Self-check hw4-q2 (feedback, not a grade)
        if: always()
        run: robograde check course/hw4-q2.rgpack answers/hw4-q2.yaml --student "$STUDENT" --no-color
