"""Bad input raises nadir.InputError (a ValueError) with the command line's message; Ctrl-C stops a
long bisection promptly and returns its partial result; the GIL is released while the engine runs."""

import signal
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import pytest

import nadir


def test_input_error_is_a_value_error():
    assert issubclass(nadir.InputError, ValueError)
    assert issubclass(nadir.NadirWarning, UserWarning)


# (command-line arguments, the same input from Python); "{sig}" is a signal CSV of five samples,
# which the Python call names by its path so that the two messages can be compared verbatim.
@pytest.mark.parametrize("cli_args, call", [
    (["case", "--case", "no_such_case"], lambda sig: nadir.Case.load("no_such_case")),
    (["case", "--case", "ieee9", "--set", "inertia_scale=-1"],
     lambda sig: nadir.Case.load("ieee9", settings={"inertia_scale": -1})),
    (["case", "--case", "ieee9", "--set", "no_such_setting=1"],
     lambda sig: nadir.Case.load("ieee9", settings={"no_such_setting": 1})),
    (["simulate", "--case", "smib", "--mu", 0.1, "--spec", "no_such_spec"],
     lambda sig: nadir.simulate("smib", 0.1, spec="no_such_spec")),
    (["simulate", "--case", "ieee9", "--mu", 0.1, "--dt", 0.05, "--horizon", 10],
     lambda sig: nadir.simulate("ieee9", 0.1, dt=0.05, horizon=10)),
    (["bisect", "--case", "smib", "--scenarios-file", "/nonexistent/w.npy"],
     lambda sig: nadir.bisect("smib", scenarios="/nonexistent/w.npy")),
    (["bisect", "--case", "smib", "--beta", 1.5], lambda sig: nadir.bisect("smib", beta=1.5)),
    (["bisect", "--case", "smib", "--tol", -1], lambda sig: nadir.bisect("smib", tol=-1)),
    (["stl", "--formula", "always[0,2](f >= ) and g", "--signal", "{sig}"],
     lambda sig: nadir.stl.robustness("always[0,2](f >= ) and g", signals={"f": np.ones(5)},
                                      name=sig)),
    (["risk", "--Q", 0], lambda sig: nadir.risk(Q=0)),
    (["risk", "--target", 2], lambda sig: nadir.risk(target=2)),
])
def test_input_errors_carry_the_command_lines_message(cli, tmp_path, cli_args, call):
    sig = tmp_path / "sig.csv"
    sig.write_text("f\n1\n1\n1\n1\n1\n")
    args = [str(a).replace("{sig}", str(sig)) for a in cli_args]
    want, kind = cli.error(*args)
    with pytest.raises(nadir.InputError) as e:
        call(str(sig))
    if kind == "error":
        assert str(e.value) == want, args
    else:
        # A bad flag value: the CLI names the flag ("--beta: RULE", "nadir risk: Q = 0: RULE"),
        # Python the keyword and its value ("beta = 1.5: RULE"); the rule is the same text.
        rule = want.split(": ", 1)[1]
        assert str(e.value).endswith(rule), (args, str(e.value), want)


def test_stl_parse_error_has_the_caret_under_the_offending_token():
    with pytest.raises(nadir.InputError) as e:
        nadir.stl.robustness("always[0,2](f >= ) and g", signals={"f": np.ones(5)})
    lines = str(e.value).splitlines()
    caret = next(line for line in lines if line.strip() == "^")
    formula_line = lines[lines.index(caret) - 1]
    assert formula_line[caret.index("^")] == ")"


def test_argument_errors_name_the_argument():
    with pytest.raises(nadir.InputError, match="mu = -1"):
        nadir.simulate("smib", -1.0)
    with pytest.raises(nadir.InputError, match="give at most one of w, scenarios and profile"):
        nadir.simulate("smib", 0.1, w=np.zeros((10, 2)), profile="step")
    with pytest.raises(nadir.InputError, match="'F_nadir_x' is not a parameter of spec 'uk'"):
        nadir.bisect("smib", params={"F_nadir_x": 49.0})
    with pytest.raises(nadir.InputError, match="on_interrupt = 'ignore'"):
        nadir.bisect("smib", scenarios=1, horizon=10, on_interrupt="ignore")
    with pytest.raises(TypeError, match="case"):
        nadir.bisect(3.0)


