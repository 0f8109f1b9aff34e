#!/usr/bin/env bash
# The Slurm profile (tools/workflow/profiles/slurm) checked against a real Slurm: brings up a
# private one-node cluster (MariaDB, munge, slurmdbd, slurmctld, slurmd, all started by hand as
# background processes, configured in a temp folder through SLURM_CONF), and then
#
#   1. runs the tiny sweep locally (no Slurm) and through the Slurm profile with the pinned
#      executor plugin (tools/workflow/requirements-slurm.txt), checks that every workflow job
#      but the localrules went through sbatch and completed, and that sweep.csv (and every
#      other result file) is byte-identical to the local run's;
#   2. (unless SLURM_CHECK_TIMELIMIT=0) runs one long shear job of the tiny sweep (longer t_max,
#      1 minute of runtime) through the profile, so that Slurm kills it at its time limit, and
#      checks that it was resubmitted with twice the runtime, resumed from its checkpoint, and
#      ended with files byte-identical to an uninterrupted local run.
#
# On exit (also on failure or Ctrl-C) it cancels what is left in its queue, stops every daemon
# it started by PID, and removes its temp folder. It needs root (slurmd), the Debian packages
# slurm-wlm, slurmdbd, slurm-wlm-mysql-plugin, munge and mariadb-server (apt), and touches
# nothing under /etc: no service/systemctl, no policy-rc.d. Not run in CI (it needs those
# packages; on a loaded 2-core box about 5 minutes for check 1, 25-65 for check 2).
#
#   sudo bash tools/workflow/slurm-check.sh        (needs target/release/softdyn; builds nothing)
#
# Environment:
#   SOFTDYN=PATH              the binary (default target/release/softdyn)
#   SLURM_CHECK_VENV=DIR      a venv with the pinned Snakemake and Slurm plugin (made there, or
#                             reused when it already has the pins); default: a temp venv
#   SLURM_CHECK_TIMELIMIT=0   skip check 2 (the time-limit kill and resume)
#   SLURM_CHECK_TMAX=T        t_max of the check-2 run (default 2500 t_St: ~2 min of CPU)
#   SLURM_CHECK_PORT_BASE=P   ports P..P+3 for slurmctld, slurmd, slurmdbd, MariaDB (16817)
#   SLURM_CHECK_KEEP=1        keep the temp folder (configs, daemon logs, both runs)
#   PYTHON=python3            the interpreter a new venv is made from (3.11 or newer)
# Prints one line per check and `slurm-check: N passed, M failed`; exits non-zero on a failure.
set -euo pipefail

# --- settings --------------------------------------------------------------------------------
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cd "$ROOT"
WF="$ROOT/tools/workflow"
SOFTDYN="${SOFTDYN:-$ROOT/target/release/softdyn}"
PYTHON="${PYTHON:-python3}"
PORT_BASE="${SLURM_CHECK_PORT_BASE:-16817}"
PORT_CTLD=$PORT_BASE
PORT_SLURMD=$((PORT_BASE + 1))
PORT_DBD=$((PORT_BASE + 2))
PORT_DB=$((PORT_BASE + 3))
TIMELIMIT_CHECK="${SLURM_CHECK_TIMELIMIT:-1}"
TMAX="${SLURM_CHECK_TMAX:-2500}"
TL_RETRIES=8 # check 2: attempts of 1, 2, ..., 9 minutes at most
CLUSTER=softdyncheck
# The profile's commented-out examples, uncommented in the copy used here (as a user would):
# the test cluster has exactly that account and partition.
ACCOUNT=myproject
PARTITION=compute
NODE="$(hostname -s)"
CPUS="$(nproc)"
TINY="$WF/sweeps/tiny.yaml"

passed=0
failed=0
failures=()
SECONDS=0
say() { printf '[slurm-check %4ds] %s\n' "$SECONDS" "$*"; }
ok() { passed=$((passed + 1)); printf '  ok    %s\n' "$*"; }
bad() {
    failed=$((failed + 1))
    failures+=("$*")
    printf '  FAIL  %s\n' "$*"
}

