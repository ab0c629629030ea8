"""d3po.train / d3po.evaluate / python -m d3po: the Rust trainer in-process."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import d3po
from d3po import metrics


def test_train_returns_the_final_report_and_writes_the_run(dst_run: dict) -> None:
    run = Path(dst_run["run_dir"])
    for name in ("config.json", "metrics.jsonl", "model.d3po", "checkpoint.json", "eval.json"):
        assert (run / name).is_file(), name
    assert dst_run == {**json.loads((run / "eval.json").read_text()), "run_dir": str(run)}
    config = json.loads((run / "config.json").read_text())
    assert config["env"] == "deep-sea-treasure-v0" and config["seed"] == 101 and config["steps"] >= 20_000
    # The report's HV is the HV of its own front (recomputed here).
    m = dst_run["metrics"]
    assert metrics.hypervolume(dst_run["front"], m["ref_point"]) == pytest.approx(m["hv"]["value"], rel=1e-12)


def test_evaluate_both_protocols(dst_run: dict) -> None:
    model = Path(dst_run["run_dir"]) / "model.d3po"
    paper = d3po.evaluate(model, protocol="paper")
    authors = d3po.evaluate(model, protocol="authors", prefs=64)
    assert paper["protocol"]["name"] == "paper" and len(paper["preferences"]) == 100
    assert authors["protocol"]["name"] == "authors" and len(authors["preferences"]) == 64
    assert d3po.evaluate(model, protocol="paper", threads=1) == paper == d3po.evaluate(model, threads=2)
    for bad in (0, -1, 1.5, True):
        with pytest.raises(ValueError, match="threads must be a positive integer"):
            d3po.evaluate(model, threads=bad)
    for r in (paper, authors):
        m = r["metrics"]
        assert metrics.hypervolume(r["front"], m["ref_point"]) == pytest.approx(m["hv"]["value"], rel=1e-12)
        assert metrics.expected_utility(r["front"], metrics.equally_spaced_weights(2, 100)) == pytest.approx(m["eu"], rel=1e-9)


def test_training_is_reproducible_from_its_seed(dst_run: dict, tmp_path: Path) -> None:
    # With another thread count, too: threads change no result.
    again = d3po.train("deep-sea-treasure-v0", 20_000, seed=101, out=tmp_path / "again", quiet=True, threads=3)
    assert again["returns"] == dst_run["returns"]
    a = (Path(dst_run["run_dir"]) / "model.d3po").read_bytes()
    assert (tmp_path / "again" / "model.d3po").read_bytes() == a


def test_overrides_and_options_reach_the_trainer(tmp_path: Path) -> None:
    d3po.train("deep-sea-treasure-v0", 2_048, out=tmp_path / "r", quiet=True, lr=1e-3, hidden=[16, 16], norm_obs=False)
    cfg = json.loads((tmp_path / "r" / "config.json").read_text())["config"]
    assert (cfg["lr"], cfg["hidden"], cfg["norm_obs"]) == (1e-3, [16, 16], False)


def test_failures_raise_with_the_cli_messages(tmp_path: Path) -> None:
    with pytest.raises(d3po.D3poError, match="no-such-env-v0"):
        d3po.train("no-such-env-v0", 1_000, out=tmp_path / "a", quiet=True)
    with pytest.raises(d3po.D3poError, match="learning_rate"):
        d3po.train("deep-sea-treasure-v0", 1_000, out=tmp_path / "b", quiet=True, learning_rate=0.1)
    with pytest.raises(ValueError, match="preset"):
        d3po.train("deep-sea-treasure-v0", 1_000, out=tmp_path / "c", preset="fast")  # type: ignore[arg-type]
    with pytest.raises(d3po.D3poError, match="missing.d3po"):
        d3po.evaluate(tmp_path / "missing.d3po")


def test_bad_numbers_raise_value_error_naming_the_argument(tmp_path: Path) -> None:
    # Issue 29: steps=-5 showed clap's usage text, a negative seed raised OverflowError.
    for kwargs, name in [({"steps": -5}, "steps"), ({"steps": 10, "seed": -1}, "seed"),
                         ({"steps": 2.5}, "steps"), ({"steps": 10, "seed": 2**64}, "seed")]:
        with pytest.raises(ValueError, match=f"^{name} must be an integer"):
            d3po.train("deep-sea-treasure-v0", out=tmp_path / "x", quiet=True, **kwargs)
    for kwargs, name in [({"seed": -3}, "seed"), ({"prefs": 0}, "prefs"), ({"episodes": -1}, "episodes")]:
        with pytest.raises(ValueError, match=f"^{name} must be an integer"):
            d3po.evaluate(tmp_path / "missing.d3po", **kwargs)
    assert not (tmp_path / "x").exists()


def test_quiet_training_prints_nothing(tmp_path: Path, capfd: pytest.CaptureFixture[str]) -> None:
    d3po.train("deep-sea-treasure-v0", 1_024, out=tmp_path / "q", quiet=True)
    assert capfd.readouterr().err == ""


def test_python_envs_use_this_interpreter(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    # Issue 29: the bridge took `python3` from PATH (or a checkout's .venv),
    # not the interpreter that has the package. A module on PYTHONPATH (the
    # "module:Env" form) records which interpreter imported it; where this one
    # lacks Gymnasium, the error must name it instead.
    (tmp_path / "d3po_which_python.py").write_text(
        "import sys, pathlib\n"
        f"pathlib.Path({str(tmp_path / 'which')!r}).write_text(sys.executable)\n"
    )
    monkeypatch.delenv("D3PO_PYTHON", raising=False)
    monkeypatch.setenv("PYTHONPATH", str(tmp_path))
    monkeypatch.chdir(tmp_path)
    with pytest.raises(d3po.D3poError) as e:
        d3po.train("gym:d3po_which_python:Nothing-v0", 100, out=tmp_path / "g", quiet=True)
    assert "D3PO_PYTHON" not in os.environ, "restored afterwards"
    if "cannot import" in str(e.value):
        assert f"in {sys.executable} " in str(e.value), str(e.value)
    else:
        assert (tmp_path / "which").read_text() == sys.executable, str(e.value)


def test_the_error_type_is_named_from_the_package() -> None:
    assert d3po.D3poError.__module__ == "d3po"
    assert d3po.gym.PolicyAgent is not None  # no separate import needed


def test_python_m_d3po_is_the_command_line(tmp_path: Path) -> None:
    def cli(*args: str) -> subprocess.CompletedProcess[str]:
        return subprocess.run([sys.executable, "-m", "d3po", *args], capture_output=True, text=True, timeout=120)

    assert "deep-sea-treasure-v0" in cli("env", "list").stdout
    version = cli("--version")
    assert version.returncode == 0 and d3po.__version__ in version.stdout
    bad = cli("train", "--nope")
    assert bad.returncode == 2 and "--nope" in bad.stderr
    front = tmp_path / "front.csv"
    front.write_text("1,3\n2,2\n3,1\n")
    out = cli("metrics", "--front", str(front), "--ref", "0,0")
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["hv"]["value"] == 6.0


SCRIPT = """
import sys, time, d3po
mode, out = sys.argv[1], sys.argv[2]
if mode == "train":
    d3po.train("deep-sea-treasure-v0", 50_000_000, out=out, eval_every=0, rollout_steps=64)
