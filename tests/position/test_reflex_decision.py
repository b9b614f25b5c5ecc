"""The reflex pathway decided per subject by held-out torque (humanjoint/paradigms/impedance/reflex_decision.py)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from conftest import REALDATA, position_trial

from humanjoint.paradigms.impedance.reflex import ReflexSpec
from humanjoint.paradigms.impedance.reflex_decision import decide_reflex, trial_folds, verdict
from humanjoint.synth.position import PositionTruth

#: the field's reflex form: second-order low-pass of 4 Hz, damping 0.7, 40 ms after the stretch
SECOND_ORDER = {"reflex_delay_s": 0.04, "reflex_wn_hz": 4.0, "reflex_zeta": 0.7}


def _subject(gain: float, **reflex):
    truth = PositionTruth(reflex_gain=gain, angles_rad=(-0.1, 0.1), hold_s=5.0, ramp_s=1.0, **{**SECOND_ORDER, **reflex})
    return [position_trial(truth, n)[0] for n in (1, 2)]


def test_folds_hold_out_every_sample_once_and_keep_a_gap():
    folds = trial_folds(2000, 0.005, n_folds=5, blocks_per_fold=4, gap_s=0.05)
    assert len(folds) == 5
    assert np.all(np.sum([test for _, test in folds], axis=0) == 1)
    for fit, test in folds:
        assert not (fit & test).any()
        edges = np.flatnonzero(np.diff(test.astype(int)))  # a held-out block's neighbours are not fitted
        for e in edges:
            assert not fit[max(0, e - 9):e + 11].any()


def test_a_second_order_reflex_is_recovered_and_turned_on():
    """Known answer: a reflex of the fitted form (gain 6 N m s/rad, delay 40 ms, 4 Hz, damping 0.7) raises the
    held-out torque VAF far beyond its SE and every fold finds its delay, natural frequency, damping and gain."""
    decision = decide_reflex(_subject(6.0))
    assert decision.on and decision.gain > 3 * decision.gain_se > 0
    assert decision.summary["reflex_decided"] == "on" and decision.summary["reflex_at_edge"] == 0
    t = decision.table  # each fold fits 80 % of two 12 s trials: the medians close, every fold near
    assert np.median(t.delay_s) == pytest.approx(0.04, abs=0.003)
    assert np.median(t.wn_hz) == pytest.approx(4.0, rel=0.08)
    assert np.median(t.zeta) == pytest.approx(0.7, abs=0.1)
    assert np.median(t.gain_pos) == pytest.approx(6.0, rel=0.05)
    np.testing.assert_allclose(t.delay_s, 0.04, atol=0.006)
    np.testing.assert_allclose(t.wn_hz, 4.0, rtol=0.2)
    np.testing.assert_allclose(t.zeta, 0.7, atol=0.2)
    assert np.all(np.abs(t.gain_neg) < 1.0)  # the direction that carries no reflex


def test_without_a_reflex_the_pathway_stays_off():
    """Known answer: gain 0, so the pathway predicts no better than the intrinsic model."""
    without = decide_reflex(_subject(0.0))
    assert without.verdict == "off" and without.gain <= without.gain_se
    assert set(without.table.columns) >= {"trial", "fold", "vaf_off", "vaf_on", "gain", "delay_s", "wn_hz", "zeta",
                                          "at_edge", "converged"}


def test_a_reflex_outside_the_bounds_ends_on_its_bound_and_is_edge():
    """Known answer: the true delay (40 ms) lies below the bounds offered (70-120 ms), so the fit ends on the
    lower bound; the pathway still predicts held-out torque, but the verdict is edge and off."""
    decision = decide_reflex(_subject(6.0), ReflexSpec(delay_s=(0.07, 0.12)))
    assert decision.verdict == "edge" and not decision.on and decision.gain > decision.gain_se
    assert np.all(decision.table.at_bound.str.contains("delay_s"))
    np.testing.assert_allclose(decision.table.delay_s, 0.07, atol=0.002)


def test_the_rule_reads_gain_and_bounds():
    identified = np.array([True, True, True, False])
    assert verdict(np.array([5.0, 6.0, 5.5, 6.5]), identified)[0] == "on"
    assert verdict(np.array([5.0, 6.0, 5.5, 6.5]), ~identified)[0] == "edge"  # three of four on a bound
    assert verdict(np.array([1.0, -1.0, 0.5, -0.4]), identified)[0] == "off"  # gain within one SE


def test_the_bounds_are_validated_and_the_unit_map_round_trips():
    spec = ReflexSpec()
    params = (0.05, 3.0, 0.8)
    np.testing.assert_allclose(spec.from_unit(spec.to_unit(params)), params)
    assert spec.on_bound((0.02, 3.0, 2.0)) == ["delay_s", "zeta"]
    assert all(not spec.on_bound(p) for p in spec.start_grid())
    with pytest.raises(ValueError, match="wn_hz"):
        ReflexSpec(wn_hz=(5.0, 1.0))


@pytest.mark.skipif(not (REALDATA / "position" / "trial01.csv").exists(), reason="the real recordings are not here")
def test_the_real_ankle_pathway_is_a_reflex_under_plantarflexor_contraction_only(tmp_path):
    """Measured (real data, not a known answer; docs/methods/position.md): trial 1 (plantarflexor contraction)
    gains held-out VAF with a delay of 40-70 ms off its bounds in every fold; trial 4 (dorsiflexor contraction)
    gains little and its delay ends on the 20 ms lower bound in most folds."""
    from humanjoint.io.trial import Trial
    from humanjoint.workflow.stages.ingest import ingest_trial

    trials = []
    for i in (1, 4):
        out = tmp_path / f"trial{i:02d}.parquet"
        ingest_trial(REALDATA / "position" / f"trial{i:02d}.csv", out, "position", metadata={"subject": "RK1", "trial": i})
        trials.append(Trial.load(out))
    decision = decide_reflex(trials, n_folds=3)
    t = decision.table
    print(decision.summary, t.groupby("trial")[["vaf_off", "vaf_on", "delay_s", "wn_hz", "zeta", "at_edge"]].mean())
    plantar, dorsi = t[t.trial == 1], t[t.trial == 4]
    assert (plantar.gain > 10).all() and not plantar.at_edge.any() and plantar.delay_s.between(0.04, 0.07).all()
    assert dorsi.gain.mean() < 5 and dorsi.at_bound.str.contains("delay_s").mean() > 0.5
    assert np.isfinite(decision.gain) and np.isfinite(decision.gain_se)


def test_the_linearized_pathway_is_the_measured_frequency_response_with_half_the_gain():
    """Known answer: a trial with a second-order reflex on one direction (gain 8 N m s/rad): its Welch
    torque/angle response over 1-10 Hz is the intrinsic K + Bs + Is² plus (g+ - g-)/2 · s e^{-sδ} H(s) of the
    true pathway (within 10 %), not without it, nor with the rectifier's whole gain."""
    from humanjoint.figures.position import frequency_response, welch_response
    from humanjoint.paradigms.impedance.reflex import reflex_response

    truth = PositionTruth(reflex_gain=8.0, reflex_delay_s=0.04, reflex_wn_hz=3.0, reflex_zeta=0.6, angles_rad=(0.0,),
                          hold_s=20.0, ramp_s=1.0, stiffness={"shape": "polynomial", "coefficients": [100.0]},
                          torque_sd_nm=0.05)
    trial = position_trial(truth, 1)[0]
    est = welch_response(trial)
    band = ((est.f >= 1) & (est.f <= 10)).to_numpy()
    f, H = est.f[band].to_numpy(), est.H[band].to_numpy()
    s = 2j * np.pi * f
    intrinsic = 100.0 + truth.damping * s + truth.inertia * s * s
    path = {"delay_s": 0.04, "wn_hz": 3.0, "zeta": 0.6, "gain_pos": 8.0, "gain_neg": 0.0}

    def error(Z):
        return float(np.median(np.abs(H - Z) / np.abs(H)))

    assert error(intrinsic + reflex_response(path, f)) < 0.1
    assert error(intrinsic) > 0.3 and error(intrinsic + reflex_response({**path, "gain_pos": 16.0}, f)) > 0.3
    fig = frequency_response("A9", trial, 100.0, truth.damping, truth.inertia, True, pathway=path,
                             intrinsic={"K": 100.0, "B": truth.damping, "I": truth.inertia})
    assert len(fig.axes[0].lines) == 5  # data, intrinsic of each fit, reflex, total
    __import__("matplotlib.pyplot").pyplot.close(fig)


