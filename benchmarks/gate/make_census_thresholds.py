#!/usr/bin/python3
"""Writes a census thresholds file (rsp-bench --gate format, docs/benchmarks.md) from the
summary.json of an rsp-bench run: each bound is the measured value with a margin, and the measured
values are kept beside it (keys measured_*). Usage:
  make_census_thresholds.py RUN/summary.json OUT.json "how the run was made"
Margins: corner-angle median / mean / p95 +15% (rounded up to 0.1 deg); Hausdorff x2; Newton
iterations +30% (at least +3); flips after integrate: the measured count (a recorded bound);
quads +-15%; scaled Jacobian min -0.1. A model whose row is not ok is an error: the census lists
only models that run end to end."""
import json, math, sys

def up(x, step):
    return math.ceil(x / step - 1e-9) * step

def main():
    summary, out, how = sys.argv[1], sys.argv[2], sys.argv[3]
    rows = json.load(open(summary))["rows"]
    models = {}
    for r in rows:
        if r["tool"] != "rsp-remesh":
            continue
        if r["status"] != "ok" or not r.get("valid_quad_mesh"):
            sys.exit(f"{r['model']}: row is {r['status']} ({r.get('message', '')}); fix it or drop it from the manifest")
        m, f, a = r["metrics"], r.get("stage_facts", {}), r["metrics"]["angle_deviation_deg"]
        quads = m["num_faces"]
        its = f["rsp_iterations"]
        models[r["model"]] = {
            "median": round(up(1.15 * a["median"], 0.1), 1),
            "mean": round(up(1.15 * a["mean"], 0.1), 1),
            "p95": round(up(1.15 * a["p95"], 0.1), 1),
            "hausdorff": float(f"{2 * m['hausdorff']:.2g}"),
            "max_rsp_iterations": its + max(3, math.ceil(0.3 * its)),
            "max_integrate_flips": f["integrate_flips"],
            "min_quads": math.floor(0.85 * quads),
            "max_quads": math.ceil(1.15 * quads),
            "min_scaled_jacobian": round(max(-1.0, m["scaled_jacobian_min"] - 0.1), 3),
            "measured_quads": quads,
            "measured_median": round(a["median"], 3),
            "measured_mean": round(a["mean"], 3),
            "measured_p95": round(a["p95"], 3),
            "measured_max": round(a["max"], 2),
            "measured_hausdorff": m["hausdorff"],
            "measured_rsp_iterations": its,
            "measured_rsp_max_residual": f.get("rsp_max_residual"),
            "measured_integrate_flips": f["integrate_flips"],
            "measured_scale_steps": f.get("scale_steps"),
            "measured_scaled_jacobian_min": round(m["scaled_jacobian_min"], 4),
            "measured_wall_seconds": round(r["wall_seconds"], 1),
        }
    doc = {"how_chosen": how + " Margins: " + __doc__.split("Margins: ")[1].split(" A model")[0].replace("\n", " "),
           "models": models}
    with open(out, "w") as o:
        json.dump(doc, o, indent=2)
        o.write("\n")

main()
