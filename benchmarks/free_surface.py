"""
Free-surface solve: pdeband against a scipy reference
=====================================================

Times one solve of the base-case Bagnoldian free surface (Table 3.1, omega in
rev/s in K) with pdeband's compiled shooting method, against the same shooting
method written with scipy as a user would (``solve_ivp`` with a terminal event
at the wall, ``brentq`` on the shoulder angle), and prints the ratio. Both are
measured in this run; the first pdeband call (numba loading or compiling) is
reported separately.

Run: ``python3 benchmarks/free_surface.py``
"""

from __future__ import annotations

import math
import time

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from pdeband import BagnoldSurface, Drum, Material, Operation

FRICTION, FILL, REPEATS = 0.56, 0.4137, 20


def scipy_reference(friction: float, K: float, fill: float) -> float:
    """Shoulder angle by solve_ivp + brentq (the textbook implementation)."""

    def rhs(x, state):
        y = state[0]
        q = ((1 - x * x - y * y) / K) ** 2
        s = (friction + q * math.sqrt(max(1 + friction**2 - q * q, 0))) / max(1 - q * q, 1e-12)
        return [s, 0.5 * (x * s - y)]

    def wall(x, state):
        return x * x + state[0] ** 2 - 1

    wall.terminal, wall.direction = True, 1

    def excess(angle):
        x0 = math.cos(angle)
        sol = solve_ivp(
            rhs, [x0, -1.0], [math.sin(angle), 0.0], events=wall, rtol=1e-10, atol=1e-12,
            first_step=1e-4,
        )
        toe = math.atan2(sol.y[0, -1], sol.t[-1])
        if toe > angle:
            toe -= 2 * math.pi
        return 0.5 * (angle - toe) + sol.y[1, -1] - fill * math.pi

    low = math.atan(friction) - math.pi / 2
    return brentq(excess, low + 0.3, low + 2.0, xtol=1e-13)


def main() -> None:
    model = BagnoldSurface(Drum(0.15, 0.285, 0.63), Operation.from_rpm(54, FILL), Material(),
                           "omega-rev-per-s")
    start = time.perf_counter()
    profile = model.solve(FRICTION)
    first = time.perf_counter() - start

    times = []
    for _ in range(REPEATS):
        start = time.perf_counter()
        profile = model.solve(FRICTION)
        times.append(time.perf_counter() - start)
    pdeband_time = float(np.median(times))

    start = time.perf_counter()
    angle = scipy_reference(FRICTION, model.K, FILL)
    reference_time = time.perf_counter() - start

    print(f"first pdeband solve (numba load/compile): {first * 1e3:8.1f} ms")
    print(f"pdeband solve, median of {REPEATS}:          {pdeband_time * 1e3:8.2f} ms")
    print(f"scipy solve_ivp + brentq reference:       {reference_time * 1e3:8.1f} ms")
    print(f"ratio reference / pdeband:                {reference_time / pdeband_time:8.1f}")
    difference = abs(angle - profile.shoulder_angle)
    print(f"shoulder angle difference:                {difference:.1e} rad")
    start = time.perf_counter()
    model.critical_K(FRICTION)
    elapsed = time.perf_counter() - start
    print(f"critical K (bisection on K):              {elapsed * 1e3:8.1f} ms")


if __name__ == "__main__":
    main()