# --- clean-up on exit: cancel jobs, stop our daemons by PID, remove the temp folder ----------
W=""                 # the private temp folder (made below)
DAEMONS=()           # "name:pid", in start order; stopped in reverse order
# Each daemon runs in the foreground of a background job, so $! is the daemon's own PID.
start() { # start NAME LOGFILE COMMAND...: start a daemon in the background, record its PID
    local name="$1" log="$2"
    shift 2
    "$@" > "$log" 2>&1 < /dev/null &
    DAEMONS+=("$name:$!")
}
daemon_pid() { # the PID of a started daemon, or nothing
    local e
    for e in "${DAEMONS[@]}"; do
        if [ "${e%%:*}" = "$1" ]; then echo "${e#*:}"; fi
    done
}
daemon_alive() { local pid; pid="$(daemon_pid "$1")"; [ -n "$pid" ] && kill -0 "$pid" 2> /dev/null; }
cleanup() {
    local rc=$? entry name pid i
    set +e
    trap - EXIT INT TERM
    if [ -n "$W" ] && [ -f "$W/etc/slurm.conf" ] && daemon_alive slurmctld; then
        mapfile -t left < <(squeue -h -o %i 2> /dev/null)
        if [ "${#left[@]}" -gt 0 ]; then
            say "cancelling ${#left[@]} job(s) left in the queue: ${left[*]}"
            scancel "${left[@]}" 2> /dev/null
            for _ in $(seq 1 30); do
                [ -z "$(squeue -h -o %i 2> /dev/null)" ] && break
                sleep 1
            done
        fi
    fi
    for ((i = ${#DAEMONS[@]} - 1; i >= 0; i--)); do
        entry="${DAEMONS[$i]}"
        name="${entry%%:*}"
        pid="${entry#*:}"
        if kill -0 "$pid" 2> /dev/null; then
            kill -TERM "$pid" 2> /dev/null
            for _ in $(seq 1 100); do
                kill -0 "$pid" 2> /dev/null || break
                sleep 0.2
            done
            if kill -0 "$pid" 2> /dev/null; then
                echo "  $name (pid $pid) ignored SIGTERM for 20 s: SIGKILL"
                kill -KILL "$pid" 2> /dev/null
            fi
            wait "$pid" 2> /dev/null
        fi
        if kill -0 "$pid" 2> /dev/null; then
            echo "  could not stop $name (pid $pid)"
        else
            echo "  $name (pid $pid) stopped"
        fi
    done
    if [ -n "$W" ] && [ -d "$W" ]; then
        if [ "${SLURM_CHECK_KEEP:-0}" = 1 ]; then
            echo "  kept $W"
        else
            rm -rf "$W"
        fi
    fi
    exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

finish() {
    echo
    say "summary"
    [ -n "${venv_s:-}" ] && echo "  venv                ${venv_s}"
    [ -n "${up_s:-}" ] && echo "  bring-up            ${up_s} s (mariadbd, munged, slurmdbd, slurmctld, slurmd)"
    [ -n "${local_s:-}" ] && echo "  tiny sweep, local   ${local_s} s (--cores $CPUS)"
    [ -n "${slurm_s:-}" ] && echo "  tiny sweep, Slurm   ${slurm_s} s (${slurm_jobs:-?} sbatch jobs)"
    [ -n "${tl_local_s:-}" ] && echo "  time-limit run, local  ${tl_local_s} s (t_max $TMAX)"
    [ -n "${tl_slurm_s:-}" ] && echo "  time-limit run, Slurm  ${tl_slurm_s} s (${tl_attempts:-?})"
    for f in "${failures[@]}"; do echo "  failed: $f"; done
    echo "slurm-check: $passed passed, $failed failed"
    if [ "$failed" -ne 0 ]; then exit 1; fi
    exit 0
}
die() {
    bad "$*"
    finish
}

# --- preconditions ---------------------------------------------------------------------------
if [ "$(id -u)" -ne 0 ]; then die "run as root (slurmd must start job steps as any user)"; fi
for tool in mariadb-install-db mariadbd mariadb mariadb-admin munged slurmdbd slurmctld slurmd \
    sacctmgr sbatch srun sacct squeue sinfo scontrol; do
    command -v "$tool" > /dev/null || die "no $tool on PATH (apt-get install slurm-wlm slurmdbd slurm-wlm-mysql-plugin munge mariadb-server)"
done
if [ ! -x "$SOFTDYN" ]; then
    die "no executable softdyn at $SOFTDYN: build it with 'cargo build --release -p softdyn-cli' or set SOFTDYN (this script builds nothing)"
fi
port_in_use() { (exec 3<> "/dev/tcp/127.0.0.1/$1") 2> /dev/null; }
for p in "$PORT_CTLD" "$PORT_SLURMD" "$PORT_DBD" "$PORT_DB"; do
    if port_in_use "$p"; then die "port $p is in use: set SLURM_CHECK_PORT_BASE to a free range"; fi
done
say "softdyn: $SOFTDYN ($("$SOFTDYN" --version)); $(slurmctld -V); node $NODE, $CPUS CPUs"

# --- the private temp folder -----------------------------------------------------------------
W="$(mktemp -d "${TMPDIR:-/tmp}/softdyn-slurm-check.XXXXXX")"
mkdir -p "$W"/{etc,munge,run,log,spool/ctld,spool/d,db}
chmod 0711 "$W" "$W/munge" # munged: the socket's folders searchable by all, writable by root only
export SLURM_CONF="$W/etc/slurm.conf" # every Slurm command and daemon reads this one
say "temp folder $W"

# --- snakemake and the pinned Slurm plugin in a venv -----------------------------------------
SMK_PIN="$(grep -E '^snakemake==' "$WF/requirements.txt" | head -n 1 | cut -d= -f3)"
PLUGIN_PIN="$(grep -E '^snakemake-executor-plugin-slurm==' "$WF/requirements-slurm.txt" | head -n 1 | cut -d= -f3)"
VENV="${SLURM_CHECK_VENV:-$W/venv}"
plugin_version() {
    "$VENV/bin/python" -c 'from importlib.metadata import version; print(version("snakemake-executor-plugin-slurm"))' 2> /dev/null || true
}
if [ "$("$VENV/bin/snakemake" --version 2> /dev/null || true)" = "$SMK_PIN" ] \
    && [ "$(plugin_version)" = "$PLUGIN_PIN" ]; then
    venv_s="reused $VENV"
    ok "snakemake $SMK_PIN and snakemake-executor-plugin-slurm $PLUGIN_PIN already in $VENV"
else
    say "installing snakemake $SMK_PIN + snakemake-executor-plugin-slurm $PLUGIN_PIN into $VENV"
    t0=$SECONDS
    [ -x "$VENV/bin/pip" ] || "$PYTHON" -m venv "$VENV" || die "'$PYTHON -m venv $VENV' failed"
    "$VENV/bin/pip" install --quiet --disable-pip-version-check -r "$WF/requirements-slurm.txt" \
        || die "pip install -r tools/workflow/requirements-slurm.txt failed (is PyPI reachable?)"
    [ "$(plugin_version)" = "$PLUGIN_PIN" ] || die "the Slurm plugin is not $PLUGIN_PIN after pip install"
    venv_s="$((SECONDS - t0)) s (pip install -r requirements-slurm.txt into $VENV)"
    ok "installed the pinned snakemake and Slurm plugin in $((SECONDS - t0)) s"
fi
# The jobs (sbatch --export=ALL) run the same snakemake. In each job the jobstep plugin runs
# the rule under `srun`, with every SLURM_* variable but the job's ids removed, SLURM_CONF
# included: that srun would look for /etc/slurm/slurm.conf. An srun first on PATH puts our
# SLURM_CONF back (a cluster with its slurm.conf in /etc, or configless, needs no such thing).
mkdir -p "$W/bin"
printf '#!/bin/sh\nSLURM_CONF=%s exec %s "$@"\n' "$SLURM_CONF" "$(command -v srun)" > "$W/bin/srun"
chmod 0755 "$W/bin/srun"
export PATH="$W/bin:$VENV/bin:$PATH"
SNAKEMAKE="$VENV/bin/snakemake"
PY="$VENV/bin/python"

# --- config files: munge key, slurm.conf, slurmdbd.conf --------------------------------------
# Connections to slurmdbd take their munge socket from AccountingStoragePass, not AuthInfo.
# No cgroup.conf: proctrack/linuxproc, task/none and jobacct_gather/none use no cgroups (and
# work in containers). AccountingStoreFlags=job_comment keeps the plugin's --comment (the
# rule name) for sacct below.
DB_PASS="$(od -An -tx1 -N16 /dev/urandom | tr -d ' \n')"
MUNGE_SOCK="$W/munge/munged.sock"
if command -v mungekey > /dev/null; then
    mungekey --create --keyfile="$W/munge/munge.key" > /dev/null
else
    dd if=/dev/urandom of="$W/munge/munge.key" bs=1024 count=1 status=none
fi
chmod 0400 "$W/munge/munge.key"
cat > "$W/etc/slurm.conf" << EOF
ClusterName=$CLUSTER
SlurmctldHost=$NODE(127.0.0.1)
SlurmctldPort=$PORT_CTLD
SlurmdPort=$PORT_SLURMD
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$MUNGE_SOCK
CredType=cred/munge
StateSaveLocation=$W/spool/ctld
SlurmdSpoolDir=$W/spool/d
SlurmctldPidFile=$W/run/slurmctld.pid
SlurmdPidFile=$W/run/slurmd.pid
SlurmctldLogFile=$W/log/slurmctld.log
SlurmdLogFile=$W/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
MpiDefault=none
SwitchType=switch/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU_Memory
SlurmdParameters=config_overrides
AccountingStorageType=accounting_storage/slurmdbd
AccountingStorageHost=127.0.0.1
AccountingStoragePort=$PORT_DBD
AccountingStoragePass=$MUNGE_SOCK
AccountingStorageEnforce=associations
AccountingStoreFlags=job_comment
JobCompType=jobcomp/none
ReturnToService=2
KillWait=5
MinJobAge=300
NodeName=$NODE NodeAddr=127.0.0.1 CPUs=$CPUS RealMemory=4000 State=UNKNOWN
PartitionName=$PARTITION Nodes=$NODE Default=YES MaxTime=INFINITE State=UP
EOF
# slurmdbd reads slurmdbd.conf beside SLURM_CONF; it must be private to SlurmUser.
cat > "$W/etc/slurmdbd.conf" << EOF
AuthType=auth/munge
AuthInfo=socket=$MUNGE_SOCK
DbdHost=localhost
DbdAddr=127.0.0.1
DbdPort=$PORT_DBD
SlurmUser=root
PidFile=$W/run/slurmdbd.pid
LogFile=$W/log/slurmdbd.log
StorageType=accounting_storage/mysql
StorageHost=127.0.0.1
StoragePort=$PORT_DB
StorageUser=slurm
StoragePass=$DB_PASS
StorageLoc=slurm_acct_db
EOF
chmod 0600 "$W/etc/slurmdbd.conf"

# --- start the daemons -----------------------------------------------------------------------
wait_for() { # wait_for NAME SECONDS COMMAND...: until COMMAND succeeds, or fail with NAME's log
    local name="$1" secs="$2" t_end=$((SECONDS + $2))
    shift 2
    while [ "$SECONDS" -lt "$t_end" ]; do
        if timeout 10 "$@" > /dev/null 2>&1; then return 0; fi
        if ! daemon_alive "$name"; then break; fi
        sleep 0.5
    done
    tail -n 20 "$W/log/$name.log" "$W/log/$name.out" 2> /dev/null
    die "$name did not come up (logs above, in $W/log/)"
}
t_up=$SECONDS

# MariaDB: a fresh data folder, TCP on 127.0.0.1 only, no option files of the system.
say "mariadbd on 127.0.0.1:$PORT_DB"
mariadb-install-db --no-defaults --datadir="$W/db" --user=root --skip-test-db \
    --auth-root-authentication-method=socket > "$W/log/mariadb-install.log" 2>&1 \
    || { tail -n 20 "$W/log/mariadb-install.log"; die "mariadb-install-db failed"; }
start mariadbd "$W/log/mariadbd.out" mariadbd --no-defaults --user=root --datadir="$W/db" \
    --socket="$W/run/mysqld.sock" --pid-file="$W/run/mariadbd.pid" --port="$PORT_DB" \
    --bind-address=127.0.0.1 --skip-name-resolve --log-error="$W/log/mariadbd.log" \
    --innodb-buffer-pool-size=64M --innodb-use-native-aio=0
wait_for mariadbd 60 mariadb-admin --no-defaults --socket="$W/run/mysqld.sock" -u root ping
mariadb --no-defaults --socket="$W/run/mysqld.sock" -u root << EOF
CREATE USER 'slurm'@'127.0.0.1' IDENTIFIED BY '$DB_PASS';
GRANT ALL ON slurm_acct_db.* TO 'slurm'@'127.0.0.1';
EOF

# munge: our own key and socket (the system's munged, if any, is left alone).
say "munged on $MUNGE_SOCK"
start munged "$W/log/munged.out" munged --foreground --key-file="$W/munge/munge.key" \
    --socket="$MUNGE_SOCK" --pid-file="$W/run/munged.pid" --log-file="$W/log/munged.log" \
    --seed-file="$W/munge/munged.seed"
wait_for munged 30 bash -c "munge -S '$MUNGE_SOCK' -n | unmunge -S '$MUNGE_SOCK'"

# slurmdbd, then the cluster, account and user in it (before slurmctld, which enforces
# associations: a job without a valid account is refused, as on most clusters).
say "slurmdbd on 127.0.0.1:$PORT_DBD"
start slurmdbd "$W/log/slurmdbd.out" slurmdbd -D
wait_for slurmdbd 60 sacctmgr -n list cluster
sacctmgr -i add cluster "$CLUSTER" > /dev/null
sacctmgr -i add account "$ACCOUNT" Cluster="$CLUSTER" Description="slurm-check" > /dev/null
sacctmgr -i add user root Account="$ACCOUNT" DefaultAccount="$ACCOUNT" Cluster="$CLUSTER" > /dev/null
sacctmgr -n -P list association cluster="$CLUSTER" user=root format=account | grep -qx "$ACCOUNT" \
    || die "sacctmgr: user root has no association with account $ACCOUNT"

# slurmctld and slurmd; the node must come up idle.
say "slurmctld on :$PORT_CTLD, slurmd on :$PORT_SLURMD"
start slurmctld "$W/log/slurmctld.out" slurmctld -D -i
wait_for slurmctld 60 scontrol ping
start slurmd "$W/log/slurmd.out" slurmd -D
wait_for slurmd 90 bash -c "[ \"\$(sinfo -h -n '$NODE' -o %T)\" = idle ]"
up_s=$((SECONDS - t_up))
ok "one-node Slurm up in $up_s s: $(sinfo -h -o '%P %D %T %c CPUs' | head -n 1), account $ACCOUNT"
for e in "${DAEMONS[@]}"; do echo "        ${e%%:*} pid ${e#*:}"; done

# --- the profile, with account and partition set ---------------------------------------------
# A copy of profiles/slurm/config.yaml with its commented slurm_account / slurm_partition
# lines uncommented (the plugin cannot guess the account, docs/workflow.md); nothing else
# changes. The copy fails loudly if the profile no longer has those lines.
PROFILE="$W/profile"
mkdir -p "$PROFILE"
sed -E \
    -e "s|^( *)# *slurm_account: *\"$ACCOUNT\"|\1slurm_account: \"$ACCOUNT\"|" \
    -e "s|^( *)# *slurm_partition: *\"$PARTITION\"|\1slurm_partition: \"$PARTITION\"|" \
    "$WF/profiles/slurm/config.yaml" > "$PROFILE/config.yaml"
if grep -qE "^ +slurm_account: \"$ACCOUNT\"" "$PROFILE/config.yaml" \
    && grep -qE "^ +slurm_partition: \"$PARTITION\"" "$PROFILE/config.yaml"; then
    ok "profile copy with slurm_account: $ACCOUNT, slurm_partition: $PARTITION uncommented"
else
    die "profiles/slurm/config.yaml has no commented '# slurm_account: \"$ACCOUNT\"' / '# slurm_partition: \"$PARTITION\"' lines to uncomment"
fi
diff -u "$WF/profiles/slurm/config.yaml" "$PROFILE/config.yaml" | grep '^[-+] ' | sed 's/^/        /' || true

smk() { # smk WORKDIR SWEEPFILE ARGS...: snakemake on the workflow with a sweep file
    local dir="$1" sweep="$2"
    shift 2
    "$SNAKEMAKE" -s "$WF/Snakefile" --configfile "$sweep" --config "softdyn=$SOFTDYN" \
        --directory "$dir" "$@"
}
show_failure() { # show_failure LOG RESULTSDIR: the tail of snakemake's log and of the job logs
    tail -n 40 "$1"
    for f in "$2"/logs/*/*.log "$(dirname "$1")"/.snakemake/slurm_logs/*/*/*.log; do
        [ -f "$f" ] && { echo "--- $f"; tail -n 15 "$f"; }
    done
}
sbatch_jobs() { # sbatch_jobs START: JobID|State|Timelimit|Elapsed|Comment of jobs since START
    sacct -n -X -P -S "$1" -o JobID,State,Timelimit,Elapsed,Comment
}
same_file() { # same_file A B: byte-identical; run.json files but for their wall_seconds line
    case "$1" in
        */run.json) cmp -s <(grep -v '"wall_seconds":' "$1") <(grep -v '"wall_seconds":' "$2") ;;
        *) cmp -s "$1" "$2" ;;
    esac
}
compare_trees() { # compare_trees A B WHAT: every result file of A and B byte for byte
    local a="$1" b="$2" what="$3" n=0 diffs=()
    while IFS= read -r f; do
        n=$((n + 1))
        same_file "$a/$f" "$b/$f" || diffs+=("$f")
    done < <(cd "$a" && find packings runs summary figures -type f 2> /dev/null | sort)
    if [ "$(cd "$a" && find packings runs summary figures -type f 2> /dev/null | sort)" \
        != "$(cd "$b" && find packings runs summary figures -type f 2> /dev/null | sort)" ]; then
        bad "$what: the Slurm run and the local run did not make the same files"
    elif [ "${#diffs[@]}" -eq 0 ]; then
        ok "$what: all $n result files byte-identical to the local run's (run.json but for wall_seconds)"
    else
        bad "$what: ${#diffs[@]} of $n files differ from the local run's: ${diffs[*]}"
    fi
}

# --- 1. the tiny sweep, locally and through the profile --------------------------------------
LOCAL="$W/local"
SLURM="$W/slurm"
mkdir -p "$LOCAL" "$SLURM"
say "tiny sweep, local: --workflow-profile profiles/local --cores $CPUS"
t0=$SECONDS
if smk "$LOCAL" "$TINY" --workflow-profile "$WF/profiles/local" --cores "$CPUS" \
    > "$LOCAL/snakemake.log" 2>&1; then
    local_s=$((SECONDS - t0))
    ok "local tiny sweep in $local_s s"
else
    show_failure "$LOCAL/snakemake.log" "$LOCAL/results/tiny"
    die "the local tiny sweep failed (see above)"
fi

say "tiny sweep, Slurm: --workflow-profile (profiles/slurm + account, partition)"
start_time="$(date +%Y-%m-%dT%H:%M:%S)"
t0=$SECONDS
if smk "$SLURM" "$TINY" --workflow-profile "$PROFILE" > "$SLURM/snakemake.log" 2>&1; then
    slurm_s=$((SECONDS - t0))
    ok "Slurm tiny sweep in $slurm_s s"
else
    show_failure "$SLURM/snakemake.log" "$SLURM/results/tiny"
    die "the Slurm tiny sweep failed after $((SECONDS - t0)) s (see above)"
fi
# Every job but the localrules went through sbatch: as many Slurm jobs as snakemake counted,
# all COMPLETED, each with the account and the plugin's rule comment.
mapfile -t jobs < <(sbatch_jobs "$start_time")
want="$(awk '/^Job stats:/ {on = 1; next}
    on && $1 ~ /^[a-z_]+$/ && $2 ~ /^[0-9]+$/ && $1 != "total" \
        && $1 !~ /^(all|packings|runs|figure|export)$/ {n += $2}
    on && $1 == "total" {print n + 0; exit}' "$SLURM/snakemake.log")"
slurm_jobs="${#jobs[@]}"
completed="$(printf '%s\n' "${jobs[@]}" | awk -F'|' '$2 == "COMPLETED"' | wc -l)"
if [ "$slurm_jobs" = "$want" ] && [ "$completed" = "$want" ]; then
    ok "$slurm_jobs jobs by sbatch, all COMPLETED (the non-local jobs of the sweep: $want)"
else
    printf '        %s\n' "${jobs[@]}"
    bad "$slurm_jobs sbatch jobs ($completed COMPLETED), expected $want"
fi
printf '%s\n' "${jobs[@]}" | awk -F'|' '{printf "        job %s %s %s %s %s\n", $1, $2, $3, $4, $5}'
if [ "$(sacct -n -X -P -S "$start_time" -o Account | sort -u)" = "$ACCOUNT" ]; then
    ok "every job ran under account $ACCOUNT"
else
    bad "jobs ran under account(s) $(sacct -n -X -P -S "$start_time" -o Account | sort -u | tr '\n' ' ')"
fi
if cmp "$LOCAL/results/tiny/summary/all/sweep.csv" "$SLURM/results/tiny/summary/all/sweep.csv"; then
    ok "summary/all/sweep.csv byte-identical to the local run's"
else
    bad "summary/all/sweep.csv differs from the local run's"
fi
compare_trees "$LOCAL/results/tiny" "$SLURM/results/tiny" "tiny sweep"
if grep -q "No SLURM account given" "$SLURM/snakemake.log"; then
    bad "the plugin tried to guess the account: slurm_account did not reach it"
fi

# --- 2. a shear job killed at its time limit is resumed --------------------------------------
# The tiny sweep's h0 = 0.05 run, made long (t_max, no stop strain, a row per t_St) and given
# 1 minute: Slurm kills the first attempt (TIMEOUT), the retries resubmit it with attempt x
# runtime, and the Snakefile resumes it from its last checkpoint. Its files must end
# byte-identical to an uninterrupted local run of the same sweep file. More retries than the
# profile's 2 (--retries on the command line wins): on a loaded machine the run may need more
# than 1 + 2 + 3 minutes; each attempt goes on from the last one's checkpoint.
if [ "$TIMELIMIT_CHECK" != 0 ]; then
    TL="$W/timelimit.yaml"
    "$PY" - "$TINY" "$TL" "$TMAX" << 'EOF'
import sys, yaml
cfg = yaml.safe_load(open(sys.argv[1]))
cfg.update(name="tiny-timelimit", h0=[0.05], t_max=float(sys.argv[3]), stop_strain=1e9,
           sample_every=1.0, figures=[])
cfg["resources"]["shear"]["runtime"] = 1
yaml.safe_dump(cfg, open(sys.argv[2], "w"), sort_keys=False)
EOF
    RUN="results/tiny-timelimit/runs/h0-0.05_tau-0.5_beta-1_seed-1"
    TL_LOCAL="$W/timelimit-local"
    TL_SLURM="$W/timelimit-slurm"
    mkdir -p "$TL_LOCAL" "$TL_SLURM"
    say "time-limit run, local: $RUN to t_max $TMAX"
    t0=$SECONDS
    if smk "$TL_LOCAL" "$TL" --cores "$CPUS" "$RUN/final.json" > "$TL_LOCAL/snakemake.log" 2>&1; then
        tl_local_s=$((SECONDS - t0))
        ok "local uninterrupted run in $tl_local_s s"
    else
        show_failure "$TL_LOCAL/snakemake.log" "$TL_LOCAL/results/tiny-timelimit"
        die "the local time-limit reference run failed"
    fi
    say "time-limit run, Slurm: the same with runtime 1 min (attempt x 1 min, --retries $TL_RETRIES)"
    start_time="$(date +%Y-%m-%dT%H:%M:%S)"
    t0=$SECONDS
    if smk "$TL_SLURM" "$TL" --workflow-profile "$PROFILE" --retries "$TL_RETRIES" "$RUN/final.json" \
        > "$TL_SLURM/snakemake.log" 2>&1; then
        tl_slurm_s=$((SECONDS - t0))
        ok "Slurm run finished in $tl_slurm_s s"
    else
        tl_slurm_s=$((SECONDS - t0))
        show_failure "$TL_SLURM/snakemake.log" "$TL_SLURM/results/tiny-timelimit"
        bad "the Slurm time-limit run failed after $tl_slurm_s s (see above)"
    fi
    mapfile -t shear_jobs < <(sbatch_jobs "$start_time" | awk -F'|' '$5 ~ /^rule_shear/')
    printf '%s\n' "${shear_jobs[@]}" | awk -F'|' '{printf "        job %s %s %s %s\n", $1, $2, $3, $4}'
    tl_attempts="$(printf '%s\n' "${shear_jobs[@]}" | awk -F'|' '{printf "%s%s %s", s, $2, $3; s = ", "}')"
    first="${shear_jobs[0]:-}"
    second="${shear_jobs[1]:-}"
    if [ "$(echo "$first" | cut -d'|' -f2,3)" = "TIMEOUT|00:01:00" ]; then
        ok "first shear attempt killed at its 1 min time limit (TIMEOUT)"
    else
        bad "first shear attempt was not a TIMEOUT at 00:01:00: '$first'"
    fi
    if [ "$(echo "$second" | cut -d'|' -f3)" = "00:02:00" ]; then
        ok "resubmitted with twice the runtime (00:02:00)"
    else
        bad "the second shear attempt did not ask for 00:02:00: '$second'"
    fi
    last=""
    if [ "${#shear_jobs[@]}" -gt 0 ]; then last="${shear_jobs[${#shear_jobs[@]} - 1]}"; fi
    if [ "$(echo "$last" | cut -d'|' -f2)" = COMPLETED ]; then
        ok "the last shear attempt COMPLETED"
    else
        bad "the last shear attempt did not complete: '$last'"
    fi
    if grep -q "resuming the killed run" "$TL_SLURM/results/tiny-timelimit/logs/shear/${RUN##*/}.log" 2> /dev/null; then
        ok "the retry resumed the run from its checkpoint (softdyn shear --resume)"
    else
        bad "the retry did not resume the run from its checkpoint"
    fi
    compare_trees "$TL_LOCAL/results/tiny-timelimit" "$TL_SLURM/results/tiny-timelimit" "time-limit run"
fi

finish
