#!/usr/bin/env bash
# CI of the sweep workflow (tools/workflow): installs Snakemake into a venv under target/, runs
# the tiny sweep end to end on 2 cores, checks its outputs, checks that a killed shear job is
# resumed from its checkpoint to the same bytes, runs the tiny rheometer sweeps (an imposed
# rate, an oscillation) end to end with the same checks (a killed rate run resumed too), and
# dry-runs the paper's full sweep and the rheometer sweeps (flow curve, oscillation).
#
#   bash tools/workflow/ci.sh            (from anywhere; needs target/release/softdyn)
#   bash tools/workflow/ci.sh --venv     only install (or reuse) the venv, with meshio for the
#                                        ParaView read-back test of the cargo tests (.ci/run
#                                        runs this before them)
#
# It builds nothing: run `cargo build --release -p softdyn-cli` first. Environment:
#   SOFTDYN=PATH            the binary to use (default target/release/softdyn)
#   SNAKEMAKE_VENV=DIR      the venv (default target/snakemake-venv; reused when its Snakemake
#                           and meshio are the pinned versions of tools/workflow/requirements.txt)
#   WORKFLOW_CI_DIR=DIR     scratch working directory (default target/workflow-ci; wiped)
#   PYTHON=python3          the interpreter the venv is made from (3.11 or newer)
# Prints one line per check and `workflow: N passed, M failed`; exits non-zero on any failure.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cd "$ROOT"
WF="$ROOT/tools/workflow"
SOFTDYN="${SOFTDYN:-$ROOT/target/release/softdyn}"
VENV="${SNAKEMAKE_VENV:-$ROOT/target/snakemake-venv}"
WORK="${WORKFLOW_CI_DIR:-$ROOT/target/workflow-ci}"
PYTHON="${PYTHON:-python3}"
CORES=2
VENV_ONLY=""
if [ "${1:-}" = "--venv" ]; then VENV_ONLY=1; fi

passed=0
failed=0
failures=()
SECONDS=0

say() { printf '[workflow-ci %3ds] %s\n' "$SECONDS" "$*"; }
ok() { passed=$((passed + 1)); printf '  ok    %s\n' "$*"; }
bad() {
    failed=$((failed + 1))
    failures+=("$*")
    printf '  FAIL  %s\n' "$*"
}
check_file() { # check_file PATH WHAT
    if [ -s "$1" ]; then ok "$2: ${1#"$WORK"/}"; else bad "$2 missing or empty: $1"; fi
}
finish() {
    echo
    say "summary"
    [ -n "${install_s:-}" ] && echo "  snakemake install   ${install_s}"
    [ -n "${tiny_s:-}" ] && echo "  tiny sweep          ${tiny_s} s on --cores $CORES"
    [ -n "${resume_s:-}" ] && echo "  resume check        ${resume_s} s"
    [ -n "${dry_s:-}" ] && echo "  paper dry run       ${dry_s} s (${paper_jobs:-?} jobs planned)"
    [ -n "${rheo_s:-}" ] && echo "  tiny rate + oscillation sweeps  ${rheo_s} s on --cores $CORES"
    [ -n "${rate_resume_s:-}" ] && echo "  rate resume check   ${rate_resume_s} s"
    [ -n "${rheo_dry_s:-}" ] && echo "  rheometer dry runs  ${rheo_dry_s} s (${rheo_jobs[*]:-?} jobs planned)"
    for f in "${failures[@]}"; do echo "  failed: $f"; done
    echo "workflow: $passed passed, $failed failed"
    if [ "$failed" -ne 0 ]; then exit 1; fi
    exit 0
}
die() {
    bad "$*"
    finish
}

# --- the binary ------------------------------------------------------------------------------
if [ -z "$VENV_ONLY" ]; then
    say "softdyn binary: $SOFTDYN"
    if [ ! -x "$SOFTDYN" ]; then
        die "no executable softdyn at $SOFTDYN: build it first with 'cargo build --release -p softdyn-cli' (this script builds nothing)"
    fi
    for sub in prepare shear analyze; do
        if ! "$SOFTDYN" "$sub" --help > /dev/null 2>&1; then
            die "$SOFTDYN has no '$sub' subcommand: rebuild it with 'cargo build --release -p softdyn-cli'"
        fi
    done
    ok "softdyn has prepare, shear and analyze ($("$SOFTDYN" --version))"
