#!/usr/bin/env bash
# CI step: the study pipeline run through a real single-node SLURM cluster writes the same tables,
# byte for byte, as a local `--cores 2` run (the published checksums of its configuration), and a
# failing rule fails a SLURM run (toy workflow).
#
#   bash .ci/slurm/run_ci_step.sh [SNAKEMAKE CONFIG ARGS...]   (default: --configfile .ci/slurm/config.yaml,
#   every rule of the study at the smallest size: the step proves SLURM, not the science)
#
# The configuration arguments must not contain --config: the step adds `--config results_dir=PATH`
# (a second --config would replace the first). Environment:
#   CI_SLURM_STEP_TIMEOUT  seconds for the whole step (default 720)
#   PIPELINE_SNAKEFILE     Snakefile to run (default: workflow/Snakefile or Snakefile, whichever exists)
#   REQUIRED_TABLES        tables that must exist in both results dirs (default "metrics.csv stats/comparisons.csv")
#   SLURM_CI_STATE         state dir of up.sh/down.sh
# Exit status 0 only when every check passed; non-zero with a reason otherwise (no pipeline yet,
# SLURM not installable or not coming up, a run failing or timing out, tables differing).
set -uo pipefail

HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
cd "$ROOT" || exit 1
STEP_TIMEOUT=${CI_SLURM_STEP_TIMEOUT:-720}
REQUIRED=${REQUIRED_TABLES:-metrics.csv stats/comparisons.csv}
START=$(date +%s)
DEADLINE=$((START + STEP_TIMEOUT))
if [ $# -gt 0 ]; then CONFIG=("$@"); else CONFIG=(--configfile .ci/slurm/config.yaml); fi

say() { echo "ci-slurm: $*"; }
fail() { echo "ci-slurm: FAIL: $*" >&2; exit 1; }

# Run "$@" with what is left of the step's time budget; 124 means it ran out.
bounded() {
    local left=$((DEADLINE - $(date +%s)))
    [ "$left" -gt 0 ] || return 124
    timeout --kill-after=20 "$left" "$@"
}

# Run snakemake (log to $WORK/$1.log), print its wall time, return its exit status.
run_snakemake() {
    local name=$1 t0 rc
    shift
    t0=$(date +%s)
    bounded snakemake "$@" >"$WORK/$name.log" 2>&1
    rc=$?
    say "$name: exit $rc after $(($(date +%s) - t0)) s (log $WORK/$name.log)"
    [ $rc -eq 124 ] || [ $rc -eq 137 ] && say "$name: timed out: the step's budget of ${STEP_TIMEOUT} s ran out"
    return $rc
}

show_log() { echo "--- last lines of $WORK/$1.log" >&2; tail -n 40 "$WORK/$1.log" >&2; }

# --- the pipeline must exist before anything is started
SNAKEFILE=${PIPELINE_SNAKEFILE:-}
if [ -z "$SNAKEFILE" ]; then
    for f in workflow/Snakefile Snakefile; do [ -f "$f" ] && { SNAKEFILE=$f; break; }; done
fi
[ -n "$SNAKEFILE" ] && [ -f "$SNAKEFILE" ] \
    || fail "no pipeline Snakefile (workflow/Snakefile or Snakefile) in $ROOT yet: nothing to run on SLURM"
after_configfile=false
for arg in "${CONFIG[@]}"; do
    case "$arg" in
        --config) fail "do not pass --config: the step sets --config results_dir=PATH itself" ;;
        --configfile | --configfiles) after_configfile=true ;;
        -*) after_configfile=false ;;
        *) if $after_configfile && [ ! -f "$arg" ]; then
               fail "configuration file $arg not found: nothing to run on SLURM"
           fi ;;
    esac
done

WORK=$(mktemp -d /tmp/ergimit-slurm-ci.XXXXXX)
finish() {
    local rc=$?
    bash "$HERE/down.sh"
    say "step wall time $(($(date +%s) - START)) s (budget ${STEP_TIMEOUT} s), exit $rc; outputs in $WORK"
    exit $rc
}
trap finish EXIT
trap 'fail "interrupted"' INT TERM
say "pipeline $SNAKEFILE, configuration: ${CONFIG[*]}; work dir $WORK"

