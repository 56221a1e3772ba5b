"""Stepping from Python: poise.ClosedLoop against poise.run, interventions, the controller's
report, and poise.Simulator's pushes against momentum conservation."""

import numpy as np
import pytest

import poise

SCENARIO = """
duration: 1.0
hand_target:
  site: right_hand
  waypoints:
    - {t: 0.0, position: [0.50, -0.30, 0.80]}
"""

TIMING = {"mean_ms", "median_ms", "p99_ms", "max_ms"}


def without_timings(summary):
    out = dict(summary)
    out["solver"] = {k: v for k, v in summary["solver"].items() if k not in TIMING}
    del out["tick"]
    return out


@pytest.mark.parametrize("mode", ["physics", "ideal"])
def test_stepping_to_the_end_is_poise_run(mode):
    scenario = poise.Scenario.parse(SCENARIO, "stepping.yaml")
    loop = poise.ClosedLoop(scenario, simulation=mode)
    assert loop.report is None and loop.num_ticks == 200
    hand = []
    while not loop.done():
        loop.step()
        hand.append(loop.samples["hand"][-1])
    run = loop.finish()
    expected = poise.run(scenario, simulation=mode)
    assert without_timings(run.summary) == without_timings(expected.summary)
    np.testing.assert_array_equal(np.array(hand), expected.log["hand"])


def test_report_torques_and_interventions():
    loop = poise.ClosedLoop(poise.Scenario.parse(SCENARIO, "stepping.yaml"), simulation="ideal")
    model = poise.Model.load()
    loop.step()
    report = loop.report
    assert report["ok"] and report["status"] == "ok"
    assert loop.tau.shape == (model.num_actuated,)
    assert np.all(np.abs(loop.tau) <= model.tau_max + 1e-9)
    # Standing still at the first tick: the feet carry the weight (sum of f_z = m g within 2 %).
    weight = model.mass * 9.81
    fz = sum(w["force"][2] for w in report["wrenches"])
    assert fz == pytest.approx(weight, rel=0.02)
    assert report["phase"]["kind"] == "initial_double"
    assert report["previewed_cop"].shape[1] == 2 and report["previewed_cop"].shape[0] > 1

    loop.set_hand_target([0.4, -0.2, 0.9])
    np.testing.assert_allclose(loop.hand_target, [0.4, -0.2, 0.9])
    v_before = loop.v.copy()
    loop.push([0.0, 10.0, 0.0], site="torso")
    assert not np.allclose(loop.v, v_before)  # the push acts at once
    loop.step(20)
    assert loop.ticks_done == 21 and not loop.fell
    with pytest.raises(ValueError, match="torso"):
        loop.push([1.0, 0.0, 0.0], site="elbow")


def test_a_free_push_changes_the_momentum_by_the_impulse():
    model = poise.Model.load()
    assert (model.nq, model.nv) == (7 + model.num_actuated, 6 + model.num_actuated)
    sim = poise.Simulator(model, simulation="ideal")
    np.testing.assert_allclose(sim.q, model.keyframe("half_sitting"))
    impulse = np.array([3.0, -2.0, 1.0])
    before = sim.total_linear_momentum
    sim.apply_impulse("right_hand", impulse, held=(False, False))
    np.testing.assert_allclose(sim.total_linear_momentum - before, impulse, atol=1e-9)
    # Held soles take part of it: the momentum changes by less than the impulse horizontally.
    held = poise.Simulator(model, simulation="ideal")
    held.apply_impulse("right_hand", impulse, held=(True, True))
    assert np.linalg.norm(held.total_linear_momentum[:2]) < np.linalg.norm(impulse[:2])


def test_the_simulator_steps_torques_and_accelerations():
    model = poise.Model.load()
    sim = poise.Simulator(model, simulation="ideal")
    qdd = np.zeros(model.nv)
    for _ in range(10):
        sim.step(qdd=qdd)
    assert sim.time == pytest.approx(0.05)
    np.testing.assert_allclose(sim.q, model.keyframe("half_sitting"), atol=1e-12)
    physics = poise.Simulator(model)
    physics.step(tau=np.zeros(model.num_actuated))
    assert physics.time == pytest.approx(0.005) and physics.v[2] < 0.0  # limp: it sags
    with pytest.raises(ValueError, match="physics"):
        poise.Simulator(model, simulation="exact")
