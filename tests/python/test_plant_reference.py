"""The plant FMU checked from outside against independent calculations of its physics:
geometry and gravity from arm-parameters.md, the orifice equation, the supply's mass
balance, the relief valve, and the definitions of the power outputs."""

import math

import numpy as np
import pytest

from conftest import initialise

G = 9.81
DEG = math.pi / 180


# --- independent arm model (arm-parameters.md 1.2, 1.3, 1.5) ---------------------------------
def shoulder_length(q):
    a, b, eps = 0.3219, 0.045, 0.1089
    return math.sqrt(a * a + b * b - 2 * a * b * math.cos(math.pi / 2 + q + eps))


def elbow_length(q):
    a, b, e1, e2 = 0.3218, 0.045, 0.1403, 0.1047
    return math.sqrt(a * a + b * b - 2 * a * b * math.cos(math.pi - q - e1 - e2))


def dxp_dq(length, q, h=1e-6):
    return (length(q + h) - length(q - h)) / (2 * h)


def holding_torques(q1, q2, hand):
    m1, c1, eps1, l1 = 2.638, 0.1530, 0.1724, 0.35
    m2, c2, l2 = 0.881, 0.1254, 0.341
    g2 = G * (m2 * c2 + hand * l2) * math.sin(q1 + q2)
    g1 = G * (m1 * c1 * math.sin(q1 + eps1) + (m2 + hand) * l1 * math.sin(q1)) + g2
    return g1, g2


class Run:
    """A plant instance with parameters, stepped at 1 ms, recording chosen outputs."""

    def __init__(self, plant, params=None, name="p"):
        self.f = plant
        self.s = plant.slave(name)
        self.p = {v.name: float(v.start) for v in plant.md.modelVariables if v.causality == "parameter" and v.type == "Real"}
        self.p.update(params or {})
        self.s.setupExperiment(startTime=0.0)
        self.s.enterInitializationMode()
        names = list((params or {}).keys())
        if names:
            self.s.setReal([plant.vr[n] for n in names], [params[n] for n in names])
        self.s.exitInitializationMode()
        self.t = 0.0

    def set(self, **inputs):
        names = [k.replace("__", ".") for k in inputs]
        self.s.setReal([self.f.vr[n] for n in names], list(inputs.values()))

    def get(self, *names):
        return dict(zip(names, self.s.getReal([self.f.vr[n] for n in names])))

    def record(self, seconds, names, h=1e-3):
        rows = [list(self.get(*names).values())]
        for _ in range(int(round(seconds / h))):
            self.s.doStep(self.t, h)
            self.t += h
            rows.append(list(self.get(*names).values()))
        return {n: np.array([r[i] for r in rows]) for i, n in enumerate(names)}


@pytest.mark.parametrize("q1_deg,q2_deg,hand", [(-30, 90, 0.0), (-60, 130, 0.0), (0, 70, 1.0), (15, 50, 0.5)])
def test_start_holds_gravity_with_the_right_geometry(plant, q1_deg, q2_deg, hand):
    q1, q2 = q1_deg * DEG, q2_deg * DEG
    r = Run(plant, {"shoulder.angle_start": q1, "elbow.angle_start": q2, "hand.mass": hand})
    y = r.get("shoulder.force", "elbow.force", "shoulder.cylinder_position", "elbow.cylinder_position")
    assert y["shoulder.cylinder_position"] == pytest.approx(shoulder_length(q1) - 0.281, abs=1e-7)
    assert y["elbow.cylinder_position"] == pytest.approx(elbow_length(q2) - 0.281, abs=1e-7)
    g1, g2 = holding_torques(q1, q2, hand)
    assert y["shoulder.force"] * dxp_dq(shoulder_length, q1) == pytest.approx(g1, rel=1e-3, abs=1e-3)
    assert y["elbow.force"] * dxp_dq(elbow_length, q2) == pytest.approx(g2, rel=1e-3, abs=1e-3)
    # At rest: no start-up jerk. Leakage lets a closed valve creep (mm/s), which builds up
    # from zero acceleration; a force error of 1 % would move the elbow (13 kg reflected
    # mass) by about 1e-4 rad in 2 ms.
    rec = r.record(0.002, ["shoulder.angle", "elbow.angle"])
    assert np.max(np.abs(rec["shoulder.angle"] - q1)) < 1e-5
    assert np.max(np.abs(rec["elbow.angle"] - q2)) < 1e-5


