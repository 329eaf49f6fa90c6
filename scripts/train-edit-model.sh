#!/bin/bash
# How the shipped edit model (src/csgpt/models/edit) is made: edit triples of the generator's
# families, removals of real parts' features, real parts' holes and pins made wider, narrower or
# moved, then the shipped no-text completion model fine-tuned on all three (it already writes cells;
# the edit rows teach it the remove and change lines and the instruction). The edit model shipped
# now was made from the no-text model of 2026-12-15, before that one was trained longer: run
# today, this script starts from the longer-trained one and makes another edit model.
# Needs `make real-parts` (kept in build/real-parts/). On 2 CPU cores: triples and their conversion
# (about 15 minutes), the rows (5 minutes), the training at one thread (about 70 minutes), the
# evaluation (about 10 minutes).
#
#   bash scripts/train-edit-model.sh [WORK_DIR]
set -euo pipefail
WORK=${1:-build/edit-recipe}
BIN=${BIN:-.venv/bin}
STEPS=${STEPS:-4000}
MORE_STEPS=${MORE_STEPS:-3000}
LONG_STEPS=${LONG_STEPS:-2000}

make real-parts
"$BIN/csgpt" synth --edits -n 1500 -o "$WORK/triples" --seed 0
"$BIN/csgpt" convert "$WORK/triples" -o "$WORK/triple-parts" --workers 2
# One folder, three kinds of rows: the triples' (edits.json), the removals' (removals.json), the holes' (holes.json).
"$BIN/csgpt" dataset "$WORK/triple-parts" --edits "$WORK/triples/edits.jsonl" -o "$WORK/data"
"$BIN/csgpt" dataset mfcad=build/real-parts/mfcad kicad=build/real-parts/kicad abc=build/real-parts/abc-large \
    --removals --removal-max-cells 14 --removals-per-part 3 -o "$WORK/data"
"$BIN/csgpt" dataset kicad=build/real-parts/kicad abc=build/real-parts/abc-large mfcad=build/real-parts/mfcad \
    --holes --removal-max-cells 14 --removals-per-part 3 -o "$WORK/data"

# Three stages: 4000 steps at 1e-3 from the no-text model, then 3000 more at 5e-4 (the eval loss rises
# a little in the second, 0.228 to 0.238, but the edits get better: family edits exact 0.358 to 0.417,
# holes and pins 0.467 to 0.511 on the test split), then 2000 at 3e-4 reading 2,048 tokens, so that
# the parts of up to 14 cells whose prompts are longer than 1,024 tokens (KiCad's) train and edit too.
"$BIN/csgpt" train "$WORK/data" -o "$WORK/model-1" --preset tiny --base-model src/csgpt/models/no-text --no-text \
    --max-steps "$STEPS" --lr 0.001 --warmup-steps 100 --threads 1
"$BIN/csgpt" train "$WORK/data" -o "$WORK/model-2" --preset tiny --base-model "$WORK/model-1" --no-text \
    --max-steps "$MORE_STEPS" --lr 0.0005 --warmup-steps 50 --threads 1
"$BIN/csgpt" train "$WORK/data" -o "$WORK/model" --preset tiny --base-model "$WORK/model-2" --no-text \
    --max-steps "$LONG_STEPS" --lr 0.0003 --warmup-steps 50 --threads 1 --context-length 2048

"$BIN/csgpt" evaluate --task edit --model "$WORK/model" --data "$WORK/data" -o "$WORK/eval"
"$BIN/python" -m csgpt.evaluate.ship "$WORK/model" src/csgpt/models/edit --edit-evaluation "$WORK/eval"
