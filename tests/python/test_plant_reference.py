"""The plant FMU checked from outside against independent calculations of its physics:
geometry and gravity from arm-parameters.md, the orifice equation, the supply's mass
balance, the relief valve, the definitions of the power outputs, and the external loads in
the documented world frame (static equilibrium under a hand force, joint torques equal to
J^T F, the arm's energy balance with the external work), and the consistency refusals."""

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


M1, I1, C1, EPS1, L1 = 2.638, 0.02811, 0.1530, 0.1724, 0.35
M2, I2, C2, L2 = 0.881, 0.01233, 0.1254, 0.341


def holding_torques(q1, q2, hand):
    g2 = G * (M2 * C2 + hand * L2) * math.sin(q1 + q2)
    g1 = G * (M1 * C1 * math.sin(q1 + EPS1) + (M2 + hand) * L1 * math.sin(q1)) + g2
    return g1, g2


# --- the world frame of the load ports: origin on the shoulder axis, x horizontal, y up; ---
# a point at distance r along a link whose absolute angle is theta (0 = hanging down) is at
# (r sin theta, -r cos theta).
def along(r, theta):
    return np.array([r * math.sin(theta), -r * math.cos(theta)])


def hand_point(q1, q2):
    return along(L1, q1) + along(L2, q1 + q2)


def jacobian(q1, q2, h=1e-7):
    """d(hand)/dq by central differences of the frame's positions."""
    cols = []
    for dq in ([h, 0.0], [0.0, h]):
        cols.append((hand_point(q1 + dq[0], q2 + dq[1]) - hand_point(q1 - dq[0], q2 - dq[1])) / (2 * h))
    return np.array(cols).T


def arm_energy(q1, q2, w1, w2, hand=0.0):
    """Kinetic + potential energy from each body's CoG velocity (point velocities in the frame)."""
    def vel(r, theta, w):
        return r * w * np.array([math.cos(theta), math.sin(theta)])
    elbow_v = vel(L1, q1, w1)
    v1 = vel(C1, q1 + EPS1, w1)
    v2 = elbow_v + vel(C2, q1 + q2, w1 + w2)
    v3 = elbow_v + vel(L2, q1 + q2, w1 + w2)
    kinetic = 0.5 * (M1 * v1 @ v1 + I1 * w1 ** 2 + M2 * v2 @ v2 + I2 * (w1 + w2) ** 2 + hand * v3 @ v3)
    y1 = along(C1, q1 + EPS1)[1]
    y2 = (along(L1, q1) + along(C2, q1 + q2))[1]
    y3 = hand_point(q1, q2)[1]
    return kinetic + G * (M1 * y1 + M2 * y2 + hand * y3)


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
    ap, ar = r.p["shoulder.cylinder.piston_area"], r.p["shoulder.cylinder.annulus_area"]
    ps, pa, pb, xs = rec["supply_pressure"], rec["shoulder.pressure_a"], rec["shoulder.pressure_b"], rec["shoulder.spool_position"]
    # Supply side of the valve: P->A metering land plus the laminar leakage of the P lands.
    flow = kv * xs * np.sqrt(np.maximum(ps - pa, 0)) + cl * (ps - pa) + cl * (ps - pb)
    late = slice(50, None)
    assert np.allclose(rec["shoulder.valve_flow"][late], flow[late], rtol=1e-3)
    # Meter-out side, B->T: Ar v = Kv x sqrt(pb - Pr) + leakage B->T - leakage P->B
    # + (VB/B) dpb/dt, at the end of the run (the hydraulic mode has settled).
    v0, b = r.p["shoulder.cylinder.dead_volume"], r.p["oil.bulk_modulus"]
    vb = v0 + ar * (r.p["shoulder.cylinder.stroke"] - rec["shoulder.cylinder_position"][-1])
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
    area = {j: (r.p[f"{j}.cylinder.piston_area"], r.p[f"{j}.cylinder.annulus_area"]) for j in ("shoulder", "elbow")}
    ap, ar = area["shoulder"]

    def q(j):
        v = a[f"{j}.cylinder_velocity"]
        return np.where(v >= 0, area[j][0] * v, -area[j][1] * v)

    ps = a["supply_pressure"]
    assert np.allclose(a["hydraulic_power"], ps * (q("shoulder") + q("elbow")), rtol=1e-9, atol=1e-9)
    assert np.allclose(a["valve_power"], ps * (a["shoulder.valve_flow"] + a["elbow.valve_flow"]), rtol=1e-9, atol=1e-9)
    assert np.allclose(a["shoulder.force"], a["shoulder.pressure_a"] * ap - a["shoulder.pressure_b"] * ar, rtol=1e-9, atol=1e-6)
    assert np.allclose(a["pump.power"], ps * a["pump.flow"], rtol=1e-9)
    assert np.allclose(a["relief.power"], ps * a["relief.flow"], rtol=1e-9, atol=1e-9)
    # The energy output integrates the power (trapezoid, 1 ms) to within the sampling error.
    integral = np.sum(0.5 * (a["hydraulic_power"][1:] + a["hydraulic_power"][:-1])) * 1e-3
    assert a["hydraulic_energy"][-1] - a["hydraulic_energy"][0] == pytest.approx(integral, rel=0.02)
    assert np.max(np.abs(a["shoulder.cylinder_velocity"])) > 0.01