# A bisection that runs for minutes: ieee9 over Q = 200 000 scenarios on one thread, at a 60 s
# horizon or at the main job's 1800 s. The engine polls its stop flag inside every simulation (a
# few samples of work) and the calling thread looks for the signal every 50 ms, so the time from
# Ctrl-C to the return is about 50 ms plus the return's bookkeeping, at either horizon.
# The child says "ready" once its progress callback has seen `ready_at` scenarios done, and the
# parent sends SIGINT a fixed time after that: what the test needs (scenarios checked before the
# signal) is then a fact the child reported, not a guess of how fast a loaded machine runs.
_LONG = textwrap.dedent("""
    import sys, time, nadir
    case = nadir.Case.load("ieee9")
    mode, horizon, ready_at = sys.argv[1], float(sys.argv[2]), int(sys.argv[3])
    seen = [0]
    def progress(done, total, mu):
        if 0 < ready_at and seen[0] < ready_at <= done:
            print("ready", done, flush=True)
        seen[0] = done
    print("start", flush=True)  # nothing but the call below after it
    try:
        r = nadir.bisect(case, horizon=horizon, scenarios=200000, threads=1, on_interrupt=mode,
                         progress=progress)
    except KeyboardInterrupt:
        print("raised", time.monotonic(), flush=True)
        sys.exit(0)
    print("returned", time.monotonic(), r.status, r.mu_star, r.counts["simulations"], seen[0],
          flush=True)
""")


