"""The paper's sine test reproduced by a second co-simulation master (fmpy's FMU2Slave, in
Python), compared with the Rust harness's run of the same scenario. `cargo xtask test` runs
the harness first and points VPVC_HARNESS_DIR at its output (scenario TOML, CSV, metrics)."""

import json
import math
import os
import pathlib
import tomllib

import numpy as np
import pytest

from conftest import Loaded

SCENARIOS = ["sine-1-vpvc", "sine-1-fpvc"]


def harness_dir():
    d = os.environ.get("VPVC_HARNESS_DIR")
    if not d or not pathlib.Path(d).is_dir():
        pytest.fail("VPVC_HARNESS_DIR is not set to the harness's output: run `cargo xtask test`")
    return pathlib.Path(d)


def demand(spec, t):
    """Table-2 sine starting at rest at the bottom of its range."""
    assert spec["type"] == "sine"
    lo, hi = math.radians(spec["min_deg"]), math.radians(spec["max_deg"])
    return lo + 0.5 * (hi - lo) * (1.0 - math.cos(2.0 * math.pi * spec["freq_hz"] * t))


def run_with_fmpy(controller_fmu, plant_fmu, sc):
    ctrl, plant = Loaded(controller_fmu), Loaded(plant_fmu)
    c, p = ctrl.slave("controller"), plant.slave("plant")
    joints = ["shoulder", "elbow"]
    for s in (c, p):
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
    mode = {"fpvc": 1, "vpvc": 2}[sc["mode"]]
    c.setInteger([ctrl.vr["mode"]], [mode])
    if sc.get("controller"):
        c.setReal([ctrl.vr[k] for k in sc["controller"]], list(sc["controller"].values()))
    plant_params = dict(sc.get("plant", {}))
    for j in joints:
        plant_params[f"{j}.angle_start"] = demand(sc["demands"][j], 0.0)
    p.setReal([plant.vr[k] for k in plant_params], list(plant_params.values()))
    # Names match: the controller's commands are the plant's inputs, the plant's angles the
    # controller's measured-angle inputs.
    cmds = [v.name for v in ctrl.md.modelVariables if v.causality == "output" and v.name in plant.vr and plant.var[v.name].causality == "input"]
    meas = [f"{j}.angle" for j in joints]
    assert len(cmds) == 3
    c_out, p_in = [ctrl.vr[n] for n in cmds], [plant.vr[n] for n in cmds]
    p_out, c_meas = [plant.vr[n] for n in meas], [ctrl.vr[n] for n in meas]
    c_dem = [ctrl.vr[f"{j}.angle_demand"] for j in joints]
    rec_names = ["shoulder.angle", "elbow.angle", "supply_pressure", "hydraulic_power"]
    rec_vr = [plant.vr[n] for n in rec_names]

    # Controller first, as the harness does: it starts from the plant's start angles; its
    # commands at t = 0 (and in VPVC its predicted supply pressure) initialise the plant.
    c.setReal(c_meas, [plant_params[f"{j}.angle_start"] for j in joints])
    c.setReal(c_dem, [demand(sc["demands"][j], 0.0) for j in joints])
    c.exitInitializationMode()
    p.setReal(p_in, c.getReal(c_out))
    if sc["mode"] == "vpvc" and "supply.pressure_start" not in sc.get("plant", {}):
        p.setReal([plant.vr["supply.pressure_start"]], c.getReal([ctrl.vr["supply_pressure_prediction"]]))
    p.exitInitializationMode()

    h, n = sc["step"], int(round(sc["duration"] / sc["step"]))
    rows = []
    for k in range(n + 1):
        t = k * h
        c.setReal(c_meas, p.getReal(p_out))
        dem = [demand(sc["demands"][j], t) for j in joints]
        c.setReal(c_dem, dem)
        p.setReal(p_in, c.getReal(c_out))
        rows.append([t] + dem + p.getReal(rec_vr))
        if k == n:
            break
        c.doStep(t, h)
        p.doStep(t, h)
    for s in (c, p):
        s.terminate()
        s.freeInstance()
    return np.array(rows)


@pytest.mark.parametrize("name", SCENARIOS)
def test_fmpy_master_reproduces_the_harness(controller_fmu, plant_fmu, name):
    d = harness_dir()
    sc = tomllib.loads((d / f"{name}.toml").read_text())
    ours = run_with_fmpy(controller_fmu, plant_fmu, sc)
    t, dem_s, dem_e, q_s, q_e, ps, power = ours.T

    # Metrics computed here from the definitions, not taken from the harness.
    after = t >= sc["startup"] - 1e-12
    err_s = np.degrees(np.max(np.abs(dem_s[after] - q_s[after])))
    err_e = np.degrees(np.max(np.abs(dem_e[after] - q_e[after])))
    mean_power = np.mean(power[after][1:])
    theirs = json.loads((d / f"{name}.json").read_text())
    assert err_s == pytest.approx(theirs["max_error_deg"]["shoulder"], rel=1e-3)
    assert err_e == pytest.approx(theirs["max_error_deg"]["elbow"], rel=1e-3)
    assert mean_power == pytest.approx(theirs["mean_hydraulic_power_w"], rel=1e-3)

    # The trajectories themselves, step by step, against the harness's CSV.
    path = d / f"{name}.csv"
    header = [c.split(" [")[0] for c in path.read_text().split("\n", 1)[0].split(",")]
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    col = lambda n: data[:, header.index(n)]
    assert len(data) == len(q_s), "the harness must record every step (--csv-every 1)"
    assert np.max(np.abs(col("time") - t)) < 1e-9
    # Not bit for bit: the demand's cos() is evaluated by two languages, and the last-bit
    # differences grow a little through the closed loop (seen: 2e-9 rad, 30 Pa on the relief valve).
    assert np.max(np.abs(col("plant.shoulder.angle") - q_s)) < 1e-6
    assert np.max(np.abs(col("plant.elbow.angle") - q_e)) < 1e-6
    assert np.max(np.abs(col("plant.supply_pressure") - ps)) < 100.0  # Pa: 1 mbar of 38 bar (the relief is stiff)