# --- external loads ----------------------------------------------------------------------------
LOCKED = {"valve.leakage": 0.0, "pump.leakage": 0.0}  # closed valves then lock the oil


@pytest.mark.parametrize("fx,fy", [(40.0, -60.0), (-30.0, 0.0), (0.0, 50.0)])
def test_static_equilibrium_under_a_hand_force(plant, fx, fy):
    """Under a constant hand force the locked arm gives way a little, rings and comes to rest
    where the cylinders hold gravity less J^T F: F_i dxp_i/dq_i = G_i(q) - (J^T F)_i."""
    r = Run(plant, LOCKED)
    f0 = r.get("shoulder.force", "elbow.force")
    r.set(hand__force_x=fx, hand__force_y=fy)
    names = ["shoulder.angle", "elbow.angle", "shoulder.angular_velocity", "elbow.angular_velocity",
             "shoulder.force", "elbow.force", "hand.position_x", "hand.position_y", "hand.velocity_x", "hand.velocity_y"]
    rec = r.record(3.0, names)
    end = {n: rec[n][-1] for n in names}
    q1, q2 = end["shoulder.angle"], end["elbow.angle"]
    assert abs(end["shoulder.angular_velocity"]) < 1e-6 and abs(end["elbow.angular_velocity"]) < 1e-6
    jtf = jacobian(q1, q2).T @ np.array([fx, fy])
    g = holding_torques(q1, q2, 0.0)
    levers = (dxp_dq(shoulder_length, q1), dxp_dq(elbow_length, q2))
    for i, joint in enumerate(("shoulder", "elbow")):
        force = end[f"{joint}.force"]
        image = -jtf[i] / levers[i]
        print(f"F = ({fx}, {fy}) N, {joint}: force {f0[joint + '.force']:.3f} -> {force:.3f} N, "
              f"-(J^T F)/dxp = {image:.3f} N, expected {(g[i] - jtf[i]) / levers[i]:.3f} N")
        assert force * levers[i] == pytest.approx(g[i] - jtf[i], rel=1e-4, abs=1e-4)
        if abs(image) > 50:
            # The change is the lever-arm image of J^T F, up to the little the give moves gravity.
            assert force - f0[joint + ".force"] == pytest.approx(image, rel=0.02)
    # The hand outputs are the frame's.
    assert [end["hand.position_x"], end["hand.position_y"]] == pytest.approx(list(hand_point(q1, q2)), abs=1e-9)
    w = np.array([rec["shoulder.angular_velocity"][5], rec["elbow.angular_velocity"][5]])
    v = jacobian(rec["shoulder.angle"][5], rec["elbow.angle"][5]) @ w
    assert [rec["hand.velocity_x"][5], rec["hand.velocity_y"][5]] == pytest.approx(list(v), rel=1e-6, abs=1e-9)
    assert np.max(np.abs(rec["hand.velocity_x"])) > 1e-3, "the arm gives way first"


def test_joint_torques_equal_to_jt_f_act_as_the_hand_force(plant):
    """The hand force against the joint torques this test computes from the documented frame,
    J^T F at the angles of each communication point: the same motion (to the hold error of
    0.1 ms steps). A sign or axis error in the frame would move the arms apart by degrees."""
    h, n = 1e-4, 6000
    runs = []
    for as_torques in (False, True):
        r = Run(plant, {}, name="torques" if as_torques else "force")
        angles = []
        for k in range(n):
            t = k * h
            f = np.array([60.0 * math.sin(2 * math.pi * t), -40.0 + 30.0 * math.cos(5.0 * t)])
            r.set(shoulder__valve_command=0.1 * math.sin(2.0 * t), elbow__valve_command=-0.1 * math.sin(3.0 * t),
                  motor__speed_command=250.0)
            if as_torques:
                q = r.get("shoulder.angle", "elbow.angle")
                tau = jacobian(q["shoulder.angle"], q["elbow.angle"]).T @ f
                r.set(shoulder__external_torque=tau[0], elbow__external_torque=tau[1])
            else:
                r.set(hand__force_x=f[0], hand__force_y=f[1])
            r.s.doStep(r.t, h)
            r.t += h
            if k % 100 == 99:
                angles.append(list(r.get("shoulder.angle", "elbow.angle").values()))
        runs.append(np.array(angles))
    swing = np.max(np.abs(runs[0] - runs[0][0]))
    apart = np.max(np.abs(runs[0] - runs[1]))
    print(f"hand force against J^T F as torques: {apart:.3e} rad apart, swing {swing:.3f} rad")
    assert swing > 0.1
    assert apart < 2e-5