def _interrupt_after(mode, seconds, horizon=60.0, ready_at=0):
    """Starts the long bisection, waits until it reports `ready_at` scenarios done (0: until it
    starts), then `seconds` more, and sends SIGINT. Returns the child's last line and the time
    from the signal to the child's return."""
    p = subprocess.Popen([sys.executable, "-W", "ignore", "-c", _LONG, mode, str(horizon), str(ready_at)],
                         stdout=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "start"
    if ready_at > 0:
        line = p.stdout.readline().split()
        assert line and line[0] == "ready" and int(line[1]) >= ready_at, line
    time.sleep(seconds)
    sent = time.monotonic()
    p.send_signal(signal.SIGINT)
    out, _ = p.communicate(timeout=300)
    assert p.returncode == 0, out
    fields = out.split()
    return fields, float(fields[1]) - sent


def test_ctrl_c_stops_a_long_bisect_and_returns_the_partial_result():
    # SIGINT 0.5 s after 128 scenarios were reported done: rounds of fewer than 64 scenarios are
    # checked only once every refinement before them finished, so scenarios 0 … 62 are known by
    # then and checked > 0 whatever the machine's load.
    fields, latency = _interrupt_after("return", 0.5, ready_at=128)
    print(f"SIGINT to return: {latency:.3f} s")
    assert fields[0] == "returned" and fields[2] == "interrupted"
    mu_star, simulations, checked = float(fields[3]), int(fields[4]), int(fields[5])
    # Stopped early, after the scenarios 0 … checked−1 of the last progress report.
    assert 0 < checked < 200000 and 0 < simulations < 200000
    # The partial μ* is exactly μ*_Q of those scenarios (scenario i depends only on the seed and
    # i), hence an upper bound on μ*_Q of all 200 000.
    assert nadir.bisect("ieee9", horizon=60, scenarios=checked).mu_star == mu_star
    # ~50 ms (the signal poll) on an idle machine; the bound allows a machine loaded by parallel
    # builds.
    assert latency < 3.0, f"KeyboardInterrupt took {latency:.2f} s to stop the bisection"


def test_ctrl_c_stops_the_main_jobs_bisect_inside_a_refinement():
    # At the 1800 s horizon a refinement level simulates several full-length runs (seconds of
    # work); the stop flag is polled inside them, so the return does not wait for the level.
    fields, latency = _interrupt_after("return", 3.0, horizon=1800.0)
    print(f"SIGINT to return at 1800 s: {latency:.3f} s")
    assert fields[0] == "returned" and fields[2] == "interrupted"
    mu_star, checked = float(fields[3]), int(fields[5])
    assert 0 <= checked < 200000
    if checked > 0:
        assert nadir.bisect("ieee9", scenarios=checked, audit_points=0).mu_star == mu_star
    assert latency < 3.0, f"KeyboardInterrupt took {latency:.2f} s to stop the bisection"


def test_ctrl_c_with_on_interrupt_raise_propagates_keyboard_interrupt():
    fields, latency = _interrupt_after("raise", 1.0)
    print(f"SIGINT to KeyboardInterrupt: {latency:.3f} s")
    assert fields[0] == "raised"
    assert latency < 3.0


_LONG_SIMULATE = textwrap.dedent("""
    import sys, time, nadir
    print("start", flush=True)
    try:
        nadir.simulate("ieee9", 0.1, horizon=float(sys.argv[1]), integrator="cvode")
    except KeyboardInterrupt:
        print("raised", time.monotonic(), flush=True)
        sys.exit(0)
    print("returned", time.monotonic(), flush=True)
""")


def test_ctrl_c_stops_a_long_simulate_with_keyboard_interrupt():
    # CVODE over 2 h of ieee9 at 5 ms outputs: minutes of work. The stop flag is polled at every
    # sample, so Ctrl-C raises KeyboardInterrupt about 50 ms later, not when the run ends.
    p = subprocess.Popen([sys.executable, "-W", "ignore", "-c", _LONG_SIMULATE, "7200"],
                         stdout=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "start"
    time.sleep(2.0)
    sent = time.monotonic()
    p.send_signal(signal.SIGINT)
    out, _ = p.communicate(timeout=300)
    assert p.returncode == 0, out
    fields = out.split()
    assert fields[0] == "raised", out
    latency = float(fields[1]) - sent
    print(f"SIGINT to KeyboardInterrupt in simulate: {latency:.3f} s")
    assert latency < 3.0, f"KeyboardInterrupt took {latency:.2f} s to stop the simulation"


# ieee9 over 60 s on one thread: a call of about half a second on an idle machine (1.3 s at load 3.5).
GIL_SCENARIOS = 600


def test_the_gil_is_released_while_the_engine_runs():
    # A Python thread keeps counting while a bisection runs on the main thread: with the GIL held
    # for the whole call the counter would stand still until it returns.
    ticks = []
    running = threading.Event()

    def count():
        running.set()
        while len(ticks) < 10_000_000 and not done.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.001)

    done = threading.Event()
    t = threading.Thread(target=count)
    t.start()
    running.wait()
    t0 = time.monotonic()
    r = nadir.bisect("ieee9", horizon=60, scenarios=GIL_SCENARIOS, threads=1)
    t1 = time.monotonic()
    done.set()
    t.join()
    assert r.status == "ok"
    during = [x for x in ticks if t0 < x < t1]
    # With the GIL released the thread ticks all through the call (about once a millisecond on an
    # idle machine, less often on a loaded one, where each wake-up waits for a core); a held GIL
    # allows no tick between the call's first and last bytecode (the interpreter switches threads
    # only between bytecodes), so one gap would span nearly the whole call. The test therefore
    # bounds the largest gap between ticks, the call's ends included, by half the call: a rate
    # threshold (ticks per second) failed on a loaded machine without the GIL being held.
    edges = [t0] + during + [t1]
    largest_gap = max(b - a for a, b in zip(edges, edges[1:]))
    assert t1 - t0 > 0.2 and len(during) >= 10, (len(during), t1 - t0)
    assert largest_gap < 0.5 * (t1 - t0), (largest_gap, t1 - t0, len(during))


def test_progress_callback_sees_the_scenarios_done():
    seen = []
    r = nadir.bisect("ieee9", horizon=120, scenarios=400, threads=1,
                     progress=lambda done, total, mu: seen.append((done, total, mu)))
    assert r.status == "ok" and seen
    assert all(total == 400 for _, total, _ in seen)
    assert all(done >= 0 for done, _, _ in seen)  # never a call before the engine's first report
    assert [d for d, _, _ in seen] == sorted(d for d, _, _ in seen)
    assert seen[-1][0] == 400 and seen[-1][2] == pytest.approx(r.mu_star)


def test_progress_callback_waits_for_the_engines_first_report():
    # The calling thread polls every 50 ms; at a 600 s horizon the set-up and the undisturbed run
    # take longer than that before the engine reports anything. The callback used to be called
    # then with (−1, 0, 0.0): a total of 0 that failed the test above on a loaded machine.
    seen = []
    r = nadir.bisect("ieee9", horizon=600, scenarios=1, threads=1,
                     progress=lambda done, total, mu: seen.append((done, total, mu)))
    assert r.status == "ok" and seen
    assert all(done >= 0 and total == 1 for done, total, _ in seen), seen[:3]