fi

# --- snakemake in a venv ---------------------------------------------------------------------
PIN="$(grep -E '^snakemake==' "$WF/requirements.txt" | head -n 1 | cut -d= -f3)"
MESHIO_PIN="$(grep -E '^meshio==' "$WF/requirements.txt" | head -n 1 | cut -d= -f3)"
SNAKEMAKE="$VENV/bin/snakemake"
have="$("$SNAKEMAKE" --version 2> /dev/null || true)"
have_meshio="$("$VENV/bin/python" -c 'import meshio; print(meshio.__version__)' 2> /dev/null || true)"
if [ "$have" = "$PIN" ] && [ "$have_meshio" = "$MESHIO_PIN" ]; then
    install_s="reused $VENV (snakemake $have, meshio $have_meshio)"
    ok "snakemake $have and meshio $have_meshio already in $VENV"
else
    say "installing snakemake $PIN into $VENV (from PyPI)"
    if ! command -v "$PYTHON" > /dev/null; then
        die "no $PYTHON on PATH: Snakemake $PIN needs Python 3.11 or newer"
    fi
    if ! "$PYTHON" -c 'import sys; sys.exit(0 if sys.version_info >= (3, 11) else 1)'; then
        die "$PYTHON is $("$PYTHON" --version 2>&1): Snakemake $PIN needs Python 3.11 or newer"
    fi
    t0=$SECONDS
    rm -rf "$VENV"
    if ! "$PYTHON" -m venv "$VENV"; then
        die "'$PYTHON -m venv $VENV' failed (on Debian: apt-get install python3-venv)"
    fi
    if ! "$VENV/bin/pip" install --quiet --disable-pip-version-check -r "$WF/requirements.txt"; then
        die "pip install -r tools/workflow/requirements.txt failed (is PyPI reachable?)"
    fi
    have="$("$SNAKEMAKE" --version 2> /dev/null || true)"
    if [ "$have" != "$PIN" ]; then die "snakemake --version says '$have' after installing $PIN"; fi
    have_meshio="$("$VENV/bin/python" -c 'import meshio; print(meshio.__version__)' 2> /dev/null || true)"
    if [ "$have_meshio" != "$MESHIO_PIN" ]; then die "meshio is '$have_meshio' after installing $MESHIO_PIN"; fi
    install_s="$((SECONDS - t0)) s (python -m venv + pip install snakemake==$PIN meshio==$MESHIO_PIN)"
    ok "installed snakemake $have and meshio $have_meshio in $((SECONDS - t0)) s"
fi
PY="$VENV/bin/python"
if [ -n "$VENV_ONLY" ]; then
    say "venv ready: $PY (for the cargo tests: SOFTDYN_PYTHON=$PY)"
    exit 0
fi

smk() { # smk WORKDIR SWEEPFILE ARGS...: snakemake on the workflow with a sweep file
    local dir="$1" sweep="$2"
    shift 2
    "$SNAKEMAKE" -s "$WF/Snakefile" --configfile "$sweep" --config "softdyn=$SOFTDYN" \
        --directory "$dir" "$@"
}

# --- the tiny sweep, end to end --------------------------------------------------------------
TINY="$WF/sweeps/tiny.yaml"
TINY_DIR="$WORK/tiny"
rm -rf "$WORK"
mkdir -p "$TINY_DIR"
say "tiny sweep: snakemake --cores $CORES (log: ${TINY_DIR#"$ROOT"/}/snakemake.log)"
t0=$SECONDS
if smk "$TINY_DIR" "$TINY" --cores "$CORES" > "$TINY_DIR/snakemake.log" 2>&1; then
    tiny_s=$((SECONDS - t0))
    ok "tiny sweep ran in $tiny_s s"
