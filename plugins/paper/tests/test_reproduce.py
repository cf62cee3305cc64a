"""famsec reproduce: bad input, claims, the smoke preset end to end, rerun, resumption."""

from __future__ import annotations

import csv
import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import attrs
import pytest
from famsec_paper.claims import BANDS, Check, judge
from famsec_paper.experiments import check_request, reproduce
from famsec_paper.presets import EXPERIMENTS, PRESETS, preset
from famsec_paper.shipped import ASSESSMENT_FILES, load_shipped
from famsec_paper.sweeps import SweepConfig

import famsec_core as fc
from famsec_core.cli import main
from famsec_core.errors import ParameterError
from famsec_core.store import DISTRIBUTIONS, ResultStore
from famsec_core.values import FactorResult, Flag, Interval

FIGURES = {"1": ("xq.png", "distributions.png"), "2": ("xq.png", "distributions.png"),
           "3": ("surrogate.png", "candidates.png"), "4": ("surrogate.png", "candidates.png"),
           "classes": ("xq.png", "distributions.png"),
           "pomdp": ("xq.png", "distributions.png", "sensors.png")}


def test_every_preset_has_every_experiment_with_the_paper_parameters():
    for p in PRESETS.values():
        assert set(p.experiments) == set(EXPERIMENTS)
    paper = preset("paper").experiments
    assert paper["3"].trusted["depth"] == 8 and paper["4"].design["solver.exploration"] == (
        10.0, 1000.0)


def _mcts(depths, iterations, exploration):
    return tuple((f"depth {d}", "mcts", {"depth": d, "iterations": iterations,
                                          "exploration": exploration}) for d in depths)


#: The paper's Table 2 for the direct experiments, written out: the shipped files
#: must expand to exactly these settings.
TABLE_2 = {
    "1": ({"network": "original", "p_trans": 0.7, "discount": 0.90, "rwd_exit": 2000.0,
           "rwd_caught": -2000.0, "rwd_sense": -200.0, "max_steps": 100},
          _mcts(range(1, 11), 100, 1000.0), "depth 9", "depth"),
    "2": ({"network": "medium", "p_trans": 0.7, "discount": 0.95, "rwd_exit": 2000.0,
           "rwd_caught": -2000.0, "rwd_sense": -200.0, "max_steps": 100},
          _mcts(range(1, 29, 3), 1000, 2000.0), "depth 25", "depth"),
    "classes": ({"network": "original", "p_trans": 0.8, "discount": 0.95, "rwd_exit": 2000.0,
                 "rwd_caught": -2000.0, "rwd_sense": -100.0, "max_steps": 100},
                (("value iteration", "value-iteration", {}),
                 *_mcts((1, 3, 6, 10, 15, 30), 2000, 2000.0)), "value iteration", "solver"),
}
EPISODES = {"paper": 250, "quick": 40, "smoke": 8}
EXP2_DEPTHS = {"paper": tuple(range(1, 29, 3)), "quick": (1, 7, 13, 19, 25, 28),
               "smoke": (1, 13, 25)}


@pytest.mark.parametrize("name", list(PRESETS))
@pytest.mark.parametrize("key", list(TABLE_2))
def test_the_shipped_files_expand_to_the_presets(name, key):
    """A preset's direct experiment is its shipped file with only episodes (and, for
    experiment 2, the depths) changed; the plan gives the paper's settings."""
    experiment = preset(name).experiments[key]
    assessment = experiment.assessment()
    assert attrs.evolve(assessment, episodes=250, sweep=load_shipped(experiment.file).sweep) \
        == load_shipped(experiment.file)
    config = SweepConfig.from_plan(key, assessment.plan())
    task, settings, trusted, varies = TABLE_2[key]
    if key == "2":
        settings = _mcts(EXP2_DEPTHS[name], 1000, 2000.0)
    assert (config.task, config.solvers, config.trusted, config.varies) == (
        task, settings, trusted, varies)
    assert config.episodes == assessment.episodes == EPISODES[name]
    assert assessment.seed == 0 and experiment.assessment(seed=5).seed == 5


