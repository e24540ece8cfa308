"""Dot products, affine maps and range checks on plain float sequences, for the per-step code.

The full car's step (:class:`vga_fmu.vehicle.full_car.FullCar`) is an affine
map x' = P x + G w of the state and the inputs, and its outputs are dot
products with the state. These functions compute them in one fixed order: each
dot product summed from the first term to the last, starting from 0.0, and
P x + G w row by row as (P_r . x) + (G_r . w). That is how ``sum(map(mul, a,
b))`` adds on CPython 3.10 and 3.11, and how the compiled module (Cython,
``linear.pxd``; docs/model.md, "Compiled per-step code") adds in C, so that
both paths give the same numbers bit for bit.

:func:`within` is the FMUs' check of a set of inputs against their ranges
(:class:`vga_fmu.fmi.slave.VgaSlave`), a loop of C comparisons when compiled.

Standard library only (bundled in FMUs).
"""

from __future__ import annotations


def dot(a, b) -> float:
    """a . b, the terms a[i] b[i] summed in order from 0.0 (``a`` and ``b`` of the same length)."""
    s = 0.0
    for i in range(len(a)):
        ai = a[i]  # compiled: C doubles (linear.pxd), so that the product is a C product
        bi = b[i]
        s += ai * bi
    return s


def affine(P, x, G, w) -> list:
    """[P_r . x + G_r . w for each row r]: the rows of P and G in pairs (as many rows in both)."""
    return [dot(P[r], x) + dot(G[r], w) for r in range(len(P))]


def within(lo, x, hi) -> bool:
    """Whether lo[i] <= x[i] <= hi[i] for every i (False for a NaN; as many values in all three)."""
    for i in range(len(x)):
        a = lo[i]  # compiled: C doubles (linear.pxd), C comparisons
        xi = x[i]
        b = hi[i]
        if not a <= xi <= b:
            return False
    return True