else
    tiny_s=$((SECONDS - t0))
    tail -n 40 "$TINY_DIR/snakemake.log"
    for f in "$TINY_DIR"/results/tiny/logs/*/*.log; do
        [ -f "$f" ] && { echo "--- $f"; tail -n 15 "$f"; }
    done
    die "the tiny sweep failed after $tiny_s s (see $TINY_DIR/snakemake.log)"
fi

# What the tiny sweep must have made, from the sweep file itself.
mapfile -t expected < <("$PY" - "$TINY" << 'EOF'
import sys, yaml
cfg = yaml.safe_load(open(sys.argv[1]))
def tok(x):
    # The workflow's number format, written again here as a cross-check: the shorter of the
    # shortest round-trip decimal and the compact scientific form (0.05, 2e-3, 1).
    x = float(x)
    dec = repr(x)[:-2] if repr(x).endswith(".0") else repr(x)
    sci = next(f"{x:.{d}e}" for d in range(17) if float(f"{x:.{d}e}") == x)
    mant, exp = sci.split("e")
    sci = (mant.rstrip("0").rstrip(".") if "." in mant else mant) + "e" + str(int(exp))
    return sci if "e" in dec or len(sci) < len(dec) else dec
R = f"results/{cfg['name']}"
for h0 in cfg["h0"]:
    for seed in cfg["seeds"]:
        print(f"packing|{R}/packings/h0-{tok(h0)}_seed-{seed}.json")
        for tau in cfg["tau"]:
            for beta in cfg["beta"]:
                run = f"{R}/runs/h0-{tok(h0)}_tau-{tok(tau)}_beta-{tok(beta)}_seed-{seed}"
                for f in ["series.csv", "run.json", "final.json", "checkpoint.json", "analysis.json", "gamma.png"]:
                    print(f"run file|{run}/{f}")
for f in ["sweep.csv", "gamma_overlay.png"]:
    print(f"summary|{R}/summary/all/{f}")
for fig in cfg["figures"]:
    print(f"figure|{R}/figures/sweep_{fig}.png")
EOF
)
if [ "${#expected[@]}" -lt 10 ]; then die "could not list the expected outputs of $TINY"; fi
for e in "${expected[@]}"; do check_file "$TINY_DIR/${e#*|}" "${e%%|*}"; done
for png in "$TINY_DIR"/results/tiny/figures/*.png "$TINY_DIR"/results/tiny/runs/*/gamma.png; do
    if [ "$(head -c 8 "$png" | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ]; then
        ok "PNG signature: ${png#"$WORK"/}"
    else
        bad "not a PNG: $png"
    fi
done
# sweep.csv: one row per run, each with a state, and the h0 values of the sweep file.
if "$PY" - "$TINY" "$TINY_DIR/results/tiny/summary/all/sweep.csv" << 'EOF'; then
import csv, sys, yaml
cfg = yaml.safe_load(open(sys.argv[1]))
rows = list(csv.DictReader(open(sys.argv[2])))
want = len(cfg["h0"]) * len(cfg["tau"]) * len(cfg["beta"]) * len(cfg["seeds"])
assert len(rows) == want, f"{len(rows)} rows, expected {want}"
assert sorted(float(r["h0"]) for r in rows) == sorted(float(h) for h in cfg["h0"]), "h0 values differ"
assert all(float(r["kappa"]) == float(cfg["kappa"]) for r in rows), "kappa differs"
assert all(r["state"] in ("flowing", "arrested", "no-creep") for r in rows), "bad state"
print("  sweep.csv: " + "; ".join(f"{r['run']} {r['state']} Delta={r['delta'] or '-'}" for r in rows))
EOF
    ok "summary/all/sweep.csv has one row per run of tiny.yaml"
else
    bad "summary/all/sweep.csv does not match tiny.yaml"
fi
# Delta against h0 is drawn when at least one run flows (whether a 64-particle run flows within
# 20 t_St is physics, not workflow: either outcome must be reported correctly).
SUM="$TINY_DIR/results/tiny/summary/all"
if grep -q ',flowing,' "$SUM/sweep.csv"; then
    check_file "$SUM/delta_vs_h0.png" "summary (a run flows)"
elif grep -q "delta_vs_h0.png not drawn: no flowing run" "$SUM/summary.txt"; then
    ok "no tiny run flows, and the summary says delta_vs_h0.png was not drawn"
else
    bad "no tiny run flows, but summary/all/summary.txt does not say so"
fi
# A second invocation has nothing to do: outputs, params and code are all up to date.
# mechanism.py (the tables of docs/results.md's verdict on the paper's claims) reads the tiny
# runs: one row per (modes, N, kappa, h0, tau, beta) group, N read from run.json; and it
# refuses a verdict over runs of two sizes (the tiny N = 64 runs with a stored N = 150 one).
if mech="$("$PYTHON" "$WF/mechanism.py" "$TINY_DIR"/results/tiny/runs/*/ 2> "$TINY_DIR/mechanism.err")" \
    && [ "$(echo "$mech" | grep -cE '^(normal|all) +64 ')" -eq 2 ]; then
    ok "mechanism.py tabulates the 2 tiny runs as N = 64 groups"
else
    echo "$mech" | head -n 5
    bad "mechanism.py did not give 2 N = 64 rows for the tiny runs (see $TINY_DIR/mechanism.err)"
fi
# --at-rise reads the series: S0's fractions at the ramp's end of both runs, all within [0, 1].
if at_rise="$("$PYTHON" "$WF/mechanism.py" "$TINY_DIR"/results/tiny/runs/*/ --at-rise 2> "$TINY_DIR/at-rise.err")" \
    && [ "$(echo "$at_rise" | grep -c ' ramp_end ')" -eq 2 ] \
    && echo "$at_rise" | awk 'NR > 1 { for (i = 9; i <= 12; i++) if ($i < 0 || $i > 1) exit 1 }'; then
    ok "mechanism.py --at-rise reads S0's fractions from the 2 tiny series"
else
    echo "$at_rise" | head -n 5
    bad "mechanism.py --at-rise did not read 2 tiny series with fractions in [0, 1] (see $TINY_DIR/at-rise.err)"
fi
small_run="$(ls -d "$ROOT"/data/results/small/runs/*/ | head -n 1)"
if ! "$PYTHON" "$WF/mechanism.py" "$TINY_DIR"/results/tiny/runs/*/ "$small_run" --verdict \
    > /dev/null 2> "$TINY_DIR/mechanism-mixed.err" \
    && grep -q "one N, got N = \[64, 150\]" "$TINY_DIR/mechanism-mixed.err"; then
    ok "mechanism.py --verdict refuses runs of N = 64 and 150 together"
else
    bad "mechanism.py --verdict accepted runs of two sizes (see $TINY_DIR/mechanism-mixed.err)"
fi
if smk "$TINY_DIR" "$TINY" --cores "$CORES" -n > "$TINY_DIR/again.log" 2>&1 \
    && grep -q "Nothing to be done" "$TINY_DIR/again.log"; then
    ok "a second run of the tiny sweep has nothing to do"
else
    tail -n 20 "$TINY_DIR/again.log"
    bad "a second run of the tiny sweep would redo jobs (see $TINY_DIR/again.log)"
fi

# --- a killed shear job is resumed -----------------------------------------------------------
# resume_check DIR SWEEP RUN REF: the shear run RUN of SWEEP is started alone in the fresh folder
# DIR; once its first checkpoint is on disk, snakemake and softdyn are killed with SIGKILL (a
# node lost on a cluster: no clean-up). The next invocation must continue the run with
# `softdyn shear --resume` and end with the same series.csv, byte for byte, as the
# uninterrupted run of the same sweep in REF.
resume_check() {
    local dir="$1" sweep="$2" run="$3" ref="$4" killed name
    name="${run#*/runs/}"
    mkdir -p "$dir"
    # (In a group whose stderr is dropped: bash reports the SIGKILLed job there.)
    killed="$(
        {
            setsid "$SNAKEMAKE" -s "$WF/Snakefile" --configfile "$sweep" --config "softdyn=$SOFTDYN" \
                --directory "$dir" --cores 1 "$run/final.json" > "$dir/first.log" 2>&1 < /dev/null &
            pgid=$! # setsid makes it the leader of a new process group: snakemake and its jobs
            result=no
            for _ in $(seq 1 1200); do
                if [ -f "$dir/$run/checkpoint.json" ]; then
                    kill -KILL -- "-$pgid" || true
                    result=yes
                    break
                fi
                if ! kill -0 "$pgid"; then break; fi
                sleep 0.1
            done
            wait "$pgid" || true
            echo "$result"
        } 2> /dev/null
    )"
    if [ "$killed" = yes ] && [ ! -f "$dir/$run/final.json" ]; then
        ok "shear job of $name killed after its first checkpoint, before final.json"
        if smk "$dir" "$sweep" --unlock > "$dir/unlock.log" 2>&1 \
            && smk "$dir" "$sweep" --cores 1 --rerun-incomplete "$run/final.json" > "$dir/second.log" 2>&1; then
            if grep -q "resuming the killed run" "$dir/${run%%/runs/*}/logs/shear/$name.log"; then
                ok "the rerun continued it with softdyn shear --resume"
            else
                bad "the rerun started the killed run $name afresh instead of resuming it"
            fi
            if cmp -s "$dir/$run/series.csv" "$ref/$run/series.csv"; then
                ok "resumed series.csv is identical to the uninterrupted run's"
            else
                bad "resumed series.csv of $name differs from the uninterrupted run's"
            fi
        else
            tail -n 30 "$dir/second.log" 2> /dev/null || true
            bad "snakemake --rerun-incomplete failed after the kill (see $dir/second.log)"
        fi
    else
        tail -n 20 "$dir/first.log"
        bad "could not kill the shear job of $name between its first checkpoint and its end (see $dir/first.log)"
    fi
}

