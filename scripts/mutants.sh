#!/usr/bin/env bash
# Mutation checks, run by hand: does the test suite catch the plausible bugs of
# scripts/mutants.txt? Each mutant is applied to a scratch copy of the repository, the chosen
# test targets are run against it, and a table says which mutants were killed, by which test.
#
#   scripts/mutants.sh                      # every mutant of scripts/mutants.txt
#   scripts/mutants.sh jaumann-sign ...     # only these
#   scripts/mutants.sh --check              # only check that every original text occurs once
#
# Settings (environment):
#   MUTANTS_FILE     the mutant list (default scripts/mutants.txt)
#   MUTANTS_TARGETS  the test targets, `;`-separated target selections of `cargo test --release
#                    --workspace` (`--test NAME`, `--lib`, `--bins`), run in this order; a mutant's
#                    run stops at its first failing target (default: below). With --workspace the
#                    dependencies' features are those of CI, so all targets share one build of
#                    each crate (`-p NAME` would build sph-core again with other features)
#   MUTANTS_ALL=1    run every target for every mutant instead (to see all the tests that fail)
#   MUTANTS_SCRATCH  the scratch directory (default: a new one under /tmp; kept afterwards, with
#                    its target directory, so that a second run rebuilds little)
#   MUTANTS_TIMEOUT  seconds one target may take before it counts as failed (default 1800)
#   MUTANTS_SKIP_BASELINE=1  do not first check that the targets pass without a mutant
#
# The default targets are those of CI (`cargo test --release --workspace`) but for the slowest,
# tests/validation_taylor_bar.rs (about 4 minutes), ordered so that the quick, sharp tests come
# first. The scratch copy gets its own target directory, seeded from a copy of this worktree's
# target/release so that HDF5 (built from source) is not rebuilt. On 2 cores a mutant costs a
# rebuild of sph-core and of the test binaries (2 to 4 minutes) plus its tests: seconds when a
# quick target kills it, the whole selection (about 10 minutes) when it survives. The 21 mutants
# of the code before the pair-term architecture took 75 minutes (baseline included) in December
# 2026; on the 23 of today's list a mutant costs 3 to 4 minutes on a loaded machine.
#
# Every original text must occur exactly once in its file: the script stops before building
# anything when one does not (after a refactor moved the code, update scripts/mutants.txt).
set -euo pipefail

ROOT=$(cd "$(dirname "$0")/.." && pwd)
MUTANTS_FILE=${MUTANTS_FILE:-$ROOT/scripts/mutants.txt}
DEFAULT_TARGETS="--test validation_moving_frame_term;--test conservation_pair_terms;\
--test validation_strength;--test validation_conductivity;--lib;--test kernel_identities;\
--test formulation_identities;\
--test conservation;--test validation_sod;--test validation_moving_frame_3d;\
--test validation_elastic_wave;--test validation_block;--test galilean_invariance;\
--test parallel_determinism;--test regression_free_expansion;\
--test validation_gradient_correction;--test validation_artificial_stress;\
--test stability_rigid_motion;--test stability_hourglass;--test stability_tension;\
--test stability_lattice;--test stability_shocks;--test docs_cases;--test case_shapes_and_walls;\
--bins;--test cli;--test snapshot_format;--test convergence;--test scaling;--test stability_cli"
MUTANTS_TARGETS=${MUTANTS_TARGETS:-$DEFAULT_TARGETS}
MUTANTS_TIMEOUT=${MUTANTS_TIMEOUT:-1800}
IFS=';' read -r -a TARGETS <<<"$MUTANTS_TARGETS"