def test_arm_energy_balance_closes_with_the_external_work(plant):
    """actuator work + external work = friction + end stops + change of the arm's energy, with
    a time-varying hand force and joint torques; the arm's energy and the external work also
    recomputed here from the angles, rates and hand velocity."""
    r = Run(plant, {"cylinder.coulomb_friction": 20.0})
    energies = ["energy.actuator_work", "energy.external_work", "energy.friction", "energy.end_stops", "energy.arm",
                "energy.arm_balance_residual"]
    motion = ["shoulder.angle", "elbow.angle", "shoulder.angular_velocity", "elbow.angular_velocity",
              "hand.velocity_x", "hand.velocity_y"]
    q0 = r.get("shoulder.angle", "elbow.angle")
    e_start = arm_energy(q0["shoulder.angle"], q0["elbow.angle"], 0.0, 0.0)
    power, worst, h = [], 0.0, 1e-3
    for k in range(3000):
        t = k * h
        f = [50.0 * math.sin(2 * math.pi * 1.3 * t), -30.0 + 40.0 * math.cos(7.0 * t)]
        tau = [4.0 * math.cos(3.0 * t), -2.0 * math.sin(5.0 * t)]
        r.set(motor__speed_command=300.0, shoulder__valve_command=0.5 * math.sin(2 * math.pi * 0.7 * t),
              elbow__valve_command=0.6 * math.cos(2 * math.pi * t), hand__force_x=f[0], hand__force_y=f[1],
              shoulder__external_torque=tau[0], elbow__external_torque=tau[1])
        before = r.get(*motion)
        r.s.doStep(r.t, h)
        r.t += h
        after = r.get(*motion)
        # the loads are held over the step: trapezoid of their power over its ends
        p = [f[0] * y["hand.velocity_x"] + f[1] * y["hand.velocity_y"]
             + tau[0] * y["shoulder.angular_velocity"] + tau[1] * y["elbow.angular_velocity"] for y in (before, after)]
        power.append(0.5 * (p[0] + p[1]) * h)
        worst = max(worst, abs(r.get("energy.arm_balance_residual")["energy.arm_balance_residual"]))
    e = r.get(*energies)
    y = r.get(*motion)
    involved = max(abs(v) for k, v in e.items() if k != "energy.arm_balance_residual")
    print(f"energies {e}; largest |residual| {worst:.3e} J")
    assert e["energy.external_work"] > 1.0 and e["energy.friction"] > 1.0 and e["energy.end_stops"] > 0.0
    # the default solver (ROS34PW2) resolves an end stop's impact only down to its bounded
    # substep: about 7.5e-6 of the work involved (crates/plant/tests/loads.rs; DP5 closes it to 1e-8)
    assert worst <= 1e-5 * involved
    balance = e["energy.actuator_work"] + e["energy.external_work"] - e["energy.friction"] - e["energy.end_stops"] - e["energy.arm"]
    assert balance == pytest.approx(e["energy.arm_balance_residual"], abs=1e-9 * involved)
    arm = arm_energy(y["shoulder.angle"], y["elbow.angle"], y["shoulder.angular_velocity"], y["elbow.angular_velocity"]) - e_start
    assert e["energy.arm"] == pytest.approx(arm, rel=1e-9, abs=1e-9)
    assert e["energy.external_work"] == pytest.approx(sum(power), rel=0.02)


@pytest.mark.parametrize("params,named", [
    ({"elbow.cylinder.annulus_area": 3e-4}, ["elbow.cylinder.annulus_area = 3e-4", "elbow.cylinder.piston_area = 2.01e-4"]),
    ({"shoulder.mount.b": 0.01}, ["shoulder.mount.a", "shoulder.mount.b", "shoulder.cylinder.stroke", "vanish"]),
    ({"elbow.cylinder.stroke": 0.2}, ["elbow.cylinder.retracted_length = 0.281 m", "elbow.cylinder.stroke = 0.2 m", "a + b"]),
    ({"elbow.angle_start": 0.1}, ["elbow.angle_start = 0.1 rad", "17.29 .. 142.76 deg", "elbow.cylinder.stroke = 0.08 m"]),
    ({"shoulder.angle_start": -2.68}, ["shoulder.angle_start = -2.68 rad", "-73.32 .. 52.16 deg"]),
    ({"upper_arm.inertia": 0.0, "upper_arm.cog_distance": 0.0, "forearm.inertia": 0.0, "forearm.cog_distance": 0.341},
     ["singular", "upper_arm.inertia = 0", "forearm.cog_distance = 0.341"]),
])
def test_an_inconsistent_arm_is_refused_at_initialisation(plant, params, named):
    from fmpy.fmi1 import FMICallException
    s = plant.slave("bad")
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.setReal([plant.vr[n] for n in params], list(params.values()))
    with pytest.raises(FMICallException):
        s.exitInitializationMode()
    msg = " ".join(plant.errors("bad"))
    print(msg)
    for n in named:
        assert n in msg
