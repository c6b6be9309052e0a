"""The worked study of docs/python.md (python/examples/inertia_study.py) runs, and its numbers are the
command line's for the same settings."""

import csv
import json
import os
import subprocess

from conftest import SOURCE_DIR


def test_inertia_study_quick_matches_nadir_bisect_at_every_point(cli, python_exe, tmp_path):
    script = os.path.join(SOURCE_DIR, "python", "examples", "inertia_study.py")
    p = subprocess.run([python_exe, script, "--quick", "--out", str(tmp_path)], capture_output=True,
                       text=True, check=True, env=os.environ)
    assert "wrote" in p.stdout
    with open(tmp_path / "inertia_study.csv") as f:
        rows = list(csv.DictReader(f))
    assert [float(r["inertia_scale"]) for r in rows] == [0.5, 1.0, 1.5]
    for r in rows:
        _, out, _ = cli.run("bisect", "--case", "ieee9", "--set", f"inertia_scale={r['inertia_scale']}",
                            "--horizon", 60, "--scenarios", 100, "--seed", 1, "--quiet", "--json", "-")
        want = json.loads(out)
        assert float(r["mu_star_pu"]) == want["mu_star"]
        assert r["status"] == want["status"] and r["binding"] == want["binding"]["subformula"]
    # More inertia, slower frequency fall: μ* grows with H on this case.
    mus = [float(r["mu_star_pu"]) for r in rows]
    assert mus == sorted(mus) and mus[0] < mus[-1]
    # The figure exists exactly when matplotlib does (the script says which).
    has_matplotlib = "matplotlib is not installed" not in p.stdout
    assert (tmp_path / "inertia_study.png").exists() == has_matplotlib