# --- cluster
bounded bash "$HERE/up.sh"
rc=$?
[ $rc -eq 124 ] && fail "SLURM did not come up within the step's ${STEP_TIMEOUT} s"
[ $rc -eq 0 ] || fail "SLURM could not be installed or did not come up (reason above)"

# --- the study through SLURM, compiled for this CPU from an empty numba cache with NumPy's AVX2 loops
# switched off (docs/engine.md, "Bit-for-bit on every machine"); the jobs inherit the step's
# environment. Its tables must be byte for byte the published ones of its configuration
# (.ci/slurm/config.sha256, written from a local `--cores 2` run with the package's generic target), so
# one run proves both that SLURM writes a local run's tables and that the host's compiled arithmetic
# gives the same bits. Another configuration (arguments) has no published checksums: it is run locally
# too and the two runs' tables are compared.
HOST_CPU=$(python -c "import llvmlite.binding as llvm; print(llvm.get_host_cpu_name())")
export NUMBA_CPU_NAME=$HOST_CPU NUMBA_CACHE_DIR="$WORK/numba-cache-host" NPY_DISABLE_CPU_FEATURES=X86_V3
say "slurm run: NUMBA_CPU_NAME=$HOST_CPU, empty cache $NUMBA_CACHE_DIR, NPY_DISABLE_CPU_FEATURES=X86_V3"
run_snakemake slurm -s "$SNAKEFILE" --profile profiles/slurm "${CONFIG[@]}" --config "results_dir=$WORK/results-slurm" \
    || { show_log slurm; fail "the SLURM run (--profile profiles/slurm) failed"; }
submitted=$(grep -c "has been submitted with SLURM jobid" "$WORK/slurm.log")
[ "$submitted" -gt 0 ] || fail "the SLURM run submitted no job (outputs outside results_dir already up to date?)"
say "slurm: $submitted jobs went through SLURM"
compiled=$(find "$NUMBA_CACHE_DIR" -name '*.nbi' 2>/dev/null | wc -l)
[ "$compiled" -gt 0 ] || fail "the SLURM jobs did not compile into $NUMBA_CACHE_DIR: they did not run with the step's environment"
say "slurm: the jobs compiled $compiled functions for $HOST_CPU"

if [ $# -eq 0 ]; then
    bounded python -m ergimit verify "$WORK/results-slurm" --checksums "$HERE/config.sha256" \
        || fail "the SLURM run's tables differ from the published ones of .ci/slurm/config.yaml (if a change of the \
study's numbers is meant, regenerate them: snakemake --cores 2 --configfile .ci/slurm/config.yaml --config \
results_dir=R && python -m ergimit verify R --write .ci/slurm/config.sha256)"
else
    unset NUMBA_CPU_NAME NUMBA_CACHE_DIR NPY_DISABLE_CPU_FEATURES
    run_snakemake local -s "$SNAKEFILE" --cores 2 "${CONFIG[@]}" --config "results_dir=$WORK/results-local" \
        || { show_log local; fail "the local run (--cores 2) failed"; }
    require=()
    for t in $REQUIRED; do require+=(--require "$t"); done
    python "$HERE/compare_tables.py" "$WORK/results-local" "$WORK/results-slurm" "${require[@]}" \
        || fail "the SLURM run's tables differ from the local run's"
fi
unset NUMBA_CPU_NAME NUMBA_CACHE_DIR NPY_DISABLE_CPU_FEATURES

# --- a failing rule must fail a SLURM run, and the output must name it
run_snakemake toy-fail -s "$HERE/toy/Snakefile" --profile profiles/slurm --directory "$WORK/toy-fail" \
    --configfile "$HERE/toy/config.yaml" --config fail=true "results_dir=$WORK/toy-fail/results"
rc=$?
[ $rc -eq 124 ] || [ $rc -eq 137 ] && { show_log toy-fail; fail "the toy run with a failing rule timed out instead of failing"; }
[ $rc -ne 0 ] || { show_log toy-fail; fail "the toy run with a failing rule exited 0"; }
grep -q "Error in rule deliberate_failure" "$WORK/toy-fail.log" \
    || { show_log toy-fail; fail "the toy run failed (exit $rc) without naming the failing rule deliberate_failure"; }
say "toy run with rule deliberate_failure failed as it must (exit $rc, rule named in the output)"
say "all checks passed"