@pytest.mark.parametrize("key", [k for k in ASSESSMENT_FILES if k != "pomdp-sensors"])
def test_each_shipped_file_runs_at_a_small_size(key):
    """Each shipped file, with 3 episodes and two values per axis, runs as it is declared:
    the trusted setting's x_Q is 1 and every setting has both factors."""
    a = load_shipped(ASSESSMENT_FILES[key])
    grid = {"1": {"solver.depth": (1, 9)}, "2": {"solver.depth": (1, 25)},  # trusted depth
            "classes": {"solver.depth": (1, 3)},
            "pomdp": {"solver.depth": (2, 5), "solver.iterations": (100,)}}[key]
    a = attrs.evolve(a, episodes=3, sweep=attrs.evolve(a.sweep, grid=grid))
    result = a.run(progress=False, store=None)
    trusted = a.trusted.label
    assert trusted in result.labels() and result[trusted]["x_Q"].value == pytest.approx(1.0)
    for c in result.candidates:
        assert [f.kind for f in c.report.factors] == ["x_Q", "x_O"] and c.run.n == 3


#: The pomdp experiment's task (the original network, the authors' sensors, uniform start).
POMDP_TASK = {"network": "original", "p_trans": 0.8, "discount": 0.95, "rwd_exit": 2000.0,
              "rwd_caught": -2000.0, "rwd_sense": -100.0, "max_steps": 100,
              "world_start": "uniform", "prior": "same"}
POMDP_GRID = {"paper": ((2, 5, 10, 20), (100, 1000, 10000)),
              "quick": ((2, 5, 10, 20), (100, 1000, 10000)), "smoke": ((2, 10), (100, 1000))}


@pytest.mark.parametrize("name", list(PRESETS))
def test_the_pomdp_files_expand_to_the_presets(name):
    """pomdp's comparison: QMDP, POMCP over the grid (c = 2000), the clairvoyant reference,
    QMDP trusted, on the original network with the authors' sensors at tp 0.85 / fp 0.15;
    its sensor sweep: QMDP and the clairvoyant reference at tp 0.6 .. 0.95, fp = 1 - tp,
    no trusted reference."""
    from famsec_paper.pomdp import CLAIRVOYANT, QMDP, SensorsConfig

    experiment = preset(name).experiments["pomdp"]
    comparison = experiment.solvers.assessment()
    config = SweepConfig.from_plan("pomdp", comparison.plan())
    depths, budgets = POMDP_GRID[name]
    pomcp = tuple((f"POMCP depth {d}, {n} its", "pomcp",
                   {"depth": d, "iterations": n, "exploration": 2000.0})
                  for d in depths for n in budgets)
    assert config.task_name == "vip-escort-sensors"
    assert config.task == {**POMDP_TASK, "tp": 0.85, "fp": 0.15}
    assert config.solvers == ((QMDP, "qmdp", {}), *pomcp, (CLAIRVOYANT, "clairvoyant", {}))
    assert config.trusted == QMDP and config.episodes == EPISODES[name]
    sensors = experiment.sensors.assessment(seed=4)
    assert sensors.trusted is None and sensors.seed == 4
    plan = sensors.plan()
    assert SensorsConfig.from_plan(plan) == SensorsConfig(
        sensors.title, POMDP_TASK, (QMDP, CLAIRVOYANT),
        ((0.6, 0.4), (0.75, 0.25), (0.85, 0.15), (0.95, 0.05)), EPISODES[name])
    assert all(not p.task.fully_observed for p in plan.points)


def test_a_shipped_file_name_must_be_shipped():
    with pytest.raises(ParameterError, match="no shipped assessment file 'experiment-5.toml' "
                       r"\(shipped: experiment-1.toml, experiment-2.toml, classes.toml, "
                       r"pomdp.toml, pomdp-sensors.toml\)"):
        load_shipped("experiment-5.toml")


@pytest.mark.parametrize("kwargs, match", [
    ({"which": "5"}, "unknown experiment '5'"),
    ({"which": "clases"}, "did you mean 'classes'"),
    ({"preset_name": "fast"}, "unknown preset 'fast'"),
    ({"workers": 0}, "workers 0 must be an integer >= 1"),
    ({"seed": -3}, "seed -3 must be an integer >= 0"),
])
def test_bad_requests_fail_before_any_work(tmp_path, kwargs, match):
    args = {"which": "all", "preset_name": "quick", "out": tmp_path / "out", "workers": None,
            "rerun": None, "seed": 0, **kwargs}
    with pytest.raises(ParameterError, match=match):
        check_request(**args)
    assert not (tmp_path / "out").exists()


