#!/usr/bin/env bash
# The workflow on a real Slurm (docs/workflow.md, cluster recipe): install Debian's slurm-wlm + munge, start a
# single-node cluster on 127.0.0.1, run the test config through Snakemake's SLURM executor,
# check its outputs against a local run of the same config, prove from Slurm's own job
# record that the jobs ran under Slurm, and stop the daemons this script started.
#
#   tests/slurm/run.sh              the project's workflow (config/test.yaml, profiles/slurm)
#   tests/slurm/run.sh --throwaway  a tiny fan-out/gather Snakefile (checks the cluster only)
#
# Needs root (apt-get, daemons, /etc/slurm). Facts it relies on, checked on Debian's
# slurm-wlm: the config at the compiled-in /etc/slurm/slurm.conf, squeue as status command,
# MinJobAge >= 120 s, --slurm-no-account, a short first status check.
# Environment: GRANWAVES_VENV (default: <repo>/.venv), SLURM_TEST_TIMEOUT (s, default 1800),
# SLURM_TEST_KEEP=1 keeps the scratch folder, SLURM_TEST_OVERTIME (minutes a job may run past
# the runtime its rule requested, default 0: enforced as on a real cluster; UNLIMITED on a
# machine so loaded that the rules' estimates cannot hold), SLURM_TEST_LOCAL_RESULTS (the
# results root, results-tiny/, of a local run of config/test.yaml from the same source tree,
# compared instead of running the local run here).
set -euo pipefail

REPO=$(cd "$(dirname "$0")/../.." && pwd)
HERE="$REPO/tests/slurm"
VENV=${GRANWAVES_VENV:-$REPO/.venv}
TIMEOUT=${SLURM_TEST_TIMEOUT:-1800}
MODE=project
case "${1:-}" in
    "") ;;
    --throwaway) MODE=throwaway ;;
    *) echo "usage: $0 [--throwaway]" >&2; exit 2 ;;
esac
# Executor settings that a cluster without accounting needs (see the notes above); on the
# command line they override the profile's values.
SLURM_FLAGS=(--executor slurm --slurm-no-account --slurm-status-command squeue
             --slurm-init-seconds-before-status-checks 5)

log() { printf '[slurm-test %(%H:%M:%S)T] %s\n' -1 "$*"; }
die() { log "FAIL: $*"; exit 1; }

[[ $(id -u) -eq 0 ]] || die "needs root (apt-get, munged, slurmctld, slurmd, /etc/slurm)"
[[ -x "$VENV/bin/snakemake" ]] || die "no snakemake in $VENV (make install, or set GRANWAVES_VENV)"
export PATH="$VENV/bin:$PATH"
START=$SECONDS

# ---------------------------------------------------------------- install
if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    log "installing slurm-wlm and munge (apt-get)"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
        slurm-wlm munge >/dev/null
fi
[[ -s /etc/munge/munge.key ]] || die "/etc/munge/munge.key missing (the munge package creates it)"

