"""Riding with the wall on slow drum ramps over the fill: the onset going up from rest, the loss
coming down from a centrifuged bed, their power laws in (1 - fill) against the quasi-2D scaling
(1 - fill)^(-1/4) (Juarez, Chen & Lueptow 2011) and the ring model Omega^2 R sqrt(1 - fill) = g.

    python scripts/bed_ramps.py [--seeds 8] [--fills 0.2 0.3 0.4 0.5 0.6] [--jobs 2]
                                [--data FILE] [--from-data] [--figure docs/figures/bed_riding_ramps.png]

Runs configs/beds/ramp_up.yaml (D = 0.2 m, d = 1 cm, D/d = 20, rotating spheres, mu 0.5, mu_w 0.9;
Omega from 0 to 30 rad/s at 1 rad/s^2 from the settled bed) and configs/beds/ramp_down.yaml (the
same bed held 2 s at 30 rad/s, then Omega from 30 to 5 rad/s at 1 rad/s^2) at every fill and
placement seed 1..K (``scene.seed``), in ``--jobs`` processes (joblib), and keeps each run's riding
series (``bed.RidingRecorder``: the fraction riding with the wall over the last two drum
revolutions, every quarter revolution, against Omega at the window's middle) in FILE (JSON,
default /tmp/drumsweep_bed_ramps.json; ``--from-data`` reads it instead of running).

Prints, per fill and seed, the onset (``omega_riding_up_rad_s``: 95 % riding, the form of
motion's centrifuging) and the loss (``omega_riding_down_rad_s``), both also for every particle
(``bed.riding_thresholds`` at level 1), and the innermost riding particle's depth below the
wall in diameters at each; per fill the means +- standard errors over the seeds beside the ring
model's Omega_ring = sqrt(g / (R sqrt(1 - fill))) (R the drum's radius, R sqrt(1 - fill) the
inner edge of the centrifuged bed; docs/beds.md derives it); per protocol and level the exponent
n of Omega ~ (1 - fill)^n, fitted per seed (least squares in log-log; mean +- standard error over
the seeds) and to the seed means.  ``--figure`` draws the riding fraction against Omega, up and
down, one panel per fill.  docs/beds.md quotes the output.
"""
from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np

from drumsweep import bed, engine
from drumsweep.config import load_config, scene_with
from drumsweep.scene import resolve

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = {"up": ROOT / "configs" / "beds" / "ramp_up.yaml", "down": ROOT / "configs" / "beds" / "ramp_down.yaml"}
FILLS = (0.2, 0.3, 0.4, 0.5, 0.6)
#: The thresholds read from each series: (column, protocol, level).
LEVELS = {"95 %": bed.CENTRIFUGED_FRACTION, "every particle": 1.0}


def scene_of(protocol: str, fill: float, seed: int):
    return resolve(scene_with(load_config(CONFIGS[protocol]).scene, {"particles.fill": fill, "seed": seed}))


def run(protocol: str, fill: float, seed: int) -> dict:
    """One ramp run: its scene's numbers, the threshold columns and the riding series (lists)."""
    scene = scene_of(protocol, fill, seed)
    result = engine.run_scene(scene, keep_trajectory=False)
    series = result.extra.get(bed.RIDING_SERIES_KEY, {})
    return {"protocol": protocol, "fill": fill, "seed": seed, "count": scene.count, "status": result.outcome["status"],
            "drum_radius": scene.drum_radius, "radius": scene.radius, "gravity": scene.gravity,
            "omega_riding_up_rad_s": result.outcome["omega_riding_up_rad_s"],
            "omega_riding_down_rad_s": result.outcome["omega_riding_down_rad_s"],
            "series": {key: [None if isinstance(v, float) and math.isnan(v) else v for v in np.asarray(a).tolist()]
                       for key, a in series.items()}}


def arrays(series: dict) -> dict:
    return {key: np.array([math.nan if v is None else v for v in values], dtype=float)
            for key, values in series.items()}


def threshold(row: dict, level: float) -> tuple[float, float]:
    """(Omega, innermost riding depth [d]) of a run's threshold at ``level``: the onset of an up
    run, the loss of a down run; the depth at the point before the loss (the last riding one)."""
    series = arrays(row["series"])
    up, down = bed.riding_threshold_points(series, level)
    index = up if row["protocol"] == "up" else down
    if index is None:
        return math.nan, math.nan
    riding = index if row["protocol"] == "up" else index - 1
    return float(series["omega"][index]), float(series["innermost_depth"][riding])


