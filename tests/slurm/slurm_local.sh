# slurm_local.sh - private one-node Slurm cluster (munged + slurmctld + slurmd)
# for tests. Source it, then:
#   slurm_local_start DIR || { echo "SKIP: Slurm unavailable"; exit 77; }
#   trap slurm_local_stop EXIT
#   id=$(sbatch --parsable ...); slurm_local_wait_jobs "$id"
# Everything (key, sockets, conf, state, spool, logs, pid files) lives under
# DIR; ports are picked free, so a system Slurm/munge is never touched.
# Must run as root (daemons and jobs run as root; no cgroups, no accounting).

_slurm_local_err() { echo "slurm_local: $*" >&2; }

# Start failure: one-line message (plus the daemon's last stderr line, if
# any), tear down what was started, return 1.
_slurm_local_fail() {
    local why=$1 out=${SLURM_LOCAL_DIR:-/nonexistent}/log/${2:-none}.out
    [ -s "$out" ] && why="$why: $(tail -n1 "$out")"
    _slurm_local_err "$why (logs: ${SLURM_LOCAL_DIR:-?}/log)"; slurm_local_stop; return 1
}

# A TCP port nobody listens on (checked via /proc/net and a connect attempt).
_slurm_local_free_port() {
    local p hex i
    for i in $(seq 1 50); do
        p=$(( 20000 + (RANDOM * 32768 + RANDOM) % 40000 ))
        hex=$(printf ':%04X ' "$p")
        grep -qs "$hex" /proc/net/tcp /proc/net/tcp6 && continue
        (exec 3<>"/dev/tcp/127.0.0.1/$p") 2>/dev/null && continue
        [ "$p" = "${1:-}" ] && continue
        echo "$p"; return 0
    done
    return 1
}

# Pid from a pid file, only if it is alive and its command line mentions our
# directory (so a stale/reused pid never hits a foreign process).
_slurm_local_pid() {
    local pid
    pid=$(cat "$1" 2>/dev/null) || return 1
    [ -n "$pid" ] && [ -r "/proc/$pid/cmdline" ] || return 1
    case $(tr '\0' ' ' 2>/dev/null <"/proc/$pid/cmdline") in
        *"$SLURM_LOCAL_DIR"*) ;; *) return 1 ;; esac
    echo "$pid"
}

# Send TERM, wait up to 10 s, then KILL. Liveness is re-checked through
# _slurm_local_pid, which also treats an unreaped zombie as gone.
_slurm_local_kill() {
    local pid i
    pid=$(_slurm_local_pid "$1") || return 0
    kill -TERM "$pid" 2>/dev/null
    for i in $(seq 1 50); do _slurm_local_pid "$1" >/dev/null || return 0; sleep 0.2; done
    kill -KILL "$pid" 2>/dev/null; sleep 0.2
}