def test_supply_mass_balance_and_compressibility(plant):
    """(Vps/B) dPS/dt = Q_pump - Q_pump_leak - Q_valves - Q_relief, step by step."""
    # Relief shut (its flow is the stiffest mode, which a step-wise trapezoid cannot follow).
    r = Run(plant, {"relief.cracking_pressure": 300e5, "supply.pressure_start": 10e5})
    r.set(motor__speed_command=1200 * math.pi / 30, shoulder__valve_command=0.2, elbow__valve_command=-0.1)
    names = ["supply_pressure", "pump.flow", "pump.leakage_flow", "shoulder.valve_flow", "elbow.valve_flow", "relief.flow"]
    rec = r.record(0.4, names)
    k = r.p["oil.bulk_modulus"] / r.p["supply.hose_volume"]
    net = rec["pump.flow"] - rec["pump.leakage_flow"] - rec["shoulder.valve_flow"] - rec["elbow.valve_flow"] - rec["relief.flow"]
    # After the motor's start-up (20 ms), whose fast flow changes a trapezoid cannot follow.
    dps = np.diff(rec["supply_pressure"])[20:]
    predicted = (k * 1e-3 * 0.5 * (net[1:] + net[:-1]))[20:]  # trapezoid over each step
    scale = np.max(np.abs(dps))
    assert scale > 1e3, "the pressure must move for this check to mean anything"
    assert np.max(np.abs(dps - predicted)) < 0.02 * scale
    assert rec["supply_pressure"][-1] > rec["supply_pressure"][0]


def test_closed_valves_pressure_rise_is_b_over_vps_times_pump_flow(plant):
    """With the valves closed the supply rises at B/Vps times the pump flow, less leakage."""
    r = Run(plant, {"relief.cracking_pressure": 200e5, "supply.pressure_start": 5e5})
    r.set(motor__speed_command=600 * math.pi / 30, shoulder__valve_command=0.0, elbow__valve_command=0.0)
    rec = r.record(0.05, ["supply_pressure", "pump.flow", "pump.leakage_flow", "shoulder.valve_flow", "elbow.valve_flow"])
    k = r.p["oil.bulk_modulus"] / r.p["supply.hose_volume"]
    trapezoid = lambda q: np.sum(0.5 * (q[1:] + q[:-1])) * 1e-3
    rise = rec["supply_pressure"][-1] - rec["supply_pressure"][0]
    pumped = trapezoid(rec["pump.flow"])
    leaked = trapezoid(rec["pump.leakage_flow"] + rec["shoulder.valve_flow"] + rec["elbow.valve_flow"])
    assert rise == pytest.approx(k * (pumped - leaked), rel=0.01)
    assert rise > 10e5


def test_relief_valve_holds_its_cracking_pressure(plant):
    r = Run(plant, {"relief.cracking_pressure": 38e5})
    r.set(motor__speed_command=1500 * math.pi / 30)
    rec = r.record(0.5, ["supply_pressure", "relief.flow", "pump.flow", "pump.leakage_flow", "shoulder.valve_flow", "elbow.valve_flow"])
    ps = rec["supply_pressure"][-100:]
    assert np.all(ps >= 38e5) and np.all(ps <= 39e5)
    balance = rec["pump.flow"] - rec["pump.leakage_flow"] - rec["shoulder.valve_flow"] - rec["elbow.valve_flow"]
    assert rec["relief.flow"][-1] == pytest.approx(balance[-1], rel=1e-3)