def ring_model(fill: float, drum_radius: float, gravity: float) -> float:
    """Omega_ring [rad/s]: the inner edge of a centrifuged bed, at R sqrt(1 - fill), is pressed
    outward at the top from Omega^2 R sqrt(1 - fill) = g on."""
    return math.sqrt(gravity / (drum_radius * math.sqrt(1.0 - fill)))


def fit(fills: np.ndarray, omegas: np.ndarray) -> tuple[float, float]:
    """(n, its standard error) of the least-squares line log Omega = a + n log(1 - fill)."""
    x, y = np.log(1.0 - fills), np.log(omegas)
    coefficients, cov = np.polyfit(x, y, 1, cov="unscaled") if x.size > 2 else (np.polyfit(x, y, 1), None)
    if cov is None:
        return float(coefficients[0]), math.nan
    residual = y - np.polyval(coefficients, x)
    scale = float(residual @ residual) / (x.size - 2)
    return float(coefficients[0]), math.sqrt(cov[0, 0] * scale)


def mean_error(values: list[float]) -> tuple[float, float, int]:
    finite = np.array([v for v in values if math.isfinite(v)])
    if not finite.size:
        return math.nan, math.nan, 0
    error = float(finite.std(ddof=1) / math.sqrt(finite.size)) if finite.size > 1 else math.nan
    return float(finite.mean()), error, int(finite.size)


def report(rows: list[dict], fit_fills: list[float] | None = None) -> None:
    fills = sorted({row["fill"] for row in rows})
    fitted = sorted(fit_fills) if fit_fills else fills
    seeds = sorted({row["seed"] for row in rows})
    by = {(row["protocol"], row["fill"], row["seed"]): row for row in rows}
    some = rows[0]
    print("Per run [rad/s]; the innermost riding particle's depth below the wall [d] in brackets "
          "(at the onset; at the last point riding before the loss):\n")
    print("| fill | N | seed | onset 95 % | loss 95 % | onset, every particle | loss, every particle |")
    print("|---|---|---|---|---|---|---|")
    values: dict[tuple[str, str], dict[float, list[float]]] = {}
    for fill in fills:
        for seed in seeds:
            cells = []
            for name, level in LEVELS.items():
                for protocol in ("up", "down"):
                    row = by.get((protocol, fill, seed))
                    omega, depth = threshold(row, level) if row else (math.nan, math.nan)
                    values.setdefault((protocol, name), {}).setdefault(fill, []).append(omega)
                    cells.append("-" if math.isnan(omega) else f"{omega:.2f} ({depth:.1f})")
            count = by[("up", fill, seed)]["count"] if ("up", fill, seed) in by else "-"
            print(f"| {fill:g} | {count} | {seed} | " + " | ".join(cells) + " |")
    print("\nMeans +- standard errors over the seeds (found / seeds) [rad/s], and the ring model:\n")
    header = [f"{'onset' if p == 'up' else 'loss'} {name}" for name in LEVELS for p in ("up", "down")]
    print("| fill | " + " | ".join(header) + " | ring model sqrt(g / (R sqrt(1 - fill))) |")
    print("|---" * (len(header) + 2) + "|")
    for fill in fills:
        cells = []
        for name in LEVELS:
            for protocol in ("up", "down"):
                mean, error, found = mean_error(values[(protocol, name)][fill])
                cells.append(f"{mean:.2f} +- {error:.2f} ({found}/{len(seeds)})")
        ring = ring_model(fill, some["drum_radius"], some["gravity"])
        print(f"| {fill:g} | " + " | ".join(cells) + f" | {ring:.2f} |")
    print(f"\nExponent n of Omega ~ (1 - fill)^n over fills {', '.join(f'{f:g}' for f in fitted)} "
          "(Juarez, Chen & Lueptow and the ring model: -0.25):\n")
    print("| threshold | per seed: mean +- standard error (seeds) | range over seeds | fit to the means +- its error |")
    print("|---|---|---|---|")
    for name in LEVELS:
        for protocol in ("up", "down"):
            per_seed = []
            for seed in seeds:
                omegas = np.array([values[(protocol, name)][fill][seeds.index(seed)] for fill in fitted])
                if np.all(np.isfinite(omegas)):
                    per_seed.append(fit(np.array(fitted), omegas)[0])
            mean, error, found = mean_error(per_seed)
            means = np.array([mean_error(values[(protocol, name)][fill])[0] for fill in fitted])
            n, n_error = fit(np.array(fitted), means) if np.all(np.isfinite(means)) else (math.nan, math.nan)
            spread = f"{min(per_seed):+.3f} to {max(per_seed):+.3f}" if per_seed else "-"
            print(f"| {'onset' if protocol == 'up' else 'loss'} {name} | {mean:+.3f} +- {error:.3f} ({found}) | "
                  f"{spread} | {n:+.3f} +- {n_error:.3f} |")
    ring = np.array([ring_model(f, some["drum_radius"], some["gravity"]) for f in fitted])
    print(f"\nRing model over these fills: n = {fit(np.array(fitted), ring)[0]:+.3f}; R = {some['drum_radius']:g} m.")
    print("\nEach mean over the ring model's Omega_ring:\n")
    print("| fill | " + " | ".join(header) + " |")
    print("|---" * (len(header) + 1) + "|")
    for fill in fills:
        ring_value = ring_model(fill, some["drum_radius"], some["gravity"])
        cells = [f"{mean_error(values[(p, name)][fill])[0] / ring_value:.2f}"
                 for name in LEVELS for p in ("up", "down")]
        print(f"| {fill:g} | " + " | ".join(cells) + " |")


