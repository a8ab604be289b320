#!/usr/bin/env python3
"""The paper's EP on the `fopdt` preset, in plain Python as most users would write it.

The Python peer of `tuner-host --experiment 3 --plant fopdt` (benches/compare.sh times
both): the same work — population x generations evaluations of a textbook PID (D on
error, no filter, output and integrator limited to +-10) in closed loop with a first
order plus dead time plant (gain 1, tau 0.25 s, dead time 2 samples, exact zero-order
hold at 50 Hz) on the paper's train route (-0.3 for 3 s, then 0.3 for 3 s), scored by
the paper's AE per channel; the (1, lambda) EP with the scaled mutation, per-channel
selection, best-ever result, then the winner scored on the train and test routes.
Plain loops and floats, no numpy: the baseline the issue measures against.
"""
import argparse
import math
import random

DT = 0.02
LIMIT = 10.0
GAIN, TAU, DEAD = 1.0, 0.25, 2
A = math.exp(-DT / TAU)
B = GAIN * (1.0 - A)
STOP_AE = 0.01
UPPER = [1.0, 0.1, 0.01]


def route(start, end):
    return [start] * 150 + [end] * 150


def channel_ae(kp, ki, kd, setpoints):
    """AE of one channel: PID and plant from rest over the setpoints."""
    integral = 0.0
    prev_error = None
    y = 0.0
    delay = [0.0] * DEAD
    total = 0.0
    for r in setpoints:
        e = r - y
        total += abs(e)
        d = kd * (e - prev_error) / DT if prev_error is not None else 0.0
        u = kp * e + integral + d
        u = max(-LIMIT, min(LIMIT, u))
        integral = max(-LIMIT, min(LIMIT, integral + ki * DT * e))
        prev_error = e
        delay.append(u)
        y = A * y + B * delay.pop(0)
    return total / len(setpoints)


def fitness(genome, setpoints):
    lin = channel_ae(genome[0], genome[1], genome[2], setpoints)
    ang = channel_ae(genome[3], genome[4], genome[5], setpoints)
    return lin, ang


def mutate(value, rng):
    add = value * rng.gauss(0.0, 0.5)
    while value + add < 0.0:
        add *= 0.5
    return value + add


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--population", type=int, default=20)
    ap.add_argument("--generations", type=int, default=100)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    rng = random.Random(args.seed)
    train = route(-0.3, 0.3)
    population = [[u * rng.random() for u in UPPER + UPPER] for _ in range(args.population)]
    best = [None, None]  # per channel: (ae, triple)
    for _ in range(args.generations):
        scores = [fitness(g, train) for g in population]
        parent = []
        for ch in (0, 1):
            i = min(range(len(population)), key=lambda j: scores[j][ch])
            triple = population[i][3 * ch:3 * ch + 3]
            parent += triple
            if best[ch] is None or scores[i][ch] < best[ch][0]:
                best[ch] = (scores[i][ch], triple)
        if best[0][0] < STOP_AE and best[1][0] < STOP_AE:
            break
        population = [[mutate(v, rng) for v in parent] for _ in range(args.population)]
    winner = best[0][1] + best[1][1]
    lin, ang = fitness(winner, train)
    tlin, tang = fitness(winner, route(0.1, 0.7))
    print(f"gains={winner} ae_train=({lin:.6g}, {ang:.6g}) ae_test=({tlin:.6g}, {tang:.6g})")


if __name__ == "__main__":
    main()