# Parses the mutant list; `check ROOT NAME...` verifies the originals, `apply DIR NAME` applies
# one mutant to the copy in DIR, `names` lists the names, `describe NAME` prints its description.
mutant_tool() {
    python3 - "$MUTANTS_FILE" "$@" <<'PYTHON'
import pathlib, sys

path, command, *args = sys.argv[1:]
mutants, current, section = [], None, None
for number, line in enumerate(pathlib.Path(path).read_text().splitlines(), 1):
    if current is None:
        if line.startswith("=== "):
            name, _, what = line[4:].partition(":")
            current = {"name": name.strip(), "what": what.strip(), "file": None,
                       "original": [], "replacement": [], "line": number}
            section = None
        elif line.strip() and not line.startswith("#"):
            sys.exit(f"{path}:{number}: text outside a mutant block: {line!r}")
        continue
    if line == "===":
        if current["file"] is None or not current["original"]:
            sys.exit(f"{path}:{current['line']}: mutant {current['name']} lacks a file or an original")
        mutants.append(current)
        current = None
    elif section is None and line.startswith("file: "):
        current["file"] = line[len("file: "):].strip()
    elif line == "--- original":
        section = "original"
    elif line == "--- replacement":
        section = "replacement"
    elif section is not None:
        current[section].append(line)
    else:
        sys.exit(f"{path}:{number}: unexpected line in mutant {current['name']}: {line!r}")
if current is not None:
    sys.exit(f"{path}: mutant {current['name']} is not closed with ===")
by_name = {m["name"]: m for m in mutants}
if len(by_name) != len(mutants):
    sys.exit(f"{path}: two mutants share a name")

def text(m, key):
    return "\n".join(m[key]) + "\n"

if command == "names":
    print(" ".join(m["name"] for m in mutants))
elif command == "describe":
    print(by_name[args[0]]["what"])
elif command == "check":
    root, names = pathlib.Path(args[0]), args[1:] or list(by_name)
    bad = []
    for name in names:
        if name not in by_name:
            bad.append(f"{name}: no such mutant in {path}")
            continue
        m = by_name[name]
        source = root / m["file"]
        count = source.read_text().count(text(m, "original")) if source.exists() else -1
        if count != 1:
            found = "the file does not exist" if count < 0 else f"the original text occurs {count} times"
            bad.append(f"{name}: in {m['file']} {found}, not once")
    if bad:
        sys.exit("mutants that no longer fit the code (update " + path + "):\n  " + "\n  ".join(bad))
elif command == "apply":
    root, name = pathlib.Path(args[0]), args[1]
    m = by_name[name]
    source = root / m["file"]
    content = source.read_text()
    assert content.count(text(m, "original")) == 1, name
    source.write_text(content.replace(text(m, "original"), text(m, "replacement")))
    print(m["file"])
PYTHON
}

CHECK_ONLY=0
if [[ ${1:-} == --check ]]; then
    CHECK_ONLY=1
    shift
