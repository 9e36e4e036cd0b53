#!/usr/bin/env bash
# A mutation pass (docs/fuzzing.md, "Mutation passes"): each mutant of MUTANTS_FILE is applied to
# one line of the source tree, the test targets it names are built and run, and the file is
# restored; the pass says which mutants the tests killed and which survived.
#
#   scripts/mutation_pass.sh MUTANTS_FILE [ID ...]
#
# MUTANTS_FILE has one mutant a line, '#' lines and blank lines ignored:
#   ID|file|line|sed expression|test targets
# The sed expression is applied to that line alone (sed -i "LINE EXPR" FILE) and must change
# exactly that line (git diff --numstat: one line added, one removed), else the pass stops: a
# mutant that no longer applies is reported, not run. The expression may hold '|': the fields are
# split at the first three and the last '|'. The test targets are separated by blanks:
#   NAME        built (cmake --build --target NAME); if build/tests/NAME then exists, it is run
#               whole, and a failing, crashing or timed-out run kills the mutant;
#   ctest:REGEX run as `ctest -R REGEX` (Python and CLI tests that are not a gtest binary); their
#               build targets are named beside them.
# Given IDs, only those mutants run.
#
# The tree must be configured in build/ (BUILD_DIR overrides), and each file a mutant changes must
# have no uncommitted changes: it is restored with `git checkout -- FILE`, after each mutant and on
# an interrupt. Builds use one job (JOBS overrides), tests one at a time; each run is limited to
# TIMEOUT seconds (900). Logs go to BUILD_DIR/mutation/ID.log. CHECK_ONLY=1 applies, shows and
# restores each mutant without building anything. The exit status is 0 when every mutant run was
# killed, 1 when one survived, 2 on a usage error or a mutant that does not apply.
set -uo pipefail
cd "$(dirname "$0")/.."

if [ $# -lt 1 ] || [ ! -f "$1" ]; then
  echo "usage: scripts/mutation_pass.sh MUTANTS_FILE [ID ...]" >&2
  exit 2
fi
mutants=$1
shift
only=" $* "
build=${BUILD_DIR:-build}
jobs=${JOBS:-1}
limit=${TIMEOUT:-900}
if [ ! -f "$build/CMakeCache.txt" ]; then
  echo "mutation_pass.sh: $build is not configured (cmake -S . -B $build -G Ninja)" >&2
  exit 2
fi
logs=$build/mutation
mkdir -p "$logs"

mutated=""  # the file changed now, restored on any exit
restore() {
  if [ -n "$mutated" ]; then
    git checkout -- "$mutated"
    mutated=""
  fi
}
trap restore EXIT
trap 'echo "mutation_pass.sh: interrupted; restored" >&2; exit 130' INT TERM HUP

# The first failing tests of a log: gtest's FAILED lines, pytest's, ctest's, or the test running
# when a binary crashed or timed out.
failures() {
  local log=$1 names
  names=$(grep -E '^\[  FAILED  \] [A-Za-z_/]+\.[A-Za-z0-9_/]+' "$log" | sed -E 's/^\[  FAILED  \] ([^ ,]+).*/\1/' | awk '!seen[$0]++')
  [ -z "$names" ] && names=$(grep -E '^FAILED [^ ]+::' "$log" | sed -E 's/^FAILED [^:]*::([^ ]+).*/\1/' | awk '!seen[$0]++')
  [ -z "$names" ] && names=$(grep -E '^[[:space:]]+[0-9]+ - [^ ]+ \(' "$log" | sed -E 's/^[[:space:]]+[0-9]+ - ([^ ]+) .*/\1/' | awk '!seen[$0]++')
  if [ -z "$names" ]; then
    names=$(grep -E '^\[ RUN      \]' "$log" | tail -1 | sed -E 's/^\[ RUN      \] (.*)/\1 (did not finish)/')
  fi
  local count
  count=$(printf '%s\n' "$names" | grep -c .)
  if [ "$count" -gt 3 ]; then
    printf '%s' "$(printf '%s\n' "$names" | head -3 | paste -sd, - | sed 's/,/, /g') and $((count - 3)) more"
  else
    printf '%s' "$(printf '%s\n' "$names" | paste -sd, - | sed 's/,/, /g')"
  fi
}

total=0
killed=0
survivors=""
while IFS= read -r entry || [ -n "$entry" ]; do
  case "$entry" in '' | '#'*) continue ;; esac
  id=${entry%%|*}
  rest=${entry#*|}
  file=${rest%%|*}
  rest=${rest#*|}
  line=${rest%%|*}
  rest=${rest#*|}
  targets=${rest##*|}
  expr=${rest%|*}
  if [ "$only" != "  " ] && [[ "$only" != *" $id "* ]]; then continue; fi
  if [ ! -f "$file" ] || ! [[ "$line" =~ ^[0-9]+$ ]]; then
    echo "mutant $id: no file $file or no line number '$line'" >&2
    exit 2
  fi
  if ! git diff --quiet -- "$file" || ! git diff --cached --quiet -- "$file"; then
    echo "mutant $id: $file has uncommitted changes, which restoring it would lose" >&2
    exit 2
  fi
  mutated=$file
  sed -i "${line}${expr}" "$file"
  numstat=$(git diff --numstat -- "$file" | cut -f1,2)
  if [ "$numstat" != "1	1" ]; then
    echo "mutant $id: '${line}${expr}' does not change exactly line $line of $file (numstat '${numstat:-none}')" >&2
    exit 2
  fi
  if [ "${CHECK_ONLY:-0}" = 1 ]; then
    echo "$id $file:$line: $(git diff -U0 -- "$file" | grep '^+[^+]' | sed 's/^+[[:space:]]*//')"
    restore
    continue
  fi
  log=$logs/$id.log
  {
    echo "mutant $id: $file:$line $expr"
    git diff -U0 -- "$file"
  } >"$log"
  build_targets=""
  for t in $targets; do
    case "$t" in ctest:*) ;; *) build_targets="$build_targets $t" ;; esac
  done
  total=$((total + 1))
  result=survived
  # shellcheck disable=SC2086
  if [ -n "$build_targets" ] && ! cmake --build "$build" -j "$jobs" --target $build_targets >>"$log" 2>&1; then
    result="did not build"
  else
    for t in $targets; do
      status=0
      case "$t" in
        ctest:*)
          echo "== ctest -R ${t#ctest:}" >>"$log"
          timeout "$limit" ctest --test-dir "$build" -j1 --output-on-failure -R "${t#ctest:}" >>"$log" 2>&1 || status=$?
          ;;
        *)
          [ -x "$build/tests/$t" ] || continue
          echo "== $build/tests/$t" >>"$log"
          timeout "$limit" "$build/tests/$t" >>"$log" 2>&1 || status=$?
          ;;
      esac
      if [ "$status" -ne 0 ]; then
        case "$status" in
          124) how="timed out" ;;
          1 | 8) how="failed" ;;
          *) how="crashed (status $status)" ;;
        esac
        result="killed: $t $how"
      fi
    done
  fi
  restore
  case "$result" in
    killed*)
      killed=$((killed + 1))
      echo "$id $file:$line killed by $(failures "$log") [$log]"
      ;;
    *)
      survivors="$survivors $id"
      echo "$id $file:$line $result [$log]"
      ;;
  esac
done <"$mutants"

if [ "${CHECK_ONLY:-0}" = 1 ]; then
  echo "every mutant applies to its line alone"
  exit 0
fi
echo "killed $killed of $total${survivors:+; survived or not built:$survivors}"
[ "$killed" -eq "$total" ]
