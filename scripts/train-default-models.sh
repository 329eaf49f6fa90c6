#!/bin/bash
# How the default models under src/csgpt/models/ are made, from this repository and the real parts
# (`make real-parts`: MFCAD and ABC from ../shared/data, KiCad's models from Debian; 44 minutes the
# first time, kept in build/real-parts/ after). On 2 idle CPU cores, after real-parts: synth and
# convert (12 minutes), the two datasets (5 minutes), annotate (4 minutes on 2026-12-21), the
# trainings side by side, one thread each: the no-text model's two runs (about 130 minutes) and
# its evaluations (about 25 minutes) beside the text model's two runs (about 100 minutes) and its
# evaluations (over 2 hours: on 2026-12-21 its 200 real pairs were stopped after 142 in 36 minutes,
# the KiCad pairs, last, being the slowest). About 4 to 5 hours in all, over the 3 hours wanted.
#
#   bash scripts/train-default-models.sh [WORK_DIR]
set -euo pipefail
WORK=${1:-build/recipe}
BIN=${BIN:-.venv/bin}
MODELS=src/csgpt/models
REAL="mfcad=build/real-parts/mfcad abc=build/real-parts/abc-large kicad=build/real-parts/kicad"

make real-parts
"$BIN/csgpt" synth -n 2560 -o "$WORK/synth-steps" --seed 0
"$BIN/csgpt" convert "$WORK/synth-steps" -o "$WORK/synth-parts" --workers 2

# The no-text model's data: every pair; the synthetic parts and ABC's (few, and the most varied) weighted 3.
"$BIN/csgpt" dataset synthetic="$WORK/synth-parts" $REAL -o "$WORK/data" --subparts 8 \
    --weight synthetic=3 --weight abc=3 --workers 2
# The text model's data: fewer sub-parts of the large real parts, so that the describer's notes
# (in training phrasings, one per row) take minutes, not hours.
"$BIN/csgpt" dataset synthetic="$WORK/synth-parts" $REAL -o "$WORK/data-text" --subparts 2 \
    --weight abc=2 --workers 2
"$BIN/csgpt" annotate "$WORK/data-text" --annotator describe --phrasings train --workers 2

# Side by side, one torch thread each: tiny models gain little from a second thread. Each model is
# trained longer, in two runs: 5,000 steps more from the first, the learning rate warmed again to
# half its first peak (about 50 minutes more at one thread). The text model's evaluations (200
# pairs of each test split: the real parts' and the synthetic ones') run after its second run.
("$BIN/csgpt" train "$WORK/data" -o "$WORK/model-notext-first" --preset tiny --no-text --max-steps 11000 --threads 1 &&
    "$BIN/csgpt" train "$WORK/data" -o "$WORK/model-notext" --preset tiny --no-text \
        --base-model "$WORK/model-notext-first" --max-steps 5000 --lr 0.001 --warmup-steps 100 --threads 1) &
NOTEXT=$!
"$BIN/csgpt" train "$WORK/data-text" -o "$WORK/model-text-first" --preset tiny --text --pretokenizer words \
    --max-steps 8000 --threads 1
"$BIN/csgpt" train "$WORK/data-text" -o "$WORK/model-text" --preset tiny --text \
    --base-model "$WORK/model-text-first" --max-steps 5000 --lr 0.001 --warmup-steps 100 --threads 1
for kind in real synthetic; do
    "$BIN/csgpt" evaluate --model "$WORK/model-text" --data "$WORK/data-text" --source $kind --limit 200 \
        -o "$WORK/eval-text-$kind"
done
wait $NOTEXT
EVALS=()
for kind in real synthetic; do
    "$BIN/csgpt" evaluate --model "$WORK/model-notext" --data "$WORK/data" --source $kind --limit 200 \
        -o "$WORK/eval-$kind" &
    EVALS+=($!)
done
for pid in "${EVALS[@]}"; do wait "$pid"; done  # each one's failure stops the script

"$BIN/python" -m csgpt.evaluate.ship "$WORK/model-notext" "$MODELS/no-text" \
    --evaluation "$WORK/eval-real" --evaluation "$WORK/eval-synthetic" --tag model
"$BIN/python" -m csgpt.evaluate.ship "$WORK/model-text" "$MODELS/text" \
    --evaluation "$WORK/eval-text-real" --evaluation "$WORK/eval-text-synthetic" --tag model
