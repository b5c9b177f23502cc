"""Slow, obviously-correct NumPy versions of the contact law and one integrator step.

They follow the contact model of the kernels' docstring literally (vectors, no shortcuts) so
the numba kernels can be compared against them.
"""
from __future__ import annotations

import numpy as np


def cross_z(vector: np.ndarray) -> np.ndarray:
    """z x v for a 2D vector."""
    return np.array([-vector[1], vector[0]])


def contact_forces(pos, vel, spin, *, radius, drum_radius, stiffness, damping_wall, damping_pair,
                   tangential_damping, wall_friction, friction, wall_speed, gravity, mass, clamp=False):
    n = pos.shape[0]
    force = np.zeros((n, 2))
    torque = np.zeros(n)
    force[:, 1] -= mass * gravity

    def tangential(v_rel, f_n, mu):
        return -np.sign(v_rel) * min(tangential_damping * abs(v_rel), mu * abs(f_n))

    for i in range(n):
        dist = np.linalg.norm(pos[i])
        h = dist + radius - drum_radius
        if h > 0:
            normal = pos[i] / dist
            tangent = cross_z(normal)
            f_n = stiffness * h + damping_wall * vel[i] @ normal
            if clamp:
                f_n = max(f_n, 0.0)
            v_rel = vel[i] @ tangent + spin[i] * radius - wall_speed
            f_s = tangential(v_rel, f_n, wall_friction)
            force[i] += -f_n * normal + f_s * tangent
            torque[i] += radius * f_s
    for i in range(n):
        for j in range(i + 1, n):
            delta = pos[j] - pos[i]
            dist = np.linalg.norm(delta)
            h = 2 * radius - dist
            if h > 0:
                normal = delta / dist
                tangent = cross_z(normal)
                h_rate = -(vel[j] - vel[i]) @ normal
                f_n = stiffness * h + damping_pair * h_rate
                if clamp:
                    f_n = max(f_n, 0.0)
                v_rel = (vel[i] - vel[j]) @ tangent + (spin[i] + spin[j]) * radius
                f_s = tangential(v_rel, f_n, friction)
                force[i] += -f_n * normal + f_s * tangent
                force[j] -= -f_n * normal + f_s * tangent
                torque[i] += radius * f_s
                torque[j] += radius * f_s
    return force, torque


def step(pos, vel, spin, force, torque, dt, mass, inertia, rotating, forces_at):
    """Velocity Verlet: half kick, drift, forces at (new x, half-step v), half kick."""
    vel = vel + 0.5 * dt * force / mass
    spin = spin + (0.5 * dt * torque / inertia if rotating else 0.0)
    pos = pos + dt * vel
    force, torque = forces_at(pos, vel, spin)
    vel = vel + 0.5 * dt * force / mass
    spin = spin + (0.5 * dt * torque / inertia if rotating else 0.0)
    return pos, vel, spin, force, torque
