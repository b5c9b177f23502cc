#!/usr/bin/env bash
# Reproduce the figures of Ristow (1998) with drumsweep and write docs/paper-comparison.md.
#
#   scripts/reproduce_paper.sh            # fresh run into out/paper (deletes out/paper first)
#   scripts/reproduce_paper.sh --resume   # keep out/paper: finished runs are not recomputed
#
# Runs every config of configs/paper/ with `drumsweep run ... -j $JOBS` (default 2), draws the
# figures of each output folder with `drumsweep plot` (into out/paper/<name>/figures), makes
# one animation, then scripts/paper_comparison.py writes docs/paper-comparison.md and the
# comparison figures in docs/figures/, with the wall time of all this and the disk size of
# out/paper.  The steps of the last report took 24 minutes on 2 cores (the Fig. 6b sweeps and the
# two calibrations most of it; docs/paper-comparison.md lists each) and 213 MB on disk.
# Environment: OUT (default out/paper), JOBS (default 2), DOC (default docs/paper-comparison.md),
# FIGURES (default docs/figures).
set -euo pipefail

cd "$(dirname "$0")/.."
OUT=${OUT:-out/paper}
JOBS=${JOBS:-2}
DOC=${DOC:-docs/paper-comparison.md}
FIGURES=${FIGURES:-docs/figures}
RESUME=0
for arg in "$@"; do
    case "$arg" in
        --resume) RESUME=1 ;;
        -h|--help) sed -n '2,14p' "$0"; exit 0 ;;
        *) echo "reproduce_paper.sh: unknown argument $arg (try --help)" >&2; exit 2 ;;
    esac
done

if [[ $RESUME -eq 0 && -d "$OUT" ]]; then
    rm -rf -- "$OUT"
fi
mkdir -p "$OUT"
TIMINGS="$OUT/timings.tsv"
: > "$TIMINGS"
began=$(date +%s.%N)

step() {  # step NAME COMMAND...: run, time, log
    local name=$1; shift
    local t0 t1
    t0=$(date +%s.%N)
    echo "== $name: $*" >&2
    "$@"
    t1=$(date +%s.%N)
    printf "%s\t%s\n" "$name" "$(awk "BEGIN {print $t1 - $t0}")" >> "$TIMINGS"
}

# Configs in the order of the paper's figures, then the checks the comparison uses.
CONFIGS=(fig1b fig2a fig2b fig3a fig3a_low_shear fig3b fig4 fig4_mu0.47 fig5 fig6a fig6b fig6b_corotation fig6b_mu0_grid)
for name in "${CONFIGS[@]}"; do
    step "drumsweep run configs/paper/$name.yaml" \
        drumsweep run "configs/paper/$name.yaml" -o "$OUT/$name" -j "$JOBS" --no-progress
done
# Fig. 3a and a reduced Fig. 6b under the contact laws beyond the paper's (their section of the
# comparison reads the summaries; no per-figure plots).
LAW_CONFIGS=(fig3a_spring fig3a_hertz fig6b_viscous fig6b_spring fig6b_rolling fig6b_hertz)
for name in "${LAW_CONFIGS[@]}"; do
    step "drumsweep run configs/paper/$name.yaml" \
        drumsweep run "configs/paper/$name.yaml" -o "$OUT/$name" -j "$JOBS" --no-progress
done

# The paper's Fig. 3a points fitted over gamma_s, e_n, the tangential law and where the wall
# speed is taken (its section of the comparison reads calibration.yaml and calibration.csv).
step "drumsweep calibrate configs/paper/calibrate_fig3a.yaml" \
    drumsweep calibrate configs/paper/calibrate_fig3a.yaml -o "$OUT/calibrate_fig3a" -j "$JOBS" --no-progress
# The paper's Fig. 6b N_c at its observation time (3 s), fitted over the criterion's threshold.
step "drumsweep calibrate configs/paper/calibrate_fig6b.yaml" \
    drumsweep calibrate configs/paper/calibrate_fig6b.yaml -o "$OUT/calibrate_fig6b" -j "$JOBS" --no-progress

plot_column() {  # the outcome a grid's map shows
    case "$1" in
        fig2a) echo "--column first_turning_point_deg" ;;
        fig2b) echo "--column mean_phi_deg" ;;
        fig6b_mu0_grid) echo "--column orbit_rate" ;;
        *) echo "" ;;
    esac
}
for name in "${CONFIGS[@]}"; do
    # shellcheck disable=SC2046
    step "drumsweep plot $OUT/$name" drumsweep plot "$OUT/$name" $(plot_column "$name") > /dev/null
done

# One animation: the N = 20 ring of Fig. 5 (the last run of that grid).
mkdir -p "$FIGURES"
ring=$(python -c "import sys, pandas as pd; print(pd.read_csv(sys.argv[1])['run_id'].iloc[-1])" "$OUT/fig5/results.csv")
step "drumsweep animate (Fig. 5, N = 20)" \
    drumsweep animate "$OUT/fig5/runs/$ring.h5" -o "$FIGURES/fig5_N20.gif" --max-frames 80 --fps 12 --dpi 70

ended=$(date +%s.%N)
elapsed=$(awk "BEGIN {print $ended - $began}")
python scripts/paper_comparison.py --out "$OUT" --doc "$DOC" --figures "$FIGURES" \
    --wall-time "$elapsed" --jobs "$JOBS" --timings "$TIMINGS"
du -sh "$OUT" >&2