# ---------------------------------------------------------------- cleanup (trap)
SCRATCH=$(mktemp -d /tmp/granwaves-slurm.XXXXXX)
STARTED_PIDFILES=()
CONF_BACKUP=""
cleanup() {
    local rc=$?
    # Cancel what is still queued or running on this test cluster (all of it is ours: it
    # was started with an empty state folder), so that no job outlives the daemons.
    if [[ -s $SCRATCH/slurmctld.pid ]] && squeue -h -o %i 2>/dev/null | grep -q .; then
        scancel --quiet --user=root 2>/dev/null || true
        for _ in $(seq 30); do squeue -h -o %i 2>/dev/null | grep -q . || break; sleep 0.5; done
    fi
    # Stop only what this script started, newest first, each by its own pid file.
    for ((i = ${#STARTED_PIDFILES[@]} - 1; i >= 0; i--)); do
        local pidfile=${STARTED_PIDFILES[i]}
        if [[ -s $pidfile ]]; then
            local pid; pid=$(<"$pidfile")
            kill "$pid" 2>/dev/null || true
            for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
        fi
    done
    if [[ -L /etc/slurm/slurm.conf && $(readlink /etc/slurm/slurm.conf) == "$SCRATCH/slurm.conf" ]]; then
        rm -f /etc/slurm/slurm.conf
    fi
    [[ -n $CONF_BACKUP ]] && mv -f "$CONF_BACKUP" /etc/slurm/slurm.conf
    if [[ ${SLURM_TEST_KEEP:-0} == 1 || $rc -ne 0 ]]; then
        log "scratch kept: $SCRATCH"
    else
        rm -rf "$SCRATCH"
    fi
    exit "$rc"
}
trap cleanup EXIT INT TERM

# ---------------------------------------------------------------- configure
HOST=$(hostname -s)
CPUS=$(nproc)
MEM_MB=$(awk '/MemTotal/ {print int($2 / 1024 * 0.8)}' /proc/meminfo)
mkdir -p "$SCRATCH/state" "$SCRATCH/spool"
sed -e "s|@HOST@|$HOST|g" -e "s|@SCRATCH@|$SCRATCH|g" -e "s|@CPUS@|$CPUS|g" \
    -e "s|@MEM_MB@|$MEM_MB|g" -e "s|@CTLD_PORT@|${SLURM_TEST_CTLD_PORT:-6817}|g" \
    -e "s|@SLURMD_PORT@|${SLURM_TEST_SLURMD_PORT:-6818}|g" \
    -e "s|@OVERTIME@|${SLURM_TEST_OVERTIME:-0}|g" \
    "$HERE/slurm.conf.in" > "$SCRATCH/slurm.conf"
mkdir -p /etc/slurm
if [[ -e /etc/slurm/slurm.conf || -L /etc/slurm/slurm.conf ]]; then
    CONF_BACKUP=$(mktemp /etc/slurm/slurm.conf.granwaves-backup.XXXXXX)
    mv -f /etc/slurm/slurm.conf "$CONF_BACKUP"
fi
# The compiled-in path: the jobstep plugin strips SLURM_CONF before its inner srun.
ln -s "$SCRATCH/slurm.conf" /etc/slurm/slurm.conf

# ---------------------------------------------------------------- start the daemons
# PID 1 is not systemd here: start them by hand.
if ! munge -n >/dev/null 2>&1; then
    mkdir -p /run/munge && chown munge:munge /run/munge && chmod 0755 /run/munge
    runuser -u munge -- /usr/sbin/munged --pid-file=/run/munge/granwaves-test.pid
    STARTED_PIDFILES+=(/run/munge/granwaves-test.pid)
    for _ in $(seq 50); do munge -n >/dev/null 2>&1 && break; sleep 0.1; done
fi
munge -n | unmunge >/dev/null || die "munge does not work"
pgrep -x slurmctld >/dev/null && die "a slurmctld is already running; stop it first"
pgrep -x slurmd >/dev/null && die "a slurmd is already running; stop it first"
slurmctld
STARTED_PIDFILES+=("$SCRATCH/slurmctld.pid")
slurmd -N "$HOST"
STARTED_PIDFILES+=("$SCRATCH/slurmd.pid")
for _ in $(seq 60); do
    state=$(sinfo -h -N -o '%T' 2>/dev/null || true)
    [[ $state == idle ]] && break
    sleep 0.5
done
[[ $state == idle ]] || die "node state '${state:-none}' after 30 s; see $SCRATCH/slurm*.log"
log "cluster up: $(sinfo -h -o '%P %D %c cpus %m MB %T') ($((SECONDS - START)) s)"

# ---------------------------------------------------------------- the workflow(s)
copy_tree() {  # the checkout's tracked and unignored files, without results or venvs
    mkdir -p "$2"
    (cd "$1" && git ls-files --cached --others --exclude-standard -z \
        | tar --null -T - -cf -) | tar -xf - -C "$2"
}

run_snakemake() {  # dir, log file, snakemake args...
    local dir=$1 logfile=$2; shift 2
    # SIGINT (not TERM) makes Snakemake cancel its Slurm jobs before it exits.
    (cd "$dir" && timeout -s INT -k 120 "$TIMEOUT" snakemake "$@") >"$logfile" 2>&1 || {
        tail -40 "$logfile"; die "snakemake failed in $dir (log: $logfile)"; }
}

if [[ $MODE == throwaway ]]; then
    WF="$SCRATCH/throwaway"
    mkdir -p "$WF"
    cat > "$WF/Snakefile" <<'SMK'
rule all:
    input: "gather.txt"
rule part:
    output: "part_{i}.txt"
    resources: runtime=2, mem_mb=100
    shell: "echo {wildcards.i} $SLURM_JOB_ID > {output}"
rule gather:
    input: expand("part_{i}.txt", i=range(4))
    output: "gather.txt"
    resources: runtime=2, mem_mb=100
    shell: "cat {input} > {output}"
SMK
    log "running the throwaway workflow through the SLURM executor"
    run_snakemake "$WF" "$SCRATCH/snakemake-slurm.log" --jobs 4 "${SLURM_FLAGS[@]}"
    [[ $(wc -l < "$WF/gather.txt") -eq 4 ]] || die "gather.txt does not hold the 4 parts"
    # Each part recorded the SLURM_JOB_ID it ran under: it must be a real one.
    awk '{ if ($2 == "") exit 1 }' "$WF/gather.txt" || die "a part ran outside Slurm"
    EXPECTED_JOBS=5
    RESULT_DIR=$WF
else
    for f in Snakefile config/test.yaml profiles/slurm/config.yaml profiles/local/config.yaml; do
        [[ -e "$REPO/$f" ]] || die "$f is missing: the project's workflow is not there yet"
    done
    # Two copies of the same tree; each run imports granwaves from its own copy (the venv's
    # editable install would follow the checkout, which may change during the test).
    copy_tree "$REPO" "$SCRATCH/slurm"
    copy_tree "$REPO" "$SCRATCH/local"
    log "running config/test.yaml through the SLURM executor"
    PYTHONPATH="$SCRATCH/slurm/src" run_snakemake "$SCRATCH/slurm" \
        "$SCRATCH/snakemake-slurm.log" --profile profiles/slurm --configfile config/test.yaml \
        "${SLURM_FLAGS[@]}"
    log "SLURM run done ($((SECONDS - START)) s so far)"
    # Every target of the workflow exists and is up to date: a dry run has nothing to do.
    (cd "$SCRATCH/slurm" && PYTHONPATH="$SCRATCH/slurm/src" \
        snakemake -n --configfile config/test.yaml) > "$SCRATCH/dry-run.log" 2>&1 \
        || die "dry run failed: $SCRATCH/dry-run.log"
    grep -q "Nothing to be done" "$SCRATCH/dry-run.log" \
        || die "the SLURM run left targets to make: $SCRATCH/dry-run.log"
    TINY_ROOT=results-tiny  # config/test.yaml's results_root
    LOCAL_RESULTS=${SLURM_TEST_LOCAL_RESULTS:-$SCRATCH/local/$TINY_ROOT}
    if [[ -z ${SLURM_TEST_LOCAL_RESULTS:-} ]]; then
        log "running config/test.yaml locally, for comparison"
        PYTHONPATH="$SCRATCH/local/src" run_snakemake "$SCRATCH/local" \
            "$SCRATCH/snakemake-local.log" --profile profiles/local --configfile config/test.yaml
    fi
    log "comparing the datasets and figures with the local run's ($LOCAL_RESULTS)"
    python "$HERE/compare_results.py" "$LOCAL_RESULTS" "$SCRATCH/slurm/$TINY_ROOT" \
        || die "the SLURM run's outputs differ from the local run's"
    EXPECTED_JOBS=$(grep -c "with SLURM jobid" "$SCRATCH/snakemake-slurm.log" || true)
    RESULT_DIR="$SCRATCH/slurm"
fi

# ---------------------------------------------------------------- proof: Slurm's own record
mapfile -t JOBIDS < <(grep -o "with SLURM jobid [0-9]*" "$SCRATCH/snakemake-slurm.log" \
                      | awk '{print $4}' | sort -un)
[[ ${#JOBIDS[@]} -ge 1 ]] || die "Snakemake submitted no job to Slurm"
[[ ${#JOBIDS[@]} -eq $EXPECTED_JOBS ]] \
    || die "${#JOBIDS[@]} Slurm jobs for $EXPECTED_JOBS Snakemake jobs"
for id in "${JOBIDS[@]}"; do
    grep -q "JobId=$id .*JobState=COMPLETED" "$SCRATCH/jobcomp.txt" \
        || die "job $id is not COMPLETED in Slurm's job-completion record"
    grep -q "JobId=$id" "$SCRATCH/slurmctld.log" || die "job $id is not in slurmctld's log"
done
log "Slurm's job-completion record (jobcomp/filetxt):"
sed -E 's/^(JobId=[0-9]+) .*(Name=[^ ]+) .*(JobState=[A-Z]+) .*(StartTime=[^ ]+) (EndTime=[^ ]+).*/  \1 \2 \3 \4 \5/' \
    "$SCRATCH/jobcomp.txt"
log "PASS: ${#JOBIDS[@]} Snakemake jobs ran under Slurm and completed ($((SECONDS - START)) s" \
    "in all; outputs checked in $RESULT_DIR)"
