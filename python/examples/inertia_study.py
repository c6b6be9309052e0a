"""μ* against inertia on the IEEE 9-bus case: the worked study of docs/python.md.

Every point scales all machines' inertia constants H by the same factor (the case setting
inertia_scale) and runs the bisection over the same Q random scenarios (the same seed: common random
numbers, so the curve's shape is not sampling noise). Writes the table as CSV and, when matplotlib
is installed, the curve as a PNG.

    PYTHONPATH=build/python /usr/bin/python3 python/examples/inertia_study.py [--quick] [--out DIR]

--quick: 60 s horizon, Q = 100, three points (seconds); without it: the `uk` spec's full 1800 s
horizon, Q = 1000, nine points (a few minutes on two cores).
"""

import argparse
import csv
import os

import nadir


def study(scales, horizon, Q):
    rows = []
    for s in scales:
        case = nadir.Case.load("ieee9", settings={"inertia_scale": s})
        r = nadir.bisect(case, spec="uk", scenarios=Q, seed=1, horizon=horizon)
        rows.append({
            "inertia_scale": s,
            "status": r.status,
            "mu_star_pu": r.mu_star,
            "mu_star_mw": r.mu_star_mw,
            "binding": r.binding["subformula"] if r.binding else "",
            "eps_nonconvex": r.risk["eps_nonconvex"],
        })
        print(f"H x {s:4.2f}: mu* = {r.mu_star:.6f} p.u. ({r.mu_star_mw:.2f} MW), "
              f"binding {rows[-1]['binding']}")
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="60 s horizon, Q = 100, three points")
    ap.add_argument("--out", default=".", help="directory for inertia_study.csv/.png")
    a = ap.parse_args()
    if a.quick:
        scales, horizon, Q = [0.5, 1.0, 1.5], 60.0, 100
    else:
        scales, horizon, Q = [0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0], None, 1000
    rows = study(scales, horizon, Q)
    os.makedirs(a.out, exist_ok=True)
    table = os.path.join(a.out, "inertia_study.csv")
    with open(table, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    print(f"wrote {table}")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no figure (Debian: python3-matplotlib)")
        return
    fig, ax = plt.subplots(figsize=(5, 3.5))
    ax.plot([r["inertia_scale"] for r in rows], [r["mu_star_mw"] for r in rows], "o-")
    ax.set_xlabel("inertia scale (H / H_case)")
    ax.set_ylabel("μ*_Q per disturbed bus (MW)")
    ax.set_title("ieee9, uk spec")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    png = os.path.join(a.out, "inertia_study.png")
    fig.savefig(png, dpi=120)
    print(f"wrote {png}")


if __name__ == "__main__":
    main()