fi
if [[ $# -gt 0 ]]; then
    NAMES=("$@")
else
    read -r -a NAMES <<<"$(mutant_tool names)"
fi
mutant_tool check "$ROOT" "${NAMES[@]}"
echo "${#NAMES[@]} mutants, each original text found exactly once"
if [[ $CHECK_ONLY == 1 ]]; then
    exit 0
fi

SCRATCH=${MUTANTS_SCRATCH:-$(mktemp -d /tmp/sph-mutants.XXXXXX)}
PRISTINE=$SCRATCH/pristine
WORK=$SCRATCH/repo
LOGS=$SCRATCH/logs
mkdir -p "$PRISTINE" "$WORK" "$LOGS"
echo "scratch: $SCRATCH"
# The working tree as it is (tracked and new files, not the ignored ones: no target/, .venv/).
rm -rf "$PRISTINE" "$WORK"
mkdir -p "$PRISTINE" "$WORK"
(cd "$ROOT" && git ls-files -z --cached --others --exclude-standard | tar --null -T - -cf -) | tar -xf - -C "$PRISTINE"
cp -a "$PRISTINE/." "$WORK/"
# Newer than anything built in the scratch target before (by an earlier run, with a mutant in
# it), so that cargo rebuilds the workspace's crates from these sources.
find "$WORK" -type f -exec touch {} +
export CARGO_TARGET_DIR=$SCRATCH/target
if [[ ! -d $CARGO_TARGET_DIR/release && -d $ROOT/target/release ]]; then
    echo "seeding $CARGO_TARGET_DIR from $ROOT/target/release"
    mkdir -p "$CARGO_TARGET_DIR"
    cp -a "$ROOT/target/release" "$CARGO_TARGET_DIR/release"
fi

# Every test binary of the workspace at once (for the baseline).
build_targets() {
    (cd "$WORK" && cargo test --release --workspace --no-run) >"$1" 2>&1
}

# Runs the targets in order; prints "killed|survived", the unit separator US, and the first
# failing target with its failing tests.
US=$'\x1f'
run_targets() {
    local label=$1 failed="" t log words status tests
    for t in "${TARGETS[@]}"; do
        read -r -a words <<<"$t"
        log=$LOGS/$label.${t//[^A-Za-z0-9_]/_}.log
        status=0
        (cd "$WORK" && timeout "$MUTANTS_TIMEOUT" cargo test --release --workspace "${words[@]}") >"$log" 2>&1 ||
            status=$?
        if [[ $status != 0 ]]; then
            tests=$(sed -n 's/^test \(.*\) \.\.\. FAILED$/\1/p' "$log" | head -3 | paste -sd, -)
            [[ $status == 124 ]] && tests="(timed out after $MUTANTS_TIMEOUT s) $tests"
            grep -q "^error: could not compile" "$log" && tests="(does not compile) $tests"
            failed+="${failed:+; }$t: ${tests:-(see $log)}"
            if [[ ${MUTANTS_ALL:-0} != 1 ]]; then
                break
            fi
        fi
    done
    if [[ -n $failed ]]; then
        printf 'killed%s%s\n' "$US" "$failed"
    else
        printf 'survived%s\n' "$US"
    fi
}

START=$(date +%s)
if [[ ${MUTANTS_SKIP_BASELINE:-0} != 1 ]]; then
    echo "baseline: building and running ${#TARGETS[@]} targets without a mutant"
    build_targets "$LOGS/baseline.build.log" || { echo "the baseline does not build: $LOGS/baseline.build.log"; exit 1; }
    baseline=$(run_targets baseline)
    if [[ $baseline != survived* ]]; then
        echo "the tests fail without a mutant: ${baseline#*$US}"
        exit 1
    fi
    echo "baseline passes ($(( $(date +%s) - START )) s)"
fi

RESULTS=()
for name in "${NAMES[@]}"; do
    t0=$(date +%s)
    file=$(mutant_tool apply "$WORK" "$name")
    echo "[$name] $(mutant_tool describe "$name") ($file)"
    # Each target builds what it needs: a mutant that the first targets kill costs only their
    # build.
    result=$(run_targets "$name")
    seconds=$(( $(date +%s) - t0 ))
    echo "  ${result%%"$US"*}: ${result#*"$US"} (${seconds} s)"
    RESULTS+=("$name$US$result$US$seconds")
    # Back to the original (a fresh modification time, so that the next build sees the change).
    cp "$PRISTINE/$file" "$WORK/$file"
done

echo
printf '| %-36s | %-8s | %s |\n' "mutant" "result" "first failing test(s)"
printf '|%s|%s|%s|\n' "--------------------------------------" "----------" "------------------------"
survivors=0
for row in "${RESULTS[@]}"; do
    IFS=$US read -r name result tests seconds <<<"$row"
    [[ $result == survived ]] && survivors=$((survivors + 1))
    printf '| %-36s | %-8s | %s |\n' "$name" "$result" "${tests:--}"
done
echo
echo "${#RESULTS[@]} mutants, $survivors survived, $(( $(date +%s) - START )) s; logs in $LOGS"
[[ $survivors == 0 ]]
