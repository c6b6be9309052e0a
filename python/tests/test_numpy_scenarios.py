"""Scenarios given as numpy arrays: the same μ* as the same scenarios in an `.npy` file, read in
place (no copy) when the layout allows, converted once when it does not, checked as the file is."""

import json
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import nadir
from conftest import without_timing

# smib at a 60 s horizon: N = 60 s / 0.5 s = 120 steps (the case's Δt), m + n = 1 channel.
SMIB = dict(horizon=60)


@pytest.fixture(scope="module")
def smib_npy(tmp_path_factory, cli):
    """200 random scenarios of smib written by `nadir bisect --write-scenarios`, and the CLI's
    record of the bisection over them read back from the file."""
    d = tmp_path_factory.mktemp("npy")
    npy = d / "w.npy"
    cli.run("bisect", "--case", "smib", "--horizon", 60, "--scenarios", 200, "--seed", 5,
            "--write-scenarios", npy)
    want = cli.json("bisect", "--case", "smib", "--horizon", 60, "--scenarios-file", npy,
                    tmp_path=d)
    return npy, want


def test_array_gives_the_mu_star_of_the_same_scenarios_in_an_npy_file(smib_npy, cli, tmp_path):
    npy, want = smib_npy
    w = np.load(npy)
    assert w.shape == (200, 120, 1) and w.dtype == np.float64 and w.flags.c_contiguous
    r = nadir.bisect("smib", scenarios=w, **SMIB)
    assert r.mu_star == want["mu_star"]
    assert r.critical_scenario == want["critical_scenario"]
    assert r.binding == want["binding"] and r.audit == want["audit"]
    assert r.risk["eps_nonconvex"] == want["risk"]["eps_nonconvex"]
    # Only the scenario set's name differs (the problem's "file" and the risk's wording): the array
    # is named by its shape, the file by its path.
    name = "<numpy array (200, 120, 1)>"
    assert r.problem["scenarios"]["file"] == name
    exp = json.loads(json.dumps(without_timing(want)).replace(json.dumps(str(npy))[1:-1], name))
    assert without_timing(r.json()) == exp
    # The path itself gives the CLI's record exactly.
    assert without_timing(nadir.bisect("smib", scenarios=str(npy), **SMIB).json()) == without_timing(want)
    # And the random scenarios they were drawn from give the same μ*.
    assert nadir.bisect("smib", scenarios=200, seed=5, **SMIB).mu_star == want["mu_star"]


def test_memory_mapped_and_converted_arrays_give_the_same_mu_star(smib_npy):
    npy, want = smib_npy
    mm = np.load(npy, mmap_mode="r")  # read-only memory map: read in place
    r = nadir.bisect("smib", scenarios=mm, **SMIB)
    assert r.mu_star == want["mu_star"]
    assert r.problem["scenarios"]["file"] == "<numpy array (200, 120, 1)>"
    # Fortran order and float32 need one conversion; the name says so, the numbers of float64
    # Fortran order are unchanged (a reordering, not a rounding).
    f = np.asfortranarray(np.load(npy))
    r = nadir.bisect("smib", scenarios=f, **SMIB)
    assert r.mu_star == want["mu_star"]
    assert "copied to float64 C order from float64" in r.problem["scenarios"]["file"]
    # A strided view (every other scenario) is converted too, and gives the μ* of those scenarios.
    sub = np.load(npy)[::2]
    assert nadir.bisect("smib", scenarios=sub, **SMIB).mu_star == \
        nadir.bisect("smib", scenarios=np.ascontiguousarray(sub), **SMIB).mu_star


