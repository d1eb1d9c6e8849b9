#!/usr/bin/python3
"""Why the smoother's priors are written in the eigenvectors of B's correlation (docs/assimilation.md,
"Smoother"): a prior on white coefficients with a penalty on neighbours' differences over
sqrt(2 (1 - rho)) (a Gaussian Markov random field with g's neighbour correlation rho), against the
Gaussian correlation g it stands for, on a 20 x 20 grid of centres with the coefficient length the
January analysis fits (1.6 spacings; g = exp(-r^2 / 2 L^2) as coefficientCorrelation builds it).
Prints, relative to g, the variance of a coefficient at the centre, its correlation with the next
centre and the variance of the uniform mode, for that length and for the length in the
exp(-r^2 / L^2) convention. Needs numpy (Debian's python3-numpy).

    /usr/bin/python3 experiments/reanalysis/smoother_prior.py
"""
import numpy as np


def main():
    nx = 20
    n = nx * nx
    x, y = np.meshgrid(np.arange(nx), np.arange(nx))
    x, y = x.ravel(), y.ravel()
    r2 = (x[:, None] - x[None, :]) ** 2 + (y[:, None] - y[None, :]) ** 2
    rows = []
    for j in range(nx):
        for i in range(nx):
            k = j * nx + i
            for step in ((1, 0), (0, 1)):
                if i + step[0] < nx and j + step[1] < nx:
                    row = np.zeros(n)
                    row[k], row[k + step[0] + nx * step[1]] = 1.0, -1.0
                    rows.append(row)
    d = np.array(rows)
    centre = (nx // 2) * nx + nx // 2
    uniform = np.ones(n) / np.sqrt(n)
    print("| convention | g's neighbour correlation | GMRF coefficient variance / g's | GMRF "
          "neighbour correlation | GMRF uniform-mode variance | g's uniform-mode variance |")
    print("|---|---:|---:|---:|---:|---:|")
    for name, divisor in (("exp(-r^2 / 2 L^2)", 2.0), ("exp(-r^2 / L^2)", 1.0)):
        g = np.exp(-r2 / (divisor * 1.6 ** 2))
        rho = g[centre, centre + 1]
        c = np.linalg.inv(np.eye(n) + d.T @ d / (2.0 * (1.0 - rho)))
        print(f"| {name} | {rho:.2f} | {c[centre, centre]:.2f} | "
              f"{c[centre, centre + 1] / c[centre, centre]:.2f} | {uniform @ c @ uniform:.2f} | "
              f"{uniform @ g @ uniform:.2f} |")


if __name__ == "__main__":
    main()