def test_valve_flow_and_cylinder_speed_follow_the_orifice_equation(plant):
    r = Run(plant, {"relief.cracking_pressure": 38e5})
    x = 0.3
    r.set(motor__speed_command=2000 * math.pi / 30, shoulder__valve_command=x, elbow__valve_command=0.0)
    names = ["supply_pressure", "shoulder.pressure_a", "shoulder.pressure_b", "shoulder.spool_position", "shoulder.valve_flow",
             "shoulder.cylinder_velocity", "shoulder.cylinder_position"]
    rec = r.record(0.15, names)
    kv, cl, pr = r.p["valve.flow_gain"], r.p["valve.leakage"], r.p["oil.return_pressure"]
    ap, ar = r.p["cylinder.piston_area"], r.p["cylinder.annulus_area"]
    ps, pa, pb, xs = rec["supply_pressure"], rec["shoulder.pressure_a"], rec["shoulder.pressure_b"], rec["shoulder.spool_position"]
    # Supply side of the valve: P->A metering land plus the laminar leakage of the P lands.
    flow = kv * xs * np.sqrt(np.maximum(ps - pa, 0)) + cl * (ps - pa) + cl * (ps - pb)
    late = slice(50, None)
    assert np.allclose(rec["shoulder.valve_flow"][late], flow[late], rtol=1e-3)
    # Meter-out side, B->T: Ar v = Kv x sqrt(pb - Pr) + leakage B->T - leakage P->B
    # + (VB/B) dpb/dt, at the end of the run (the hydraulic mode has settled).
    v0, b = r.p["cylinder.dead_volume"], r.p["oil.bulk_modulus"]
    vb = v0 + ar * (0.08 - rec["shoulder.cylinder_position"][-1])
    dpb_dt = (pb[-1] - pb[-2]) / 1e-3
    meter_out = kv * xs[-1] * math.sqrt(pb[-1] - pr) + cl * (pb[-1] - pr) - cl * (ps[-1] - pb[-1]) + vb / b * dpb_dt
    v = rec["shoulder.cylinder_velocity"][-1]
    assert v > 0.05
    assert ar * v == pytest.approx(meter_out, rel=0.01)


def test_power_outputs_match_their_definitions(plant):
    r = Run(plant, {"relief.cracking_pressure": 38e5})
    names = ["supply_pressure", "shoulder.cylinder_velocity", "elbow.cylinder_velocity", "hydraulic_power", "valve_power",
             "shoulder.valve_flow", "elbow.valve_flow", "shoulder.force", "shoulder.pressure_a", "shoulder.pressure_b",
             "pump.power", "pump.flow", "relief.power", "relief.flow", "hydraulic_energy"]
    rows = {n: [] for n in names}
    for k in range(400):
        r.set(motor__speed_command=1500 * math.pi / 30, shoulder__valve_command=0.5 * math.sin(2 * math.pi * 2 * r.t),
              elbow__valve_command=-0.4 * math.sin(2 * math.pi * 1.5 * r.t))
        r.s.doStep(r.t, 1e-3)
        r.t += 1e-3
        for n, v in r.get(*names).items():
            rows[n].append(v)
    a = {n: np.array(v) for n, v in rows.items()}
    ap, ar = r.p["cylinder.piston_area"], r.p["cylinder.annulus_area"]

    def q(v):
        return np.where(v >= 0, ap * v, -ar * v)

    ps = a["supply_pressure"]
    assert np.allclose(a["hydraulic_power"], ps * (q(a["shoulder.cylinder_velocity"]) + q(a["elbow.cylinder_velocity"])), rtol=1e-9, atol=1e-9)
    assert np.allclose(a["valve_power"], ps * (a["shoulder.valve_flow"] + a["elbow.valve_flow"]), rtol=1e-9, atol=1e-9)
    assert np.allclose(a["shoulder.force"], a["shoulder.pressure_a"] * ap - a["shoulder.pressure_b"] * ar, rtol=1e-9, atol=1e-6)
    assert np.allclose(a["pump.power"], ps * a["pump.flow"], rtol=1e-9)
    assert np.allclose(a["relief.power"], ps * a["relief.flow"], rtol=1e-9, atol=1e-9)
    # The energy output integrates the power (trapezoid, 1 ms) to within the sampling error.
    integral = np.sum(0.5 * (a["hydraulic_power"][1:] + a["hydraulic_power"][:-1])) * 1e-3
    assert a["hydraulic_energy"][-1] - a["hydraulic_energy"][0] == pytest.approx(integral, rel=0.02)
    assert np.max(np.abs(a["shoulder.cylinder_velocity"])) > 0.01
