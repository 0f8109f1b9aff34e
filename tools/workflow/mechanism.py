#!/usr/bin/env python3
"""The tables of docs/results.md's issue-11 verdict, from stored run folders (run.json and
analysis.json, as in data/results/NAME/runs/): per (h0, tau, beta), the mean and sample standard
deviation over seeds of every creep-time reading and of the pairs' half-opening times and
strains; and the fit Delta = b t_sep of Eq. (5) for each reading.

    python3 tools/workflow/mechanism.py data/results/paper-normal/runs/*/ [--h-sep 1] [--csv OUT]

The readings (softdyn analyze, docs/model.md "Analysis"):
  lines      the two-line Delta of the whole run (the paper's Fig. 2b), flowing runs only
  rise_half  when the smoothed strain rate has completed half of its rise from the creep to the
             flow rate (runs whose strain passed 100 %)
  rise_90    the same at 90 %
The fit: ln b = mean ln(T / t_sep) over the runs with a reading, se(b) = b s / sqrt(n). Eq. (5)
with h_sep (default d): Poiseuille 1/2 ln(h_sep/h0) for h0 >= kappa^(2/3), Hertz
1/4 [kappa^(4/3)/h0^2 - 1] + 1/2 ln(h_sep/kappa^(2/3)) below. Times in t_St, h0 in d, tau in P.
Standard library only.
"""

import argparse
import csv
import json
import math
import sys
from pathlib import Path


def t_sep(h0, kappa, h_sep):
    c = kappa ** (2.0 / 3.0)
    if h0 >= c:
        return 0.5 * math.log(h_sep / h0)
    return 0.25 * (kappa ** (4.0 / 3.0) / h0**2 - 1.0) + 0.5 * math.log(h_sep / c)


def load(run_dir):
    d = Path(run_dir)
    r = json.loads((d / "run.json").read_text())
    a = json.loads((d / "analysis.json").read_text())
    m = r["scene"]["material"]
    opening = {o["column"]: o for o in a.get("pair_openings", [])}
    rise = a.get("rate_rise") or {}
    dil = a.get("dilation") or {}
    flowed = a["final_strain"] >= 1.0
    row = {
        "run": d.name,
        "h0": m["h0"],
        "kappa": m["kappa"],
        "tau": r["protocol"]["tau"],
        "beta": r["protocol"]["beta"],
        "seed": r["scene"]["system"]["seed"],
        "modes": "normal"
        if not (r["scene"]["modes"]["sliding"] or r["scene"]["modes"]["rotation"])
        else "all",
        "state": a["state"],
        "final_strain": a["final_strain"],
        "lines": a["delta"],
        "rise_half": rise.get("t_half") if flowed else None,
        "rise_90": rise.get("t_90") if flowed else None,
        "gamma_rise_half": rise.get("gamma_half") if flowed else None,
        "dilation": dil.get("relative"),
        "gamma_dilation_90": dil.get("gamma_90"),
    }
    for col in ("open_2h0", "open_10h0", "open_cutoff"):
        o = opening.get(col, {})
        row["t_" + col] = o.get("t")
        row["gamma_" + col] = o.get("gamma")
    return row


def mean_sd(xs):
    xs = [x for x in xs if x is not None]
    if not xs:
        return None, None, 0
    m = sum(xs) / len(xs)
    sd = (sum((x - m) ** 2 for x in xs) / (len(xs) - 1)) ** 0.5 if len(xs) > 1 else None
    return m, sd, len(xs)


def fmt(m, sd=None, n=None, digits=3):
    if m is None:
        return "-"
    s = f"{m:.{digits}g}"
    if sd is not None:
        s += f" ± {sd:.2g}"
    return s


def fit_b(rows, key, h_sep):
    lr = [math.log(r[key] / t_sep(r["h0"], r["kappa"], h_sep)) for r in rows if r[key]]
    n = len(lr)
    if n == 0:
        return None
    m = sum(lr) / n
    s = (sum((x - m) ** 2 for x in lr) / (n - 1)) ** 0.5 if n > 1 else None
    b = math.exp(m)
    return b, (b * s / n**0.5 if s is not None else None), s, n


COLUMNS = [
    ("lines", "Delta"),
    ("rise_half", "t_rise_half"),
    ("rise_90", "t_rise_90"),
    ("t_open_2h0", "t_open_2h0"),
    ("gamma_open_2h0", "g_open_2h0"),
    ("t_open_10h0", "t_open_10h0"),
    ("gamma_open_10h0", "g_open_10h0"),
    ("t_open_cutoff", "t_open_cut"),
    ("gamma_open_cutoff", "g_open_cut"),
    ("gamma_rise_half", "g_rise_half"),
    ("dilation", "dilation"),
    ("gamma_dilation_90", "g_dil_90"),
]


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("runs", nargs="+", help="run folders (run.json + analysis.json)")
    p.add_argument("--h-sep", type=float, default=1.0, help="h_sep of Eq. (5), in d")
    p.add_argument("--csv", help="write the per-group table to this CSV file")
    args = p.parse_args()
    rows = []
    for d in args.runs:
        try:
            rows.append(load(d))
        except (OSError, KeyError, ValueError) as e:
            print(f"skipping {d}: {e}", file=sys.stderr)
    if not rows:
        sys.exit("no run folder could be read")
    groups = {}
    for r in rows:
        groups.setdefault((r["modes"], r["kappa"], r["h0"], r["tau"], r["beta"]), []).append(r)
    out = []
    head = ["modes", "kappa", "h0", "tau", "beta", "runs", "flowing", "t_sep"] + [
        name for _, name in COLUMNS
    ]
    print("  ".join(head))
    for key in sorted(groups):
        g = groups[key]
        modes, kappa, h0, tau, beta = key
        ts = t_sep(h0, kappa, args.h_sep)
        line = [modes, f"{kappa:g}", f"{h0:g}", f"{tau:g}", f"{beta:g}", str(len(g)),
                str(sum(r["state"] == "flowing" for r in g)), f"{ts:.3g}"]
        rec = dict(zip(head[:8], line))
        for k, name in COLUMNS:
            m, sd, n = mean_sd([r[k] for r in g])
            digits = 2 if k.startswith("gamma") or k == "dilation" else 3
            line.append(fmt(m, sd, n, digits))
            rec[name] = "" if m is None else m
            rec[name + "_sd"] = "" if sd is None else sd
            rec[name + "_n"] = n
        print("  ".join(line))
        out.append(rec)
    print(f"\nfit T = b t_sep (h_sep = {args.h_sep:g} d), per reading and modes:")
    for modes in sorted({r["modes"] for r in rows}):
        sub = [r for r in rows if r["modes"] == modes]
        for k in ("lines", "rise_half", "rise_90", "t_open_2h0"):
            f = fit_b(sub, k, args.h_sep)
            if f is None:
                continue
            b, se, s, n = f
            print(f"  {modes:<7} {k:<11} b = {b:.3g} ± {se if se is None else round(se, 3)}"
                  f" (n = {n}, spread of ln(T/t_sep) {s if s is None else round(s, 3)})")
    if args.csv:
        fields = list(out[0].keys())
        with open(args.csv, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=fields)
            w.writeheader()
            w.writerows(out)


if __name__ == "__main__":
    main()
