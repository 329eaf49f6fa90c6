#!/bin/bash
# How the default models under src/csgpt/models/ are made, from nothing but this repository.
# About 1.5 hours on 2 idle CPU cores: synth (1 min), convert (10-30 min), annotate (6 min),
# two tiny-preset trainings (8,000 and 6,000 steps, about 23 and 17 minutes), and an evaluation
# of each on 60 test pairs (about 15 minutes).
#
#   bash scripts/train-default-models.sh [WORK_DIR]
set -euo pipefail
WORK=${1:-corpus}
BIN=${BIN:-.venv/bin}
MODELS=src/csgpt/models

"$BIN/csgpt" synth -n 2560 -o "$WORK/steps" --seed 0
"$BIN/csgpt" build "$WORK/steps" -o "$WORK/data" --variant order --seed 0
# The text model's data: the same pairs, each with the offline describer's text.
rm -rf "$WORK/data-text" && mkdir -p "$WORK/data-text"
cp "$WORK"/data/*.parquet "$WORK/data/dataset.json" "$WORK/data-text/"
"$BIN/csgpt" annotate "$WORK/data-text" --annotator describe

"$BIN/csgpt" train "$WORK/data" -o "$WORK/model-notext" --preset tiny --no-text --max-steps 8000
"$BIN/csgpt" train "$WORK/data-text" -o "$WORK/model-text" --preset tiny --text --max-steps 6000

"$BIN/csgpt" evaluate --model "$WORK/model-notext" --text-model "$WORK/model-text" --data "$WORK/data-text" \
    --limit 60 -o "$WORK/eval"

"$BIN/python" -m csgpt.evaluate.ship "$WORK/model-notext" "$MODELS/no-text" --evaluation "$WORK/eval"
"$BIN/python" -m csgpt.evaluate.ship "$WORK/model-text" "$MODELS/text" --evaluation "$WORK/eval"
