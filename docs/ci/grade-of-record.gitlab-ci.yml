# robograde GRADE OF RECORD, in the course's private GitLab project (students are not members).
# Copy to .gitlab-ci.yml in the course project, which holds:
#   problems/*.yaml              the instructor's problems (the answer key: never in a student's project)
#   classroom/hw4-projects.txt   one student project a line: ee368-2026/hw4/USERNAME
#   classroom/roster.csv         robograde roster: id (the LMS's SIS id), name, login (the GitLab username)
#   classroom/canvas.csv         the Canvas gradebook export (Student, ID, SIS User ID, SIS Login ID, Section)
# Masked CI/CD variables: CLASS_READ_TOKEN (a group access token of ee368-2026/hw4 with read_repository),
# ROBOGRADE_SECRET (the course secret) and ROBOGRADE_RECORD_KEY (the key the shards sign their records
# with, so that the gradebook job can verify them; 64 hex digits).
#
# Run the pipeline from Build > Pipelines after the deadline (or from a pipeline schedule at the
# deadline): it grades what each student's default branch holds when it runs (commits: collected.csv).
stages: [collect, grade, gradebook]
default:
  image: python:3.11
variables:
  # the course's wheel and its sha256, which pip checks (put yours: sha256sum robograde-0.1.0-py3-none-any.whl)
  ROBOGRADE_WHEEL: https://course.example.edu/ee368/robograde-0.1.0-py3-none-any.whl#sha256=0000000000000000000000000000000000000000000000000000000000000000
  # the versions of sympy, numpy... robograde computes with, pinned (docs/ci/robograde-constraints.txt)
  ROBOGRADE_CONSTRAINTS: classroom/robograde-constraints.txt
  CLONE_BASE: $CI_SERVER_URL
workflow:
  rules:
    - if: $CI_PIPELINE_SOURCE == "web" || $CI_PIPELINE_SOURCE == "schedule"
collect:
  stage: collect
  script:
    - |
      auth="Authorization: Basic $(printf 'oauth2:%s' "$CLASS_READ_TOKEN" | base64 -w0)"
      mkdir -p class clones
      echo "student,project,commit" > collected.csv
      while read -r project; do
        [ -n "$project" ] || continue
        student="${project##*/}"
        if ! git -c "http.extraHeader=$auth" clone --quiet --depth 1 "$CLONE_BASE/$project.git" "clones/$student"; then
          echo "warning: cannot clone $project; $student is graded as having no submission"
          continue
        fi
        mkdir -p "class/$student"
        if git -C "clones/$student" cat-file -e HEAD:answers 2>/dev/null; then
          git -C "clones/$student" archive HEAD answers | tar -x -C "class/$student" --strip-components=1
          # a symbolic link stays a link (robograde refuses it, and lists it as not graded), never a copy of its target
          git -C "clones/$student" ls-tree -r HEAD answers | while read -r mode type object path; do
            if [ "$mode" = 120000 ]; then echo "warning: $project: $path is a symbolic link; it is not graded"; fi
          done
        else
          echo "warning: $project has no answers/ folder"
        fi
        echo "$student,$project,$(git -C "clones/$student" rev-parse HEAD)" >> collected.csv
      done < classroom/hw4-projects.txt
      # ONE tarball: how artifacts store links differs between runner versions; tar keeps links as
      # links and hidden files, for robograde to list as not graded
      tar -cf class.tar class
  artifacts:
    paths: [class.tar, collected.csv]
grade:
  stage: grade
  needs: [collect]
  parallel: 3
  before_script:
    - python -m pip install --constraint "$ROBOGRADE_CONSTRAINTS" "$ROBOGRADE_WHEEL"
    - tar -xf class.tar
    - export ROBOGRADE_CACHE_KEY_FILE="$(mktemp)"
    - printf '%s\n' "$ROBOGRADE_RECORD_KEY" > "$ROBOGRADE_CACHE_KEY_FILE"
  script:
    - robograde grade problems --submissions class --roster classroom/roster.csv --out "shards/$CI_NODE_INDEX" --shard "$CI_NODE_INDEX/$CI_NODE_TOTAL"
  artifacts:
    paths: [shards/]
gradebook:
  stage: gradebook
  needs: [grade]
  before_script:
    - python -m pip install --constraint "$ROBOGRADE_CONSTRAINTS" "$ROBOGRADE_WHEEL"
    - export ROBOGRADE_CACHE_KEY_FILE="$(mktemp)"
    - printf '%s\n' "$ROBOGRADE_RECORD_KEY" > "$ROBOGRADE_CACHE_KEY_FILE"
  script:
    - robograde merge shards/* --out out --junit out/junit.xml
    - robograde export out --lms canvas --roster classroom/canvas.csv --assignment "HW4" --missing zero -o out/canvas-hw4.csv
  artifacts:
    when: always
    paths: [out/]
    reports:
      junit: out/junit.xml