# The longest tiny run (h0 = 0.05, 20 t_St, a checkpoint every 10 t_St).
RUN="results/tiny/runs/h0-0.05_tau-0.5_beta-1_seed-1"
say "resume check: kill the shear job of $RUN after its first checkpoint"
t0=$SECONDS
resume_check "$WORK/resume" "$TINY" "$RUN" "$TINY_DIR"
resume_s=$((SECONDS - t0))

# --- rheometer sweeps: the tiny rate and oscillation sweeps end to end -----------------------
RATE="$WF/sweeps/tiny-rate.yaml"
OSC="$WF/sweeps/tiny-oscillation.yaml"
RATE_DIR="$WORK/tiny-rate"
OSC_DIR="$WORK/tiny-oscillation"
mkdir -p "$RATE_DIR" "$OSC_DIR"
t0=$SECONDS
for sweep in rate oscillation; do
    if [ "$sweep" = rate ]; then file="$RATE" dir="$RATE_DIR"; else file="$OSC" dir="$OSC_DIR"; fi
    say "tiny $sweep sweep: snakemake --cores $CORES (log: ${dir#"$ROOT"/}/snakemake.log)"
    s0=$SECONDS
    if smk "$dir" "$file" --cores "$CORES" > "$dir/snakemake.log" 2>&1; then
        ok "tiny $sweep sweep ran in $((SECONDS - s0)) s"
    else
        tail -n 40 "$dir/snakemake.log"
        for f in "$dir"/results/*/logs/*/*.log "$dir"/results/*/logs/*/*/*.log \
            "$dir"/results/*/summary/*/summary.txt; do
            [ -f "$f" ] && { echo "--- $f"; tail -n 15 "$f"; }
        done
        bad "the tiny $sweep sweep failed after $((SECONDS - s0)) s (see $dir/snakemake.log)"
    fi
done
rheo_s=$((SECONDS - t0))
# Every file the two sweeps must have made, and their tables against the sweep files, read
# here independently of the Snakefile: a packing per (scene, h0, seed) (a group's own scene
# puts its packings and runs in a folder named after the file), a run per (h0, J, seed) with
# --shear-rate 3 pi J stopped at stop_strain, or per (h0, omega, amplitude, seed) at least
# `cycles` periods long; a table per group and one over all runs, one row per run.
if rheo_checks="$("$PY" - "$RATE" "$RATE_DIR" "$OSC" "$OSC_DIR" << 'EOF'
import csv, json, math, os, sys, yaml
def tok(x):
    x = float(x)
    dec = repr(x)[:-2] if repr(x).endswith(".0") else repr(x)
    sci = next(f"{x:.{d}e}" for d in range(17) if float(f"{x:.{d}e}") == x)
    mant, exp = sci.split("e")
    sci = (mant.rstrip("0").rstrip(".") if "." in mant else mant) + "e" + str(int(exp))
    return sci if "e" in dec or len(sci) < len(dec) else dec
def folder(scene):  # tiny-normal-scene.toml -> "tiny-normal/"
    stem = os.path.basename(scene).rsplit(".", 1)[0]
    return (stem[: -len("-scene")] if stem.endswith("-scene") else stem) + "/"
problems, lines = [], []
def check(cond, what):
    if not cond:
        problems.append(what)
    return cond
for sweep_file, work in zip(sys.argv[1::2], sys.argv[2::2]):
    cfg = yaml.safe_load(open(sweep_file))
    R = os.path.join(work, "results", cfg["name"])
    protocol = cfg["protocol"]
    groups = cfg.get("groups") or {"sweep": {}}
    runs, by_group = {}, {}
    for gname, g in groups.items():
        own = g.get("scene") and g["scene"] != cfg.get("scene")
        t = folder(g["scene"]) if own else ""
        modes = "normal" if own else "all"  # the tiny scenes: tiny-normal-scene.toml has no sliding, rotation
        for h0 in g.get("h0", cfg.get("h0")):
            for seed in g.get("seeds", cfg["seeds"]):
                packing = f"{R}/packings/{t}h0-{tok(h0)}_seed-{seed}.json"
                check(os.path.exists(packing) and os.path.getsize(packing) > 0, f"packing missing: {packing}")
                if protocol == "rate":
                    keys = [(f"{t}h0-{tok(h0)}_J-{tok(J)}_seed-{seed}", dict(h0=h0, J=J, seed=seed))
                            for J in g.get("J", cfg.get("J"))]
                else:
                    keys = [(f"{t}h0-{tok(h0)}_omega-{tok(w)}_amp-{tok(a)}_seed-{seed}",
                             dict(h0=h0, omega=w, amplitude=a, seed=seed))
                            for w in g.get("omega", cfg.get("omega"))
                            for a in g.get("amplitude", cfg.get("amplitude"))]
                for name, k in keys:
                    runs[name] = dict(k, modes=modes)
                    by_group.setdefault(gname, set()).add(name)
    table = "flow_curve.csv" if protocol == "rate" else "moduli.csv"
    for name, k in runs.items():
        d = f"{R}/runs/{name}"
        for f in ("series.csv", "run.json", "final.json", "analysis.json", ".workflow-command"):
            check(os.path.exists(f"{d}/{f}"), f"run file missing: {d}/{f}")
        if not os.path.exists(f"{d}/run.json"):
            continue
        rec = json.load(open(f"{d}/run.json"))
        p = rec["protocol"]
        check(p["kind"] == protocol, f"{name}: run.json protocol {p['kind']}")
        if protocol == "rate":
            want = 3 * math.pi * float(k["J"])
            check(abs(p["shear_rate"] - want) <= 1e-12 * want,
                  f"{name}: shear_rate {p['shear_rate']} != 3 pi J = {want}")
            check(rec["stop_reason"] == "strain-reached" and rec["strain"] >= float(cfg["stop_strain"]) - 1e-9,
                  f"{name}: stopped by {rec['stop_reason']} at strain {rec['strain']}, not at stop_strain")
            # Below adaptive_below_J: massless particles with the adaptive step, else the preset's.
            below = cfg.get("adaptive_below_J")
            adaptive = below is not None and float(k["J"]) < float(below)
            numerics = rec["scene"]["numerics"]
            check((numerics["preset"] == "adaptive") == adaptive
                  and (rec["scene"]["material"]["ti"] == 0) == adaptive
                  and ("step_control" in rec) == adaptive,
                  f"{name}: preset {numerics['preset']}, ti {rec['scene']['material']['ti']}: "
                  f"adaptive_below_J = {below} says {'adaptive' if adaptive else cfg['preset']}")
        else:
            period = 2 * math.pi / float(k["omega"])
            check(p["omega"] == float(k["omega"]) and p["amplitude"] == float(k["amplitude"]),
                  f"{name}: omega or amplitude differ in run.json")
            check(rec["time"] >= cfg["cycles"] * period,
                  f"{name}: ran {rec['time']} t_St, less than {cfg['cycles']} periods")
    summaries = ["all"] + (sorted(groups) if cfg.get("groups") else [])
    for s in summaries:
        path = f"{R}/summary/{s}/{table}"
        if not check(os.path.exists(path), f"summary missing: {path}"):
            continue
        rows = list(csv.DictReader(open(path)))
        want = set(runs) if s == "all" else by_group[s]
        check(sorted(r["run"] for r in rows) == sorted(want),
              f"{path}: runs {sorted(r['run'] for r in rows)}, expected {sorted(want)}")
        for r in rows:
            k = runs.get(r["run"])
            if k is None:
                continue
            check(float(r["h0"]) == float(k["h0"]) and int(r["seed"]) == int(k["seed"]) and r["modes"] == k["modes"],
                  f"{path}: {r['run']}: h0, seed or modes differ")
            check(int(r["n"]) == int(cfg["n"]) and float(r["kappa"]) == float(cfg["kappa"]),
                  f"{path}: {r['run']}: n or kappa differ")
            if protocol == "rate":
                check(abs(float(r["J"]) / float(k["J"]) - 1) < 0.01, f"{path}: {r['run']}: J = {r['J']}, sweep's {k['J']}")
                check(all(math.isfinite(float(r[c])) for c in ("mu", "mu_err", "phi", "phi_err", "n1", "n2", "coordination")),
                      f"{path}: {r['run']}: a non-finite mean")
                check(r["steady"] in ("true", "false"), f"{path}: {r['run']}: steady = {r['steady']!r}")
            else:
                check(all(math.isfinite(float(r[c])) for c in ("g_storage", "g_loss", "phase", "third_harmonic")),
                      f"{path}: {r['run']}: a non-finite modulus")
                check(int(r["cycles"]) == cfg["cycles"] - 1,
                      f"{path}: {r['run']}: {r['cycles']} cycles analysed, expected {cfg['cycles'] - 1}")
        if protocol == "rate":
            fits = json.load(open(f"{R}/summary/{s}/fits.json"))["fits"]
            check(len(fits) == len({(runs[n]["modes"], float(runs[n]["h0"])) for n in want}),
                  f"{R}/summary/{s}/fits.json: {len(fits)} series")
        if s == "all":
            lines.append(f"{cfg['name']}: " + "; ".join(
                (f"{r['run']} mu={float(r['mu']):.3g} phi={float(r['phi']):.3g} steady={r['steady']}"
                 if protocol == "rate" else
                 f"{r['run']} G'={float(r['g_storage']):.3g} G''={float(r['g_loss']):.3g} I3/I1={float(r['third_harmonic']):.2g}")
                for r in rows))
    lines.append(f"{cfg['name']}: {len(runs)} runs, {len(summaries)} summaries checked")
print("\n".join(lines))
if problems:
    print("PROBLEMS " + "; ".join(problems))
    sys.exit(1)
EOF
)"; then
    echo "$rheo_checks" | sed 's/^/  /'
    ok "tiny rate and oscillation sweeps: every packing, run file and table row as the sweep files say"
else
    echo "$rheo_checks" | sed 's/^/  /' | tail -n 5
    bad "tiny rate and oscillation sweeps: outputs do not match the sweep files"
fi
check_file "$RATE_DIR/results/tiny-rate/summary/all/mu_phi_vs_J.png" "the rate sweep's flow-curve figure"
check_file "$OSC_DIR/results/tiny-oscillation/summary/all/moduli_vs_omega.png" "the oscillation sweep's moduli figure"
for sweep in rate oscillation; do
    if [ "$sweep" = rate ]; then file="$RATE" dir="$RATE_DIR"; else file="$OSC" dir="$OSC_DIR"; fi
    if smk "$dir" "$file" --cores "$CORES" -n > "$dir/again.log" 2>&1 \
        && grep -q "Nothing to be done" "$dir/again.log"; then
        ok "a second run of the tiny $sweep sweep has nothing to do"
    else
        tail -n 20 "$dir/again.log"
        bad "a second run of the tiny $sweep sweep would redo jobs (see $dir/again.log)"
    fi
done
# A killed rate run resumes as a creep run does: the longest tiny rate run (J = 3e-3, 53 t_St,
# a checkpoint every 10 t_St).
RATE_RUN="results/tiny-rate/runs/h0-0.05_J-3e-3_seed-1"
say "resume check: kill the rate run $RATE_RUN after its first checkpoint"
t0=$SECONDS
resume_check "$WORK/resume-rate" "$RATE" "$RATE_RUN" "$RATE_DIR"
rate_resume_s=$((SECONDS - t0))

# --- the paper sweep, dry run ----------------------------------------------------------------
PAPER="$WF/sweeps/paper.yaml"
PAPER_DIR="$WORK/paper"
mkdir -p "$PAPER_DIR"
say "paper sweep: snakemake -n"
t0=$SECONDS
if smk "$PAPER_DIR" "$PAPER" --cores "$CORES" -n > "$PAPER_DIR/dry-run.log" 2>&1; then
    dry_s=$((SECONDS - t0))
    ok "dry run of the paper sweep"
    # The job counts, against the sweep file read independently: one packing per (h0, seed),
    # one shear and one analyze per distinct (h0, tau, beta, seed) over all groups.
    if counts="$("$PY" - "$PAPER" "$PAPER_DIR/dry-run.log" << 'EOF'
import re, sys, yaml
cfg = yaml.safe_load(open(sys.argv[1]))
runs, packings, figure_groups, figures = set(), set(), 0, 0
for g in cfg["groups"].values():
    seeds = g.get("seeds", cfg["seeds"])
    for h0 in g["h0"]:
        for tau in g["tau"]:
            for beta in g.get("beta", cfg.get("beta", [1])):
                for seed in seeds:
                    runs.add((float(h0), float(tau), float(beta), seed))
                    packings.add((float(h0), seed))
    figure_groups += 1 if g.get("figures") else 0
    figures += len(g.get("figures", []))
want = {"prepare": len(packings), "shear": len(runs), "analyze": len(runs),
        "summary": len(cfg["groups"]) + 1, "figure_set": figure_groups, "figure": figures}
log = open(sys.argv[2]).read()
stats = log[log.index("Job stats:"):]
got = {m.group(1): int(m.group(2)) for m in re.finditer(r"^(\w+)\s+(\d+)$", stats, re.M)}
bad = [f"{k}: {got.get(k)} planned, {v} expected" for k, v in want.items() if got.get(k) != v]
print(got.get("total", "?"))
print("; ".join(f"{k} {v}" for k, v in want.items()))
if bad:
    print("MISMATCH " + "; ".join(bad))
    sys.exit(1)
EOF
)"; then
        paper_jobs="$(echo "$counts" | head -n 1)"
        ok "paper sweep plans $(echo "$counts" | sed -n 2p) ($paper_jobs jobs)"
    else
        bad "paper sweep job counts: $(echo "$counts" | tail -n 1)"
    fi
else
    dry_s=$((SECONDS - t0))
    tail -n 30 "$PAPER_DIR/dry-run.log"
    bad "dry run of the paper sweep failed (see $PAPER_DIR/dry-run.log)"
fi

# --- the rheometer sweeps, dry runs ----------------------------------------------------------
# The job counts of each, against the sweep file read independently: a packing per (scene, h0,
# seed), a shear and an analyze per distinct run, a table per group and one over all runs.
t0=$SECONDS
rheo_jobs=()
for name in flow-curve flow-curve-quick oscillation; do
    file="$WF/sweeps/$name.yaml"
    dir="$WORK/dry-$name"
    mkdir -p "$dir"
    if smk "$dir" "$file" --cores "$CORES" -n > "$dir/dry-run.log" 2>&1; then
        if counts="$("$PY" - "$file" "$dir/dry-run.log" << 'EOF'
import re, sys, yaml
cfg = yaml.safe_load(open(sys.argv[1]))
lists = {"rate": ("J",), "oscillatory": ("omega", "amplitude")}[cfg["protocol"]]
groups = cfg.get("groups") or {"sweep": {}}
runs, packings = set(), set()
for g in groups.values():
    scene = g.get("scene", cfg.get("scene"))
    for h0 in g.get("h0", cfg.get("h0")):
        for seed in g.get("seeds", cfg["seeds"]):
            packings.add((scene, float(h0), seed))
            points = [()]
            for key in lists:
                points = [p + (float(v),) for p in points for v in g.get(key, cfg.get(key))]
            runs.update((scene, float(h0), seed) + p for p in points)
want = {"prepare": len(packings), "shear": len(runs), "analyze": len(runs),
        "rheology": len(groups) + 1 if cfg.get("groups") else 1}
log = open(sys.argv[2]).read()
stats = log[log.index("Job stats:"):]
got = {m.group(1): int(m.group(2)) for m in re.finditer(r"^(\w+)\s+(\d+)$", stats, re.M)}
bad = [f"{k}: {got.get(k)} planned, {v} expected" for k, v in want.items() if got.get(k) != v]
print(got.get("total", "?"))
print("; ".join(f"{k} {v}" for k, v in want.items()))
if bad:
    print("MISMATCH " + "; ".join(bad))
    sys.exit(1)
EOF
)"; then
            ok "$name.yaml plans $(echo "$counts" | sed -n 2p) ($(echo "$counts" | head -n 1) jobs)"
            rheo_jobs+=("$name $(echo "$counts" | head -n 1)")
        else
            bad "$name.yaml job counts: $(echo "$counts" | tail -n 1)"
        fi
    else
        tail -n 30 "$dir/dry-run.log"
        bad "dry run of $name.yaml failed (see $dir/dry-run.log)"
    fi
done
rheo_dry_s=$((SECONDS - t0))

finish
