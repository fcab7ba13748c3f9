#!/usr/bin/env bash
# The runs pinned at 26bfd5e (Plug's multi-contact fix). From that commit's checkout, with
# insertbench installed from it (or PYTHONPATH=<checkout>), and RUNS a folder holding this
# folder's logs. scripted reruns only Plug (its physics changed at 26bfd5e): the leaderboard
# takes scripted's other five tasks from results/scripted.json (661ff61), whose task records
# are the current ones. The two commands can run at once (one core each).
RUNS=${RUNS:?set RUNS to the folder of the logs}
python -m insertbench eval --policy pose-servo --tasks all --episodes 100 --workers 1 \
  --out "$RUNS/pose-servo.json" --resume --quiet
python -m insertbench eval --policy scripted --tasks InsertBench/Plug-v1 --episodes 100 --workers 1 \
  --out "$RUNS/scripted-plug.json" --resume --quiet
