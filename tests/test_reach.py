"""When the actuator cannot follow: the reachable force range and VgaActuator's warning.

The range at alpha is F_act (11) at the ends of the arm's range (Fig. 7); the
FMU shows it as the outputs F_min, F_max and saturated, and warns a host (FMI
log and a Python UserWarning) once per episode of "cannot follow".
"""

import math
import subprocess
import sys

import pytest

from vga_fmu.actuator import END_STOP, Actuator
from vga_fmu.kinematics import F_act, force_range, gamma_of_F
from vga_fmu.parameters import Geometry, default

G = Geometry()
GM = default("gamma_max")


@pytest.mark.unit
def test_force_range_is_the_envelope_of_eq_11():
    assert force_range(0.0, G, GM) == pytest.approx((1144.5, 5722.5), abs=1e-9)
    for alpha in (-math.pi / 4, -0.3, 0.0, 0.2, math.pi / 4):
        F_min, F_max = force_range(alpha, G, GM)
        grid = [F_act(alpha, -math.pi + 2 * math.pi * k / 720, G) for k in range(721)]
        assert min(grid) >= F_min - 1e-9 and max(grid) <= F_max + 1e-9  # the ends are the extremes
        assert not gamma_of_F(F_min - 1.0, alpha, G, GM)[1] and gamma_of_F(F_min + 1.0, alpha, G, GM)[1]
        assert not gamma_of_F(F_max + 1.0, alpha, G, GM)[1] and gamma_of_F(F_max - 1.0, alpha, G, GM)[1]
    # a smaller arm range narrows it: F_act at +-gamma_max
    assert force_range(0.1, G, 0.5) == (F_act(0.1, -0.5, G), F_act(0.1, 0.5, G))


@pytest.mark.unit
def test_actuator_reach_and_saturation():
    act = Actuator()
    for alpha in (0.0, 0.3, 0.3, -0.2):
        assert act.reach(alpha) == pytest.approx(force_range(alpha, G, GM), rel=1e-14)
    act.set_equilibrium(3433.5, 0.0)
    g_ref = act.evaluate(3433.5, 0.0)["gamma_ref"]
    assert act.saturation(3433.5, 0.0, g_ref) == 0
    assert act.saturation(200.0, 0.0, g_ref) == 1 and act.saturation(6000.0, 0.0, g_ref) == 1
    act.drive.gamma = -GM  # the arm at its end stop, asked to stay there: inside the range, still stuck
    assert act.saturation(1200.0, 0.0, -GM) == 2
    act.drive.gamma = -0.9 * GM * END_STOP
    assert act.saturation(1200.0, 0.0, -GM) == 0
    assert act.saturation(1200.0, 0.0, -GM, ongoing=True) == 2  # an episode lasts while gamma_ref is at the stop
    assert act.saturation(1200.0, 0.0, -0.9 * GM, ongoing=True) == 0


_HOST = """
import sys, numpy as np
from fmpy import simulate_fmu
mean, amp, f, T = map(float, sys.argv[2:6])
t = np.arange(0.0, T + 1e-9, 1e-3)
signals = np.array(list(zip(t, mean + amp * np.sin(2 * np.pi * f * t))), dtype=[("time", float), ("F_ref", float)])
res = simulate_fmu(sys.argv[1], input=signals, stop_time=T, output_interval=1e-3,
                   output=["F_act", "F_min", "F_max", "saturated"])
np.save("res.npy", res)
print(sorted(sys.modules).count("vga_fmu"))
"""


def _host(fmu, tmp_path, mean, amp, f, T):
    p = subprocess.run([sys.executable, "-c", _HOST, str(fmu), str(mean), str(amp), str(f), str(T)],
                       capture_output=True, text=True, timeout=300, cwd=str(tmp_path))
    assert p.returncode == 0, p.stderr
    assert p.stdout.split()[-1] == "0"  # the host imported only fmpy
    import numpy as np
    return p.stderr, np.load(tmp_path / "res.npy")


@pytest.mark.fmu
def test_first_mistake_warns_with_the_range(fmu_paths, tmp_path):
    """F_ref = 200 sin(2 pi 10 t) in simulate_fmu (no debug logging): one warning naming the range."""
    err, res = _host(fmu_paths["VgaActuator"], tmp_path, 0.0, 200.0, 10.0, 1.0)
    assert err.count("ReachWarning") == 1, err
    assert "F_min = 1144.5 N to F_max = 5722.5 N" in err and "F_ref = 0.0 N" in err, err
    assert (res["saturated"] == 1.0).all()
    assert res["F_min"] == pytest.approx(1144.5) and res["F_max"] == pytest.approx(5722.5)


@pytest.mark.fmu
def test_one_warning_per_episode_and_none_while_it_follows(fmu_paths, tmp_path):
    # 0.5 Hz, 433.5 to 6433.5 N over 2 s: above F_max once, below F_min once
    err, res = _host(fmu_paths["VgaActuator"], tmp_path, 3433.5, 3000.0, 0.5, 2.0)
    assert err.count("ReachWarning") == 2, err
    assert "F_max = 5722.5 N" in err and "no further warnings" not in err
    F_ref = 3433.5 + 3000.0 * __import__("numpy").sin(math.pi * res["time"])
    far = (abs(F_ref - 5722.5) > 50) & (abs(F_ref - 1144.5) > 50)
    out = (F_ref < 1144.5) | (F_ref > 5722.5)
    sat = res["saturated"] == 1.0
    assert sat[out & far].all()  # out of reach: saturated
    # an episode may outlast F_ref's return into the range while the arm stays at its stop (the
    # controller's integral lets it go); there F_act truly does not follow
    late = sat & (F_ref > 1144.5 + 400.0) & (F_ref < 5722.5 - 400.0)
    assert late.any() and (abs(res["F_act"] - F_ref)[late] > 300.0).all()
    assert (~sat[~out & far]).mean() > 0.7
    # 10 Hz over 1 s: 20 episodes, five warnings, the fifth says it is the last
    err, res = _host(fmu_paths["VgaActuator"], tmp_path, 3433.5, 3000.0, 10.0, 1.0)
    assert err.count("ReachWarning") == 5 and err.count("no further warnings") == 1, err
    # within the range: silent
    err, res = _host(fmu_paths["VgaActuator"], tmp_path, 3433.5, 500.0, 10.0, 0.5)
    assert "ReachWarning" not in err and (res["saturated"] == 0.0).all(), err
