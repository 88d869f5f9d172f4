# robograde GRADE OF RECORD, in the course's private repository (students cannot write to it).
# Copy to .github/workflows/grade-of-record.yml in the course repository, which holds:
#   problems/*.yaml            the instructor's problems (the answer key: never in a student's repository)
#   classroom/hw4-repos.txt    one student repository a line: ORG/hw4-USERNAME (GitHub Classroom's names)
#   classroom/roster.csv       robograde roster: id (the LMS's SIS id), name, login (the GitHub username)
#   classroom/canvas.csv       the Canvas gradebook export (Student, ID, SIS User ID, SIS Login ID, Section)
# Repository secrets: CLASSROOM_TOKEN (reads the students' repositories), ROBOGRADE_SECRET (the course
# secret, for problems that vary per student) and ROBOGRADE_RECORD_KEY (the key the shards sign their
# records with, so that the gradebook job can verify them; 64 hex digits).
#
# Run it from the Actions tab after the deadline (or on a schedule at the deadline): it grades what
# each student's default branch holds when it runs, and lists the commits in collected.csv.
name: robograde grade of record
on:
  workflow_dispatch:
permissions:
  contents: read
env:
  # the course's wheel and its sha256, which pip checks (put yours: sha256sum robograde-0.1.0-py3-none-any.whl)
  ROBOGRADE_WHEEL: https://course.example.edu/ee368/robograde-0.1.0-py3-none-any.whl#sha256=0000000000000000000000000000000000000000000000000000000000000000
  # the versions of sympy, numpy... robograde computes with, pinned (docs/ci/robograde-constraints.txt)
  ROBOGRADE_CONSTRAINTS: classroom/robograde-constraints.txt
  ASSIGNMENT_PREFIX: hw4-
jobs:
  collect:
    runs-on: ubuntu-latest
    steps:
      - uses: actions/checkout@v4
      - name: Collect each student's answers/ (the student id is the repository name minus the prefix)
        env:
          CLASSROOM_TOKEN: ${{ secrets.CLASSROOM_TOKEN }}
          CLONE_BASE: ${{ github.server_url }}
        run: |
          auth="AUTHORIZATION: basic $(printf 'x-access-token:%s' "$CLASSROOM_TOKEN" | base64 -w0)"
          mkdir -p class clones
          echo "student,repository,commit" > collected.csv
          while read -r repository; do
            [ -n "$repository" ] || continue
            name="${repository#*/}"
            student="${name#"$ASSIGNMENT_PREFIX"}"
            if ! git -c "http.extraHeader=$auth" clone --quiet --depth 1 "$CLONE_BASE/$repository.git" "clones/$student"; then
              echo "::warning::cannot clone $repository; $student is graded as having no submission"
              continue
            fi
            mkdir -p "class/$student"
            if git -C "clones/$student" cat-file -e HEAD:answers 2>/dev/null; then
              git -C "clones/$student" archive HEAD answers | tar -x -C "class/$student" --strip-components=1
              # a symbolic link stays a link (robograde refuses it, and lists it as not graded), never a copy of its target
              git -C "clones/$student" ls-tree -r HEAD answers | while read -r mode type object path; do
                if [ "$mode" = 120000 ]; then echo "::warning::$repository: $path is a symbolic link; it is not graded"; fi
              done
            else
              echo "::warning::$repository has no answers/ folder"
            fi
            echo "$student,$repository,$(git -C "clones/$student" rev-parse HEAD)" >> collected.csv
          done < classroom/hw4-repos.txt
          # ONE tarball: upload-artifact would store a copy of each link's target instead of the link,
          # and leave out hidden files (answers/.q1.yaml); tar keeps both for robograde to list
          tar -cf class.tar class
      - uses: actions/upload-artifact@v4
        with:
          name: class
          path: |
            class.tar
            collected.csv
  grade:
    needs: collect
    runs-on: ubuntu-latest
    strategy:
      fail-fast: false
      matrix:
        shard: [1, 2, 3]
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        with:
          python-version: "3.11"
      - name: Install the course's robograde (pinned)
        run: python -m pip install --constraint "$ROBOGRADE_CONSTRAINTS" "$ROBOGRADE_WHEEL"
      - uses: actions/download-artifact@v4
        with:
          name: class
          path: .
      - name: Unpack the class as collected (links stay links, hidden files stay)
        run: tar -xf class.tar
      - name: The course's record-signing key
        env:
          ROBOGRADE_RECORD_KEY: ${{ secrets.ROBOGRADE_RECORD_KEY }}
        run: |
          key="$(mktemp)"
          printf '%s\n' "$ROBOGRADE_RECORD_KEY" > "$key"
          echo "ROBOGRADE_CACHE_KEY_FILE=$key" >> "$GITHUB_ENV"
      - name: Grade shard ${{ matrix.shard }} of ${{ strategy.job-total }}
        env:
          ROBOGRADE_SECRET: ${{ secrets.ROBOGRADE_SECRET }}
          SHARD: ${{ matrix.shard }}
          SHARDS: ${{ strategy.job-total }}
        run: robograde grade problems --submissions class --roster classroom/roster.csv --out "out-$SHARD" --shard "$SHARD/$SHARDS"
      - uses: actions/upload-artifact@v4
        with:
          name: shard-${{ matrix.shard }}
          path: out-${{ matrix.shard }}/
  gradebook:
    needs: grade
    runs-on: ubuntu-latest
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        with:
          python-version: "3.11"
      - name: Install the course's robograde (pinned)
        run: python -m pip install --constraint "$ROBOGRADE_CONSTRAINTS" "$ROBOGRADE_WHEEL"
      - uses: actions/download-artifact@v4
        with:
          pattern: shard-*
          path: shards
      - name: The course's record-signing key
        env:
          ROBOGRADE_RECORD_KEY: ${{ secrets.ROBOGRADE_RECORD_KEY }}
        run: |
          key="$(mktemp)"
          printf '%s\n' "$ROBOGRADE_RECORD_KEY" > "$key"
          echo "ROBOGRADE_CACHE_KEY_FILE=$key" >> "$GITHUB_ENV"
      - name: Merge the shards
        run: robograde merge shards/shard-* --out out --junit out/junit.xml
      - name: The Canvas gradebook import (no submission after the deadline is 0)
        run: robograde export out --lms canvas --roster classroom/canvas.csv --assignment "HW4" --missing zero -o out/canvas-hw4.csv
      - if: always()
        uses: actions/upload-artifact@v4
        with:
          name: gradebook
          path: out/