def test_a_large_array_is_not_copied(tmp_path):
    # Peak resident memory of a fresh interpreter: a 173 MB scenario array (ieee9 at a 60 s
    # horizon: 200 scenarios × 12000 steps × 9 channels × 8 bytes), then the bisection over it. A
    # copy of the array would raise the peak by another 173 MB; the engine's own memory (one
    # trajectory workspace per thread, the monitors) is a few MB. 64 MB of slack leaves room for
    # that and for allocator noise while still catching any copy of the array.
    script = textwrap.dedent("""
        import resource, numpy as np, nadir
        rng = np.random.default_rng(0)
        w = rng.uniform(-1.0, 1.0, size=(200, 12000, 9))   # float64, C order
        before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        r = nadir.bisect("ieee9", scenarios=w, horizon=60, audit_points=0)
        after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        print(before, after, r.status, r.problem["scenarios"]["file"])
    """)
    p = subprocess.run([sys.executable, "-W", "ignore", "-c", script], capture_output=True,
                       text=True, check=True)
    before, after, status, name = p.stdout.split(maxsplit=3)
    before_mb, grown_mb = int(before) / 1024, (int(after) - int(before)) / 1024
    assert status == "ok" and name.strip() == "<numpy array (200, 12000, 9)>"
    assert before_mb > 173  # the array is resident before the call
    assert grown_mb < 64, f"peak RSS grew by {grown_mb:.0f} MB during bisect: the array was copied"


def test_one_scenario_array_w_drives_simulate_as_the_same_file(smib_npy, cli, tmp_path):
    npy, _ = smib_npy
    w = np.load(npy)[7]  # (N, m+n): one scenario
    one = tmp_path / "one.npy"
    np.save(one, w[np.newaxis])
    want = cli.json("simulate", "--case", "smib", "--horizon", 60, "--scenarios-file", one,
                    "--mu", 0.5, tmp_path=tmp_path)
    s = nadir.simulate("smib", 0.5, w=w, **SMIB)
    assert s.rho == want["rho"] and s.subformulas == want["subformulas"]
    assert np.array_equal(s.w, w)  # the disturbance the run used is the one given
    # Scenario 7 of the whole array (scenarios=) and of the file: the same run.
    assert nadir.simulate("smib", 0.5, scenarios=np.load(npy), scenario=7, **SMIB).rho == s.rho
    assert nadir.simulate("smib", 0.5, scenarios=str(npy), scenario=7, **SMIB).rho == s.rho


def test_array_values_and_shape_are_checked_as_the_file_reader_checks_them(smib_npy, cli, tmp_path):
    npy, _ = smib_npy
    w = np.load(npy)[:3].copy()
    # Wrong number of steps: the file reader's message, naming the array instead of the path.
    with pytest.raises(nadir.InputError) as e:
        nadir.bisect("smib", scenarios=w, horizon=30)
    bad = tmp_path / "w3.npy"
    np.save(bad, w)
    msg, _ = cli.error("bisect", "--case", "smib", "--horizon", 30, "--scenarios-file", bad)
    assert str(e.value) == msg.replace(f"{bad}: .npy array", "<numpy array (3, 120, 1)>: array")
    assert "hint: the steps must match horizon/dt" in str(e.value)
    # A NaN, and |w| > 1 without allow_unbounded: named by scenario, step and channel.
    w[1, 17, 0] = np.nan
    with pytest.raises(nadir.InputError, match=r"scenario 1, step 17, channel 0: value nan is not a "
                                               r"finite number"):
        nadir.bisect("smib", scenarios=w, **SMIB)
    w[1, 17, 0] = 1.5
    with pytest.raises(nadir.InputError, match=r"scenario 1, step 17, channel 0: value 1.5 has \|w\| > 1"):
        nadir.bisect("smib", scenarios=w, **SMIB)
    assert nadir.bisect("smib", scenarios=w, allow_unbounded=True, **SMIB).status in ("ok", "not_binding")
    with pytest.raises(nadir.InputError, match="dimension"):
        nadir.bisect("smib", scenarios=np.zeros(120), **SMIB)
    with pytest.raises(nadir.InputError, match="holds no scenario"):
        nadir.bisect("smib", scenarios=np.zeros((0, 120, 1)), **SMIB)
