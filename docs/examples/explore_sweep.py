# %% [markdown]
# # Exploring a grid sweep with xarray
#
# A grid sweep (`sweep: {kind: grid, ...}`) is an N-dimensional array of outcomes: one
# dimension per swept dotted key.  `load_sweep(OUTDIR).to_xarray()` gives it as an
# `xarray.Dataset`, so slicing, reductions and plots take one line each.
#
# Run it as a script (`python docs/examples/explore_sweep.py OUTDIR`) or cell by cell in an
# editor that knows `# %%` cells (VS Code, Spyder, Jupyter with jupytext).  Without OUTDIR it
# makes a small grid first (4 wall frictions x 5 drum speeds, one particle, ~20 s on 2 cores):
#
#     drumsweep run grid.yaml -o out/explore      # a grid of your own, then:
#     python docs/examples/explore_sweep.py out/explore
#
# Needs `pip install 'drumsweep[xarray]'`.

# %%
import sys
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # no display needed; the figure is written to a file
import matplotlib.pyplot as plt  # noqa: E402

from drumsweep.analysis import load_sweep  # noqa: E402
from drumsweep.config import parse_config  # noqa: E402
from drumsweep.sweep import execute  # noqa: E402

if len(sys.argv) > 1:
    outdir = Path(sys.argv[1])
else:
    outdir = Path(tempfile.mkdtemp(prefix="explore-")) / "grid"
    execute(parse_config({
        "name": "explore-grid",
        "scene": {"time": {"end": 2.0}},
        "sweep": {"kind": "grid", "contact.wall_friction": [0.3, 0.5, 0.7, 0.9],
                  "drum.omega": {"start": 5.0, "stop": 25.0, "num": 5}},
        "output": {"trajectory": False},
    }), outdir, jobs=2, progress=False)

# %% [markdown]
# ## Load: dimensions are the swept keys, data variables the outcome columns

# %%
ds = load_sweep(outdir).to_xarray()
print(ds)
dims = list(ds.dims)
print("swept:", {d: ds[d].values.tolist() for d in dims})

# %% [markdown]
# ## Slice: one value of the first key, then a reduction over the second
#
# Keys with dots are selected with a dict: `ds.sel({"drum.omega": 15.0})`.

# %%
first, second = dims[0], dims[-1]
one = ds.sel({first: ds[first].values[-1]})
print(f"mean angle at {first} = {one[first].item()}:", one["mean_phi_deg"].values.round(2).tolist())
share = ds["centrifugal"].astype(float).mean(dim=second)
print(f"fraction of centrifugal runs over {second}, per {first}:", share.values.round(2).tolist())

# %% [markdown]
# ## Plot: one outcome against one key, a line per value of the other

# %%
fig, (left, right) = plt.subplots(1, 2, figsize=(9, 3.4), layout="constrained")
ds["mean_phi_deg"].plot.line(x=second, hue=first, ax=left, marker="o")
left.set_title("mean angle after the transient")
ds["centrifugal"].astype(float).plot(x=second, y=first, ax=right, cmap="Blues", vmin=0, vmax=1)
right.set_title("centrifugal (1) or not (0)")
figure = outdir / "explore_sweep.png"
fig.savefig(figure, dpi=120)
print(f"wrote {figure}")