class WallLayer:
    """What the wall layer of a bed on the ramp up does, per Omega bin: its particles (centres
    within half a radius of a particle touching the wall), their orbit rate and spin over Omega
    (a sphere carried by the wall turns at 1 and 1, one rolling on it in place spins at R / r),
    and the orbit rate over Omega of the particles inside it; gathered from a run's chunks."""

    BINS = tuple(range(6, 26, 2))

    def __init__(self, scene):
        from drumsweep import kernels as k
        from drumsweep.outcome import profile

        self.scene, self.profile, self.omegas = scene, profile(scene), k.drum_omegas
        # per bin: samples, wall-layer particle-samples, their orbit / Omega and spin / Omega summed,
        # the inner particle-samples' orbit / Omega summed, inner particle-samples
        self.sums = {w: np.zeros(6) for w in self.BINS}

    def add(self, chunk) -> None:
        scene = self.scene
        time = chunk.step * scene.dt
        omega = self.omegas(time, self.profile)
        rho = np.hypot(chunk.pos[..., 0], chunk.pos[..., 1])
        orbit = (chunk.pos[..., 0] * chunk.vel[..., 1] - chunk.pos[..., 1] * chunk.vel[..., 0]) / rho**2
        wall = rho > scene.drum_radius - 1.5 * scene.radius
        for w in self.BINS:
            rows = np.abs(omega - w) < 0.5
            if not rows.any():
                continue
            scale = omega[rows][:, None]
            outer, inner = wall[rows], ~wall[rows]
            self.sums[w] += [rows.sum(), outer.sum(), (orbit[rows] / scale)[outer].sum(),
                             (chunk.spin[rows] / scale)[outer].sum(), (orbit[rows] / scale)[inner].sum(), inner.sum()]

    def row(self, w: int) -> str:
        samples, count, orbit, spin, inner, inside = self.sums[w]
        if not samples or not count:
            return "- | - | - | -"
        return (f"{count / samples:.1f} | {orbit / count:.2f} | {spin / count:.2f} | "
                + (f"{inner / inside:.2f}" if inside else "-"))


def diagnose(fills: list[float], seed: int) -> None:
    """The ramp up of each fill at one seed, its wall layer per Omega bin (``WallLayer``)."""
    layers = {}
    for fill in fills:
        scene = scene_of("up", fill, seed)
        pos, vel, spin = engine.start_state(scene)
        params, iparams = engine.kernel_parameters(scene)
        layers[fill] = WallLayer(scene)
        engine.run_kernel(pos, vel, spin, params, iparams, engine.contact_laws(scene), engine.particle_sizes(scene),
                          lambda chunk, first, layer=layers[fill]: layer.add(chunk), engine.ring_capacity(scene),
                          engine.chunk_samples(scene))
    print(f"\nThe wall layer on the ramp up, seed {seed}: per fill its particles, their orbit rate / Omega and "
          "spin / Omega, and the orbit rate / Omega of the particles inside it (samples within 0.5 rad/s):\n")
    print("| Omega [rad/s] | " + " | ".join(f"fill {f:g}: wall layer | orbit | spin | inside: orbit" for f in fills)
          + " |")
    print("|---" * (1 + 4 * len(fills)) + "|")
    for w in WallLayer.BINS:
        print(f"| {w} | " + " | ".join(layers[f].row(w) for f in fills) + " |")