slurm_local_start() {
    local d=${1:?usage: slurm_local_start TMPDIR} node cpus mem ctld_port slurmd_port sock i st p
    [ "$(id -u)" = 0 ] || { _slurm_local_err "must run as root"; return 1; }
    for i in munged mungekey slurmctld slurmd sbatch squeue scontrol scancel; do
        command -v "$i" >/dev/null || { _slurm_local_err "$i not found"; return 1; }
    done
    [ -n "${SLURM_LOCAL_DIR:-}" ] && _slurm_local_pid "$SLURM_LOCAL_DIR/run/slurmctld.pid" >/dev/null && \
        { _slurm_local_err "already running in $SLURM_LOCAL_DIR"; return 1; }
    mkdir -p "$d" && d=$(cd "$d" && pwd) || { _slurm_local_err "cannot create $d"; return 1; }
    export SLURM_LOCAL_DIR=$d
    mkdir -p "$d"/{munge,etc,state,spool,log,run,tmp} && chmod 700 "$d/munge" || return 1

    # munge: own key (0600 root, munged refuses looser perms) and own socket.
    # --force: munged otherwise insists every dir above the socket is o+x,
    # which a 0700 mktemp dir is not (only root uses the socket here).
    # Unix socket paths are limited to ~108 bytes: fall back to a short dir.
    sock=$d/munge/munge.sock
    if [ ${#sock} -gt 100 ]; then
        sock=$(mktemp -d /tmp/slm.XXXXXX)/munge.sock || return 1
        echo "${sock%/*}" >"$d/run/sockdir"
    fi
    mungekey -c -f -k "$d/munge/munge.key" >/dev/null 2>&1 || \
        { _slurm_local_fail "mungekey failed"; return 1; }
    chmod 600 "$d/munge/munge.key"
    munged --force --key-file="$d/munge/munge.key" --socket="$sock" \
        --pid-file="$d/run/munged.pid" --log-file="$d/log/munged.log" \
        --seed-file="$d/munge/munged.seed" </dev/null >>"$d/log/munged.out" 2>&1 || \
        { _slurm_local_fail "munged failed to start" munged; return 1; }
    munge -n -S "$sock" 2>/dev/null | unmunge -S "$sock" >/dev/null 2>&1 || \
        { _slurm_local_fail "munge credential round-trip failed via $sock"; return 1; }

    # Node = this host; real CPU count and memory minus a margin (slurmd drains
    # a node whose configured RealMemory exceeds what it detects).
    node=$(hostname -s)
    cpus=$(nproc)
    mem=$(slurmd -C 2>/dev/null | sed -n 's/.*RealMemory=\([0-9]*\).*/\1/p' | head -n1)
    [ -n "$mem" ] || { _slurm_local_fail "slurmd -C failed"; return 1; }
    mem=$(( mem - (mem / 20 > 256 ? mem / 20 : 256) ))
    ctld_port=$(_slurm_local_free_port) && slurmd_port=$(_slurm_local_free_port "$ctld_port") || \
        { _slurm_local_fail "no free TCP port found"; return 1; }

    # cred_expire also sets how long a requeued job waits before it may start
    # again (default 120 s); keep it short so requeue tests are fast.
    # kill_invalid_depend: cancel jobs whose afterok can never be satisfied
    # (instead of leaving them PENDING forever). MinJobAge=300 keeps finished
    # jobs visible to scontrol (there is no accounting to ask afterwards).
    : >"$d/etc/plugstack.conf"   # isolate from /etc/slurm/plugstack.conf
    cat >"$d/etc/slurm.conf" <<EOF
ClusterName=local$ctld_port
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$sock,cred_expire=10
StateSaveLocation=$d/state
SlurmdSpoolDir=$d/spool
SlurmctldPidFile=$d/run/slurmctld.pid
SlurmdPidFile=$d/run/slurmd.pid
SlurmctldLogFile=$d/log/slurmctld.log
SlurmdLogFile=$d/log/slurmd.log
PlugStackConfig=$d/etc/plugstack.conf
TmpFS=$d/tmp
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
DefMemPerCPU=$(( mem / cpus ))
SchedulerType=sched/backfill
SchedulerParameters=bf_interval=1,sched_interval=2,batch_sched_delay=0
DependencyParameters=kill_invalid_depend
SlurmdParameters=config_overrides
JobRequeue=1
MinJobAge=300
KillWait=5
InactiveLimit=0
Waittime=0
BatchStartTimeout=30
MessageTimeout=20
SlurmdTimeout=300
ReturnToService=2
NodeName=$node NodeAddr=127.0.0.1 NodeHostname=$node CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=local Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
    export SLURM_CONF=$d/etc/slurm.conf
    # Daemons get SLURM_CONF in their environment too, so slurmstepd and jobs
    # inherit it (used by slurm_local_stop to find leftover steps).
    slurmctld -f "$SLURM_CONF" </dev/null >>"$d/log/slurmctld.out" 2>&1 || \
        { _slurm_local_fail "slurmctld failed to start" slurmctld; return 1; }
    slurmd -f "$SLURM_CONF" -N "$node" </dev/null >>"$d/log/slurmd.out" 2>&1 || \
        { _slurm_local_fail "slurmd failed to start" slurmd; return 1; }

    # Wait (<= 60 s) for the node to report IDLE; fail fast if it is drained
    # (e.g. RealMemory/CPUs above what slurmd detects) or a daemon died.
    for i in $(seq 1 120); do
        st=$(scontrol show node "$node" -o 2>/dev/null | sed -n 's/.* State=\([^ ]*\).*/\1/p')
        case $st in
            IDLE) return 0 ;;
            *DRAIN*|*INVAL*) _slurm_local_fail "node $node is $st, $(scontrol show node "$node" -o |
                grep -o 'Reason=.*')"; return 1 ;;
        esac
        for p in slurmctld slurmd; do
            _slurm_local_pid "$d/run/$p.pid" >/dev/null || [ "$i" -lt 10 ] || {
                _slurm_local_fail "$p died" "$p"; return 1; }
        done
        sleep 0.5
    done
    _slurm_local_fail "node $node not IDLE after 60 s (state '${st:-?}')"
}

