#!/usr/bin/env bash
# The runs pinned at 26bfd5e (Plug's multi-contact fix). From that commit's checkout, with
# insertbench installed from it (or PYTHONPATH=<checkout>), and RUNS a folder holding this
# folder's logs. scripted starts when the noise map of ../ed9561c has finished (one core each).
RUNS=${RUNS:?set RUNS to the folder of the logs}
python -m insertbench eval --policy pose-servo --tasks all --episodes 100 --workers 1 \
  --out "$RUNS/pose-servo.json" --resume --quiet
python -m insertbench eval --policy scripted --tasks all --episodes 100 --workers 1 \
  --out "$RUNS/scripted.json" --resume --quiet
