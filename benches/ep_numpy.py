#!/usr/bin/env python3
"""The paper's EP on the `fopdt` preset with numpy, the population as one array.

The same work as benches/ep_plain.py (see there), written as a numpy user would: every
channel of every individual advances one sample per array operation, so each generation
is 300 steps of a few element-wise operations on arrays of the population's size.
"""
import argparse
import math

import numpy as np

DT = 0.02
LIMIT = 10.0
GAIN, TAU, DEAD = 1.0, 0.25, 2
A = math.exp(-DT / TAU)
B = GAIN * (1.0 - A)
STOP_AE = 0.01
UPPER = np.array([1.0, 0.1, 0.01, 1.0, 0.1, 0.01])


def route(start, end):
    return np.concatenate([np.full(150, start), np.full(150, end)])


def ae(genomes, setpoints):
    """AE of both channels of every genome: arrays (n, 2)."""
    kp = genomes[:, [0, 3]]
    ki_dt = genomes[:, [1, 4]] * DT
    kd_dt = genomes[:, [2, 5]] / DT
    shape = kp.shape
    integral = np.zeros(shape)
    prev_error = np.zeros(shape)
    y = np.zeros(shape)
    delay = [np.zeros(shape) for _ in range(DEAD)]
    total = np.zeros(shape)
    for k, r in enumerate(setpoints):
        e = r - y
        total += np.abs(e)
        u = kp * e + integral
        if k > 0:
            u += kd_dt * (e - prev_error)
        np.clip(u, -LIMIT, LIMIT, out=u)
        integral = np.clip(integral + ki_dt * e, -LIMIT, LIMIT)
        prev_error = e
        delay.append(u)
        y = A * y + B * delay.pop(0)
    return total / len(setpoints)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--population", type=int, default=20)
    ap.add_argument("--generations", type=int, default=100)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    train = route(-0.3, 0.3)
    population = UPPER * rng.random((args.population, 6))
    best_ae = np.full(2, np.inf)
    best = np.zeros(6)
    for _ in range(args.generations):
        scores = ae(population, train)
        winners = scores.argmin(axis=0)
        parent = np.concatenate([population[winners[0], 0:3], population[winners[1], 3:6]])
        for ch in (0, 1):
            if scores[winners[ch], ch] < best_ae[ch]:
                best_ae[ch] = scores[winners[ch], ch]
                best[3 * ch:3 * ch + 3] = parent[3 * ch:3 * ch + 3]
        if (best_ae < STOP_AE).all():
            break
        add = parent * rng.normal(0.0, 0.5, (args.population, 6))
        # the paper's halving loop, on the whole array until no gain is negative
        while (parent + add < 0.0).any():
            add = np.where(parent + add < 0.0, add * 0.5, add)
        population = parent + add
    train_ae = ae(best[None, :], train)[0]
    test_ae = ae(best[None, :], route(0.1, 0.7))[0]
    print(f"gains={best.tolist()} ae_train={train_ae.tolist()} ae_test={test_ae.tolist()}")


if __name__ == "__main__":
    main()