# Cancel our jobs, then stop slurmd, slurmctld, munged. Idempotent, trap-safe.
slurm_local_stop() {
    local d=${SLURM_LOCAL_DIR:-} p i
    [ -n "$d" ] && [ -d "$d" ] || return 0
    if _slurm_local_pid "$d/run/slurmctld.pid" >/dev/null; then
        timeout 20 scancel --quiet $(timeout 20 squeue -h -o %A 2>/dev/null | sort -u) 2>/dev/null
        for i in $(seq 1 40); do
            [ -z "$(timeout 10 squeue -h -t R,CG,CF,S 2>/dev/null)" ] && break; sleep 0.25
        done
    fi
    # Leftover slurmstepd of *this* cluster (env SLURM_CONF points at ours).
    for p in /proc/[0-9]*; do
        [ "$(cat "$p/comm" 2>/dev/null)" = slurmstepd ] || continue
        { tr '\0' '\n' <"$p/environ"; } 2>/dev/null | grep -qxF "SLURM_CONF=$d/etc/slurm.conf" && \
            kill -KILL "${p#/proc/}" 2>/dev/null
    done
    _slurm_local_kill "$d/run/slurmd.pid"
    _slurm_local_kill "$d/run/slurmctld.pid"
    _slurm_local_kill "$d/run/munged.pid"
    [ -f "$d/run/sockdir" ] && rm -rf "$(cat "$d/run/sockdir")" "$d/run/sockdir"
    [ "${SLURM_CONF:-}" = "$d/etc/slurm.conf" ] && unset SLURM_CONF
    unset SLURM_LOCAL_DIR
    return 0
}

# Requeue a running job and let it start again ~2 s later. Slurm sets a
# requeued job's BeginTime to now+cred_expire once the kill finishes
# (COMPLETING -> PENDING); an update sent while COMPLETING is silently
# overwritten, so wait for PENDING. Do not use StartTime=now: slurmd revokes
# the job's credentials at kill time (1 s resolution) and a relaunch within
# that second fails with "Job credential revoked" and the job ends FAILED.
slurm_local_requeue() {
    local id=${1:?usage: slurm_local_requeue JOBID} i
    scontrol requeue "$id" || return 1
    for i in $(seq 1 100); do
        [ "$(squeue -h -j "$id" -o %T 2>/dev/null)" = PENDING ] && \
            { scontrol update JobId="$id" StartTime=now+2; return; }
        sleep 0.2
    done
    _slurm_local_err "job $id did not return to PENDING after requeue"; return 1
}

# Final state(s) of a job: one line per job, or per task of an array (in task
# order), e.g. COMPLETED. Needs the job still in slurmctld (MinJobAge=300 s).
slurm_local_job_state() {
    scontrol show job -o "${1:?usage: slurm_local_job_state JOBID}" 2>/dev/null | awk '
        { t = -1; s = "UNKNOWN"
          for (i = 1; i <= NF; i++) {
              if ($i ~ /^ArrayTaskId=/) { t = substr($i, 13) + 0 }
              if ($i ~ /^JobState=/)    { s = substr($i, 10) } }
          print t, s }' | sort -n | awk '{ print $2 }'
}

# Wait until none of the jobs (array tasks included) is pending/running/
# completing; timeout $SLURM_LOCAL_TIMEOUT (default 600 s). Prints
# "JOBID STATE" lines. rc 0: all COMPLETED, 1: timeout, 2: some other state.
slurm_local_wait_jobs() {
    local end=$(( SECONDS + ${SLURM_LOCAL_TIMEOUT:-600} )) id busy out rc=0
    while :; do
        busy=
        for id in "$@"; do
            out=$(squeue -h -t all -j "$id" -o %T 2>&1) || {
                case $out in *"Invalid job id"*) continue ;; esac; busy=1; break; }
            grep -qvE '^(COMPLETED|FAILED|CANCELLED|TIMEOUT|NODE_FAIL|PREEMPTED|OUT_OF_MEMORY|BOOT_FAIL|DEADLINE)$' <<<"$out" && { busy=1; break; }
        done
        [ -z "$busy" ] && break
        [ $SECONDS -ge $end ] && { _slurm_local_err "timeout waiting for jobs $*"; rc=1; break; }
        sleep 1
    done
    out=$(for id in "$@"; do
        scontrol show job -o "$id" 2>/dev/null | sed -n -e \
            's/^JobId=[0-9]* .*ArrayJobId=\([0-9]*\) ArrayTaskId=\([^ ]*\) .*JobState=\([^ ]*\).*/\1_\2 \3/p' -e \
            's/^JobId=\([0-9]*\) .*JobState=\([^ ]*\).*/\1 \2/p' | sort -V
    done)
    echo "$out"
    [ $rc = 0 ] && grep -qv ' COMPLETED$' <<<"$out" && rc=2
    return $rc
}