def losses(fills: list[float], seed: int) -> None:
    """The ramp down of each fill at one seed: the particles not riding with the wall at the
    every-particle loss point, and how they moved over its window."""
    from drumsweep import kernels as k
    from drumsweep.outcome import profile

    print(f"\nThe every-particle loss on the ramp down, seed {seed}: the particles not riding there, their advance "
          "over the drum's turn and their depth below the wall [d] over the window:\n")
    print("| fill | loss [rad/s] | particle | advance / turn | depth at the start | at the end | least | most |")
    print("|---|---|---|---|---|---|---|---|")
    for fill in fills:
        scene = scene_of("down", fill, seed)
        pos, vel, spin = engine.start_state(scene)
        params, iparams = engine.kernel_parameters(scene)
        samples, _ = engine.sampled_run(pos, vel, spin, params, iparams, engine.contact_laws(scene),
                                        engine.particle_sizes(scene))
        time = samples.step * scene.dt
        recorder = bed.RidingRecorder(scene)
        recorder.add(time, samples.pos, samples.phi, samples.drum, k.drum_omegas(time, profile(scene)), samples.step)
        series = recorder.series()
        _, point = bed.riding_threshold_points(series, 1.0)
        if point is None:
            print(f"| {fill:g} | - | | | | | | |")
            continue
        first, last = np.searchsorted(time, [series["window_start_time"][point], series["time"][point]])
        rho = np.hypot(samples.pos[first:last + 1, :, 0], samples.pos[first:last + 1, :, 1])
        depth = (scene.drum_radius - rho) / (2.0 * scene.radius)
        advance = samples.phi[last] - samples.phi[first]
        turn = samples.drum[last] - samples.drum[first]
        off = np.nonzero(~bed.riding(advance, turn, rho.max(axis=0) - rho.min(axis=0), scene.min_orbit_rate,
                                     scene.radius))[0]
        for i in off:
            print(f"| {fill:g} | {series['omega'][point]:.2f} | {i} | {advance[i] / turn:.2f} | {depth[0, i]:.2f} | "
                  f"{depth[-1, i]:.2f} | {depth[:, i].min():.2f} | {depth[:, i].max():.2f} |")


def figure(rows: list[dict], path: Path) -> None:
    from drumsweep import plot

    fills = sorted({row["fill"] for row in rows})
    with plot.paper_style():
        fig, axes = plot.new_figure((1.45 * len(fills) + 0.5, 2.1), 1, len(fills), sharey=True)
        for ax, fill in zip(np.atleast_1d(axes), fills):
            for row in rows:
                if row["fill"] != fill or not row["series"]:
                    continue
                color = "C0" if row["protocol"] == "up" else "C3"
                label = None
                if row["seed"] == min(r["seed"] for r in rows):
                    label = "ramp up from rest" if row["protocol"] == "up" else "ramp down, centrifuged"
                plot.plot_bed_riding(arrays(row["series"]), ax, color=color, label=label, lw=0.5)
            some = rows[0]
            ax.axvline(ring_model(fill, some["drum_radius"], some["gravity"]), color="k", lw=0.6, ls=":")
            ax.set_title(f"fill {fill:g}", fontsize=7)
            ax.set_xlim(5, 30)
            if ax is not np.atleast_1d(axes)[0]:
                ax.set_ylabel("")
            ax.set_xlabel("$\\Omega$ (rad/s)")
        np.atleast_1d(axes)[0].legend(fontsize=5.5, loc="center left")
        plot.save(fig, path)
    print(f"wrote {path}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seeds", type=int, default=8, help="placement seeds 1..K")
    parser.add_argument("--fills", type=float, nargs="*", default=list(FILLS))
    parser.add_argument("--jobs", type=int, default=2, help="processes (joblib)")
    parser.add_argument("--data", type=Path, default=Path("/tmp/drumsweep_bed_ramps.json"))
    parser.add_argument("--from-data", action="store_true", help="read --data instead of running")
    parser.add_argument("--figure", type=Path, help="draw the riding fractions into this file")
    parser.add_argument("--diagnose", type=int, metavar="SEED",
                        help="instead: the wall layer on the ramp up of each fill at this seed (WallLayer)")
    parser.add_argument("--losses", type=int, metavar="SEED",
                        help="instead: the particles not riding at each fill's every-particle loss at this seed")
    parser.add_argument("--fit-fills", type=float, nargs="*", help="fit the exponents over these fills only")
    args = parser.parse_args()
    if args.diagnose is not None:
        diagnose(args.fills, args.diagnose)
        return
    if args.losses is not None:
        losses(args.fills, args.losses)
        return
    if args.from_data:
        rows = json.loads(args.data.read_text())
    else:
        points = [(p, fill, seed) for seed in range(1, args.seeds + 1) for fill in args.fills for p in ("up", "down")]
        from joblib import Parallel, delayed

        rows = Parallel(n_jobs=args.jobs)(delayed(run)(*point) for point in points)
        args.data.write_text(json.dumps(rows))
        print(f"wrote {args.data}")
    report(rows, args.fit_fills)
    if args.figure:
        figure(rows, args.figure)


if __name__ == "__main__":
    main()
