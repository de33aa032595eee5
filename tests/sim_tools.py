"""Hand-built p-tools (21-number vectors, REFERENCE layout) for the simulation tests."""
import numpy as np

HALF_PI = np.pi / 2


def ptool(grasp=(0.015, 0.015, 0.12), action=(0.02, 0.02, 0.05), vec=(0, 0, 0.14),
          euler=(0, HALF_PI, 0), mass=0.6, gshape=(1, 1), ashape=(1, 1)):
    """Grasp along z; action centred at ``vec``; euler (ZYZ) (0, pi/2, 0) turns the action's
    axis onto the grasp frame's x."""
    return np.r_[grasp, gshape, 0, 0, action, ashape, 0, 0, vec, euler, mass].astype(float)


# hammering: a heavy head across the end of a handle vs a light thin stick
HAMMER = ptool()
STICK = ptool(action=(0.005, 0.005, 0.01), vec=(0, 0, 0.13), mass=0.05)
# lifting: a flat wide spatula vs a bottle
SPATULA = ptool(grasp=(0.01, 0.01, 0.1), action=(0.05, 0.045, 0.002), vec=(0, 0, 0.16),
                mass=0.2, ashape=(0.1, 0.1))
BOTTLE = ptool(grasp=(0.015, 0.015, 0.05), action=(0.035, 0.035, 0.08), vec=(0, 0, 0.13),
               euler=(0, 0, 0), mass=0.4)
# rolling: a thick cylinder with its handle on its axis (a rolling pin) vs a fork-like thin plate
PIN = ptool(grasp=(0.012, 0.012, 0.06), action=(0.03, 0.03, 0.08), vec=(0, 0, 0.15),
            euler=(0, 0, 0), mass=0.5)
FORK = ptool(grasp=(0.01, 0.01, 0.08), action=(0.012, 0.002, 0.04), vec=(0, 0, 0.12),
             euler=(0, 0, 0), mass=0.1, ashape=(0.2, 0.2))
# cutting: a thin flat blade vs a mug
BLADE = ptool(grasp=(0.012, 0.012, 0.05), action=(0.012, 0.06, 0.001), vec=(0, 0, 0.08),
              mass=0.15, ashape=(0.1, 0.1))
MUG = ptool(grasp=(0.01, 0.005, 0.03), action=(0.04, 0.04, 0.05), vec=(0.05, 0, 0),
            euler=(0, 0, 0), mass=0.35)
# scooping: a bowl (superparaboloid action part, 9 cm across and 6 cm deep: a cavity that keeps
# grains when carried tipped) vs a flat blade, whose grains roll off
BOWL = ptool(grasp=(0.01, 0.01, 0.08), action=(0.045, 0.045, 0.06), vec=(0, 0, 0.12),
             mass=0.15, ashape=(0.5, 1))
FLAT = ptool(grasp=(0.01, 0.01, 0.08), action=(0.045, 0.045, 0.002), vec=(0, 0, 0.12),
             mass=0.15, ashape=(0.1, 0.1))