def test_only_the_delay_and_the_low_corner_say_no_reflex():
    spec = ReflexSpec()
    assert spec.not_a_reflex((0.02, 3.0, 0.8)) == ["delay_s"]
    assert spec.not_a_reflex((0.12, 3.0, 0.8)) == ["delay_s"]
    assert spec.not_a_reflex((0.05, 1.0, 0.8)) == ["wn_hz"]
    # the form's limits towards a first-order low-pass (zeta 2) and towards none (15 Hz): still a reflex
    assert spec.not_a_reflex((0.05, 15.0, 2.0)) == [] and spec.on_bound((0.05, 15.0, 2.0)) == ["wn_hz", "zeta"]


def test_a_first_order_reflex_is_on_although_its_damping_ends_on_the_bound():
    """Known answer: the synthetic cohort's reflex form, a first-order low-pass of 50 ms after a 40 ms delay
    (gain 6 N m s/rad). The second-order form holds it with zeta on its upper bound; the delay is identified
    (within 10 ms of the truth: the form's fast pole takes up a few ms), so the verdict is on."""
    truth = PositionTruth(reflex_gain=6.0, reflex_delay_s=0.04, reflex_tau_s=0.05, angles_rad=(-0.1, 0.1),
                          hold_s=5.0, ramp_s=1.0)
    decision = decide_reflex([position_trial(truth, n)[0] for n in (1, 2)])
    assert decision.on and all(row["verdict"] == "on" for row in decision.trials.values())
    assert np.median(decision.table.delay_s) == pytest.approx(0.04, abs=0.01)