def test_output_folder_that_is_a_file_and_rerun_in_a_missing_folder(tmp_path):
    f = tmp_path / "file"
    f.write_text("x")
    with pytest.raises(ParameterError, match="is a file"):
        check_request("1", "quick", f, None, None)
    with pytest.raises(ParameterError, match="does not exist"):
        check_request("1", "quick", tmp_path / "out", None, tmp_path / "missing" / "t.rrd")
    assert not (tmp_path / "out").exists()


def test_a_rerun_file_the_recorder_cannot_write_fails_before_any_work(tmp_path):
    with pytest.raises(ParameterError, match=r"must end in \.rrd"):
        check_request("1", "quick", tmp_path / "out", None, tmp_path / "traces.txt")
    assert not (tmp_path / "out").exists()


def test_output_or_rerun_folder_under_a_file(tmp_path):
    f = tmp_path / "file"
    f.write_text("x")
    f.chmod(0o755)
    with pytest.raises(ParameterError, match="is a file"):
        check_request("1", "quick", f / "sub", None, None)
    with pytest.raises(ParameterError, match="is a file"):
        check_request("1", "quick", tmp_path / "out", None, f / "t.rrd")


def test_cli_bad_input_is_one_line_and_writes_nothing(tmp_path, capsys):
    code = main(["reproduce", "7", "--out", str(tmp_path / "o"), "--store",
                 str(tmp_path / "s")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "unknown experiment '7'" in err[0]
    assert not (tmp_path / "o").exists() and not (tmp_path / "s").exists()


def test_cli_bad_input_stops_before_a_cluster_is_started(tmp_path, capsys, monkeypatch):
    import famsec_paper.cli as paper_cli

    def no_cluster(*_args, **_kwargs):
        raise AssertionError("a cluster was started for a request that fails its checks")

    monkeypatch.setattr(paper_cli, "execution", no_cluster)
    code = main(["reproduce", "7", "--scheduler", "local:2", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "unknown experiment '7'" in err[0]


def test_cli_bad_numbers_are_one_line(tmp_path, capsys):
    for flag, value in (("--workers", "two"), ("--seed", "-1"), ("--workers", "0")):
        code = main(["reproduce", "1", flag, value, "--out", str(tmp_path / "o"),
                     "--store", str(tmp_path / "s")])
        err = capsys.readouterr().err.strip().splitlines()
        assert code == 2 and len(err) == 1 and err[0].startswith("famsec: error:"), err
    assert not (tmp_path / "o").exists() and not (tmp_path / "s").exists()


def test_import_from_a_fresh_interpreter():
    code = ("from famsec_paper import experiment_classes, reproduce, PRESETS; "
            "assert callable(experiment_classes) and callable(reproduce) and PRESETS")
    subprocess.run([sys.executable, "-c", code], check=True, timeout=60)


def test_a_claim_without_simulated_settings_is_not_tested():
    assert judge("c", [Check("missing", BANDS["about"])], {}).verdict == "not tested"
    part = judge("c", [Check("a", BANDS["about"]), Check("missing", BANDS["about"])],
                 {"a": _result(1.0, 0.97, 1.03)})
    assert part.verdict == "agrees" and "not simulated" in part.details[1]


def test_report_shows_flag_messages_in_markdown_and_html(tmp_path):
    from famsec_paper.report import Section, html_report, markdown, result_flags

    flagged = attrs.evolve(_result(0.8, 0.7, 0.9), flags=(
        Flag("rewards-outside-range", "candidate rewards [-5, 1] fall outside [-4, 1]"),))
    flags = result_flags("depth 2", flagged)
    assert flags == [Flag("rewards-outside-range",
                          "depth 2, x_Q: candidate rewards [-5, 1] fall outside [-4, 1]")]
    flags.append(Flag("timeouts", "3 of 40 episodes (8%) timed out after max_steps"))
    section = Section("1", "Experiment 1: depth", "intro", [], [], [], [], notes=("a note",),
                      flags=flags)
    header = {"preset": "smoke", "seed": 0, "workers": 1, "seconds": 1.0,
              "versions": {"famsec": "0", "python": "3"}}
    md = markdown([section], header, tmp_path)
    assert "- a note\n- **warning**: depth 2, x_Q: candidate rewards [-5, 1] fall outside" in md
    assert "- **warning**: 3 of 40 episodes (8%) timed out after max_steps" in md
    page = html_report([section], header)
    assert "<li><b>warning</b>: 3 of 40 episodes (8%) timed out after max_steps</li>" in page
    assert "rewards-outside-range" not in md + page  # people read the message, not the code


def _result(value, lo, hi):
    return FactorResult("solver-quality", "x_Q", value, "label",
                        interval=Interval(lo, hi))


def test_claims_are_judged_with_the_interval():
    band = BANDS["slightly less"]
    assert judge("c", [Check("a", band)], {"a": _result(0.8, 0.7, 0.9)}).verdict == "agrees"
    assert judge("c", [Check("a", band)], {"a": _result(1.0, 0.9, 1.1)}).verdict == \
        "within noise"
    assert judge("c", [Check("a", band)], {"a": _result(1.2, 1.1, 1.3)}).verdict == \
        "disagrees"
    both = judge("c", [Check("a", band), Check("b", band)],
                 {"a": _result(0.8, 0.7, 0.9), "b": _result(1.2, 1.1, 1.3)})
    assert both.verdict == "disagrees" and len(both.details) == 2
    outside = Check("a", BANDS["about"], outside=True)
    assert judge("c", [outside], {"a": _result(0.5, 0.4, 0.6)}).verdict == "agrees"
    assert judge("c", [Check("a", None, target=0.83)],
                 {"a": _result(0.7, 0.6, 0.9)}).verdict == "within noise"


@pytest.fixture(scope="module")
def smoke(tmp_path_factory):
    root = tmp_path_factory.mktemp("smoke")
    rep = reproduce("all", preset_name="smoke", out=root / "out", workers=2, seed=3,
                    rerun=root / "traces.rrd", quiet=True, store=root / "store")
    return rep, root


def test_smoke_preset_end_to_end_writes_everything(smoke):
    rep, root = smoke
    out = root / "out"
    assert rep.report_html.stat().st_size > 10_000 and rep.report_md.stat().st_size > 1_000
    html = rep.report_html.read_text()
    assert "data:image/png;base64," in html and "<img src=" not in html  # self-contained
    for key in EXPERIMENTS:
        folder = out / f"experiment-{key}"
        for name in FIGURES[key]:
            assert (folder / name).stat().st_size > 5_000, name
        with (folder / "results.csv").open() as fh:
            rows = list(csv.DictReader(fh))
        assert rows
        summary = json.loads((folder / "summary.json").read_text())
        assert summary["seed"] == 3 and summary["versions"]["famsec"]
        assert summary["reward_range"]["low"] < summary["reward_range"]["high"]
        assert summary["claims"], key


def test_each_experiment_folder_holds_the_assessment_it_ran(smoke):
    """The direct experiments' assessment.toml is the declaration that ran; experiments 3
    and 4 save their surrogate beside the assessment that used it as trusted reference."""
    from famsec_core.assessment import SurrogateTrusted, load

    rep, root = smoke
    for key in ("1", "2", "classes"):
        a = rep.results[key].assessment
        assert a.seed == 3 and a.episodes == 8
        assert load(root / "out" / f"experiment-{key}" / "assessment.toml") == a
    pomdp = rep.results["pomdp"]
    folder = root / "out" / "experiment-pomdp"
    assert load(folder / "assessment.toml") == pomdp.comparison.assessment
    assert load(folder / "sensors-assessment.toml") == pomdp.sensors.assessment
    assert pomdp.sensors.assessment.seed == 3 and pomdp.sensors.assessment.episodes == 8
    for key in ("3", "4"):
        folder = root / "out" / f"experiment-{key}"
        result = rep.results[key]
        assert result.model_file == folder / "surrogate-model.json"
        again = load(folder / "assessment.toml")
        assert again.trusted == SurrogateTrusted(folder / "surrogate-model.json")
        assert again == attrs.evolve(result.assessment, trusted=again.trusted)
        assert len(result.direct_results) == len(result.points) == 2
        for point, check in zip(result.points, result.direct_results, strict=True):
            assert check.reward_range == result.reward_range  # the training data's range
            assert point.direct is check.trusted[0].run


def test_smoke_invariants(smoke):
    rep, _ = smoke
    for key in ("1", "2", "classes"):
        result = rep.results[key]
        assert result.trusted.x_q.value == pytest.approx(1.0, abs=1e-12)
        for s in result.settings:
            assert 0 < s.x_q.value < 2 and -1 <= s.x_o.value <= 1
            assert s.distribution.n == 8
            assert result.reward_range.low <= s.distribution.samples.min()
        section = next(sec for sec in rep.sections if sec.key == key)
        timed_out = any(ep.outcome == "timeout" for s in result.settings
                        for ep in s.distribution.episodes)
        assert any(f.code == "timeouts" for f in section.flags) == timed_out
        flagged = sum(len(s.x_q.flags) + len(s.x_o.flags) for s in result.settings)
        assert sum(f.code != "timeouts" for f in section.flags) == flagged
    for key in ("3", "4"):
        result = rep.results[key]
        assert len(result.points) == 2
        for p in result.points:
            for r in (*p.x_q.values(), *p.x_q_direct.values()):
                assert 0 < r.value < 2 and math.isfinite(r.value)


def test_smoke_pomdp(smoke):
    """The pomdp experiment: QMDP trusted (x_Q 1), every setting with both factors, the
    sensor sweep with x_O only, the clairvoyant reference's episodes the same at every tp
    (it ignores the sensors), the sensor data and the expectations in the outputs."""
    from famsec_paper.pomdp import CLAIRVOYANT, QMDP

    rep, root = smoke
    result = rep.results["pomdp"]
    comparison, sensors = result.comparison, result.sensors
    assert comparison.trusted.label == QMDP
    assert comparison.trusted.x_q.value == pytest.approx(1.0, abs=1e-12)
    assert [s.label for s in comparison.settings][-1] == CLAIRVOYANT
    for s in comparison.settings:
        assert 0 < s.x_q.value < 2 and -1 <= s.x_o.value <= 1 and s.distribution.n == 8
        assert comparison.reward_range.low <= s.distribution.samples.min()
    assert [s.tp for s in sensors.of(QMDP)] == [0.6, 0.75, 0.85, 0.95]
    clair = [s.distribution.samples.tolist() for s in sensors.of(CLAIRVOYANT)]
    assert all(c == clair[0] for c in clair)
    assert clair[0] == comparison[CLAIRVOYANT].distribution.samples.tolist()
    # tp 0.85 is the comparison's task: the same QMDP episodes
    assert sensors.of(QMDP)[2].distribution.samples.tolist() == \
        comparison.trusted.distribution.samples.tolist()
    for c in sensors.result.candidates:
        assert [f.kind for f in c.report.factors] == ["x_O"]
    folder = root / "out" / "experiment-pomdp"
    with (folder / "sensors.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert [(r["setting"], float(r["tp"])) for r in rows] == [
        (s.label, s.tp) for s in sensors.settings]
    section = next(sec for sec in rep.sections if sec.key == "pomdp")
    assert {c.source for c in section.claims} == {"by construction (sanity check)",
                                                 "expected (not in the paper)"}
    assert any("clairvoyant" in n and "not a bound" in n for n in section.notes)
    assert "Sensor sweep: x_O as the sensors improve" in rep.report_md.read_text()


def test_the_x_o_difference_is_paired_and_its_verdict_follows_its_interval():
    from famsec_paper.pomdp import SensorSetting, _rises, x_o_difference

    x_o = fc.create("factor", "upm-lpm")

    def setting(tp, samples):
        dist = fc.RewardDistribution.from_samples(samples)
        return SensorSetting("QMDP", tp, 1 - tp, dist, x_o.assess(fc.OutcomeEvidence(dist)))

    low = setting(0.6, [-2000.0, 1500.0, 1500.0, -2000.0, 1700.0, 1600.0])
    high = setting(0.95, [1500.0, 1500.0, 1500.0, -2000.0, 1700.0, 1600.0])
    d, iv = x_o_difference(high, low)
    assert d == pytest.approx(high.x_o.value - low.x_o.value) and d > 0.1
    assert iv.low <= d <= iv.high and iv.low >= 0   # paired: one episode better, none worse
    assert _rises("c", high, low, "").verdict == "agrees"
    assert _rises("c", high, low, "", by=d + 0.01).verdict == "within noise"
    assert _rises("c", low, high, "").verdict == "disagrees"
    assert _rises("c", low, low, "", by=0.0).verdict == "disagrees"   # no rise at all
    swapped = setting(0.95, [1500.0, -2000.0, 1500.0, -2000.0, 1700.0, 1600.0])
    assert x_o_difference(swapped, low)[0] == pytest.approx(0.0)       # one for one
    assert _rises("c", swapped, low, "", by=0.0).verdict == "within noise"


def test_rerun_recording_has_the_entities(smoke):
    rep, _ = smoke
    paths = set(fc.get_registry().get("recorder", "rerun").entities(rep.rerun))
    assert any(p.startswith("/experiment-1/network") for p in paths)
    assert any("/experiment-classes/episodes/" in p for p in paths)
    assert any("/histograms/" in p for p in paths)
    assert any(p.startswith("/experiment-1/x_q") for p in paths)
    assert any(p.startswith("/experiment-pomdp/episodes/QMDP") for p in paths)
    assert any(p.startswith("/experiment-pomdp/x_q/100-its") for p in paths)
    assert any(p.startswith("/experiment-pomdp/sensors/x_o") for p in paths)


def test_a_rerun_of_the_same_configuration_is_served_by_the_store(smoke, tmp_path):
    rep, root = smoke
    again = reproduce(["1", "classes"], preset_name="smoke", out=tmp_path / "again",
                      workers=2, seed=3, quiet=True, store=root / "store")
    for key in ("1", "classes"):
        for old, new in zip(rep.results[key].settings, again.results[key].settings,
                            strict=True):
            assert new.distribution.provenance["store"]["hit"] is True
            assert new.distribution.samples.tolist() == old.distribution.samples.tolist()
    changed = reproduce("1", preset_name="smoke", out=tmp_path / "seed4", workers=2, seed=4,
                        quiet=True, store=root / "store")
    # A new seed recomputes every setting; the trusted setting (depth 9) is read back from
    # the trusted run this assessment made just before, with the same configuration.
    trusted = changed.results["1"].config.trusted
    hits = {s.label: s.distribution.provenance["store"]["hit"]
            for s in changed.results["1"].settings}
    assert hits.pop(trusted) is True and not any(hits.values())


def test_killed_run_resumes_and_equals_an_uninterrupted_run(smoke, tmp_path):
    """Kill a run after its first finished setting; the resumed run equals the fixture's."""
    rep, _ = smoke
    famsec = Path(sys.executable).with_name("famsec")
    store = tmp_path / "store"
    cmd = [str(famsec), "reproduce", "1", "--preset", "smoke", "--seed", "3", "--workers",
           "1", "--quiet", "--store", str(store)]
    env = {**os.environ, "CI": "true"}
    proc = subprocess.Popen([*cmd, "--out", str(tmp_path / "killed")], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        if ResultStore(store).keys(DISTRIBUTIONS):
            break
        time.sleep(0.005)
    killed_midway = proc.poll() is None
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    done_before = len(ResultStore(store).keys(DISTRIBUTIONS))
    assert killed_midway and 1 <= done_before < 10
    assert not (tmp_path / "killed" / "report.html").exists()
    resumed = subprocess.run([*cmd, "--out", str(tmp_path / "resumed")], env=env, check=False,
                             capture_output=True, text=True, timeout=300)
    assert resumed.returncode == 0, resumed.stderr
    with (tmp_path / "resumed" / "experiment-1" / "samples.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    expected = [(s.label, float(r)) for s in rep.results["1"].settings
                for r in s.distribution.samples]
    assert [(r["setting"], float(r["reward"])) for r in rows] == expected




def test_the_report_loads_in_a_browser_with_every_figure(smoke, famsec_browser, tmp_path):
    from famsec_core.reports.browser import render

    rep, _ = smoke
    shown = render(rep.report_html, tmp_path / "report.png", browser=famsec_browser)
    images = sum(len(names) for names in FIGURES.values())
    assert shown.dom.count('src="data:image/png;base64,') == images
    for section in rep.sections:
        assert f'id="exp-{section.key}"' in shown.dom
    assert shown.dom.count("class=\"badge\"") >= sum(len(s.claims) for s in rep.sections)
    assert "<summary>data table</summary>" in shown.dom
    data = (tmp_path / "report.png").read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 50_000  # a page was drawn