elif mode == "resume":
    d3po.train("deep-sea-treasure-v0", int(sys.argv[3]), out=out, resume=True, quiet=True)
    print("resumed", flush=True)
else:
    d3po.train("deep-sea-treasure-v0", 1024, out=out, quiet=True)
    print("trained", flush=True)
    for k in range(2):
        try:
            time.sleep(60)
        except KeyboardInterrupt:
            print(f"python caught Ctrl-C {k}", flush=True)
"""


def _start(tmp_path: Path, *args: str) -> subprocess.Popen[str]:
    script = tmp_path / "job.py"
    script.write_text(SCRIPT)
    return subprocess.Popen(
        [sys.executable, str(script), *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )


def test_ctrl_c_saves_the_checkpoint_raises_keyboard_interrupt_and_resumes(tmp_path: Path) -> None:
    out = tmp_path / "run"
    job = _start(tmp_path, "train", str(out))
    # Wait for the first committed checkpoint, then Ctrl-C.
    deadline = time.monotonic() + 120
    while not (out / "metrics.jsonl").exists() or (out / "metrics.jsonl").stat().st_size < 2_000:
        assert time.monotonic() < deadline and job.poll() is None, job.communicate()
        time.sleep(0.05)
    job.send_signal(signal.SIGINT)
    _, err = job.communicate(timeout=120)
    assert "KeyboardInterrupt" in err, err
    assert "continue with --resume" in err, err
    ckpt = json.loads((out / "checkpoint.json").read_text())
    logged = (out / "metrics.jsonl").read_text().splitlines()
    assert ckpt["updates"] == len(logged) > 0
    # Resume adds exactly one more update.
    steps = ckpt["steps"] + 64 * 4
    job = _start(tmp_path, "resume", str(out), str(steps))
    stdout, err = job.communicate(timeout=120)
    assert job.returncode == 0 and "resumed" in stdout, err
    assert len((out / "metrics.jsonl").read_text().splitlines()) == len(logged) + 1


def test_after_train_python_gets_its_ctrl_c_back(tmp_path: Path) -> None:
    job = _start(tmp_path, "sleep", str(tmp_path / "run"))
    assert job.stdout is not None
    assert job.stdout.readline().strip() == "trained"
    for k in range(2):
        time.sleep(0.3)
        job.send_signal(signal.SIGINT)
        assert job.stdout.readline().strip() == f"python caught Ctrl-C {k}"
    job.wait(timeout=60)
    assert job.returncode == 0, job.stderr.read() if job.stderr else ""


def test_release_the_gil_while_training(tmp_path: Path) -> None:
    """A Python thread keeps running while d3po.train works."""
    import threading

    ticks = []
    stop = threading.Event()

    def tick() -> None:
        while not stop.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.01)

    t = threading.Thread(target=tick)
    t.start()
    start = time.monotonic()
    d3po.train("deep-sea-treasure-v0", 60_000, out=tmp_path / "g", quiet=True, eval_every=0)
    took = time.monotonic() - start
    stop.set()
    t.join()
    during = [x for x in ticks if start < x < start + took]
    # A held GIL lets no tick happen during the call (≈ 2 s); released, about
    # one per 10 ms.
    assert len(during) >= 3, (len(during), took)


def test_a_directory_holding_a_run_is_refused_unless_resumed_or_overwritten(tmp_path: Path) -> None:
    out = tmp_path / "run"
    first = d3po.train("deep-sea-treasure-v0", 512, out=out, quiet=True, eval_prefs=2)
    model = (out / "model.d3po").read_bytes()
    with pytest.raises(d3po.D3poError, match="holds a run.*--overwrite"):
        d3po.train("deep-sea-treasure-v0", 512, seed=1, out=out, quiet=True, eval_prefs=2)
    assert (out / "model.d3po").read_bytes() == model
    with pytest.raises(ValueError, match="pass one"):
        d3po.train("deep-sea-treasure-v0", 1024, out=out, resume=True, overwrite=True)
    again = d3po.train("deep-sea-treasure-v0", 512, seed=1, out=out, quiet=True, overwrite=True, eval_prefs=2)
    assert json.loads((out / "config.json").read_text())["seed"] == 1
    assert again["run_dir"] == first["run_dir"] == str(out)