def test_the_verdict_is_per_trial_and_the_constant_fit_holds_the_pathway_where_it_is_on():
    """Known answer: one trial with a reflex (gain 6 N m s/rad), one without: the first is on, the second off,
    and the subject's constant fit holds the pathway on the first trial only, with both stiffnesses right."""
    import logging

    from humanjoint.workflow.stages.constant import _with_position

    flat = {"shape": "polynomial", "coefficients": [100.0]}  # k = 100 N m/rad at every angle
    with_reflex = PositionTruth(reflex_gain=6.0, angles_rad=(-0.1, 0.1), hold_s=5.0, ramp_s=1.0, stiffness=flat,
                                **SECOND_ORDER)
    without = PositionTruth(reflex_gain=0.0, angles_rad=(-0.1, 0.1), hold_s=5.0, ramp_s=1.0, stiffness=flat,
                            **SECOND_ORDER)
    one, two = position_trial(with_reflex, 1)[0], position_trial(without, 2)[0]
    decision = decide_reflex([one, two])
    assert decision.trials[1]["verdict"] == "on" and decision.trials[2]["verdict"] == "off"
    rows = _with_position(pd.DataFrame(), [one, two], {"reflex": "auto"}, logging.getLogger("test"))
    assert rows.reflex.tolist() == [True, False]
    assert rows.reflex_decided.tolist() == ["on", "off"]
    assert np.isfinite(rows.reflex_delay_s.iloc[0]) and np.isnan(rows.reflex_delay_s.iloc[1])
    np.testing.assert_allclose(rows.K, 100.0, rtol=0.05)


def _rig_trial(gain: float, seed: int = 3):
    """A 30 s trial of the second generator (humanjoint/synth/position_rig.py) at one angle, k 50 N m/rad, with
    a first-order reflex of ``gain`` [N m s/rad] 45 ms after the stretch (60 ms low-pass) added at its 1 kHz rate
    through the torque sensor's pole: a reflex made otherwise than the pathway's form and the cohort's."""
    from humanjoint.io.position import PositionSettings, to_position_grid
    from humanjoint.io.raw import RawTrial
    from humanjoint.io.trial import Trial
    from humanjoint.synth.position import reflex
    from humanjoint.synth.position_rig import RigTruth, _first_order, _servo, generate_rig_trial

    truth = RigTruth(kind="constant", duration_s=30.0)
    raw, _ = generate_rig_trial(truth, seed)
    fs, n = truth.rate_hz, len(raw)
    rng = np.random.default_rng(seed)  # the generator's own command, drawn again
    clock = max(1, int(round(truth.switch_s * fs)))
    command = truth.perturbation_rad * np.repeat(rng.choice([-1.0, 1.0], size=n // clock + 1), clock)[:n]
    _, omega, _ = _servo(command, fs, truth.servo_hz, truth.servo_zeta)
    torque = raw.torque_nm.to_numpy() + _first_order(reflex(omega, fs, gain, 0.045, 0.06), fs, truth.sensor_pole_hz)
    rec = RawTrial("rig.csv", "position", raw.time_s.to_numpy(), raw.theta_rad.to_numpy(), torque, np.zeros(n), fs,
                   has_target=False)
    return Trial.from_frame(to_position_grid(rec, PositionSettings()), {"subject": "R9", "task": "position", "trial": 1})


def test_on_a_rig_made_otherwise_the_verdict_finds_its_reflex_and_no_false_one():
    """Known answer on the second generator (a servo integrated exactly, coloured torque noise, a sensor pole):
    without a reflex the trial is off; with one (5 N m s/rad, 45 ms) it is on and the delay is found within 10 ms."""
    assert decide_reflex([_rig_trial(0.0)]).trials[1]["verdict"] == "off"
    decision = decide_reflex([_rig_trial(5.0)])
    assert decision.trials[1]["verdict"] == "on"
    assert np.median(decision.table.delay_s) == pytest.approx(0.045, abs=0.01)


def test_the_pathways_compiled_low_pass_is_lfilters_to_the_bit():
    from scipy.signal import lfilter

    from humanjoint.paradigms.impedance.reflex import _lowpass

    rng = np.random.default_rng(4)
    v = rng.normal(0, 0.3, 6000)
    x = np.column_stack([np.maximum(v, 0.0), np.maximum(-v, 0.0)])  # the rectified velocity the pathway filters
    dt = 0.005
    for wn_hz, zeta in ((1.0, 0.3), (4.0, 0.8), (15.0, 2.0)):
        wn = 2.0 * np.pi * wn_hz
        c = 2.0 / dt
        w = c * np.tan(wn * dt / 2.0)
        a = np.array([c * c + 2.0 * zeta * w * c + w * w, 2.0 * (w * w - c * c), c * c - 2.0 * zeta * w * c + w * w])
        b = w * w * np.array([1.0, 2.0, 1.0])
        assert np.array_equal(_lowpass(x, dt, wn, zeta), lfilter(b / a[0], a / a[0], x, axis=0))
