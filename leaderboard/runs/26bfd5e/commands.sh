#!/usr/bin/env bash
# The runs pinned at 26bfd5e (Plug's multi-contact fix). From that commit's checkout, with
# insertbench installed from it (or PYTHONPATH=<checkout>), and RUNS a folder holding this
# folder's logs. Two queues, one core each; every step resumes from its log.
RUNS=${RUNS:?set RUNS to the folder of the logs}
# Queue 1: pose-servo. (scripted's Plug rerun is finished: results/scripted-plug.json; the
# leaderboard takes scripted's other five tasks from results/scripted.json, 661ff61, whose task
# records are the current ones.)
queue1() {
  python -m insertbench eval --policy pose-servo --tasks all --episodes 100 --workers 1 \
    --out "$RUNS/pose-servo.json" --resume --quiet
}
# Queue 2 (../ed9561c's noise map, before it, is finished): the envelope's two parts (issue 19 item 11), then
# random and blind-push.
queue2() {
  python benchmarks/envelope.py --modes aloha --clearances 0.28,0.08,0.01 --workers 1 \
    --out "$RUNS/envelope-aloha.jsonl" --resume --figure "$RUNS/envelope-aloha.png"
  python benchmarks/envelope.py --modes rcc,stiff --clearances 0.08 --workers 1 \
    --out "$RUNS/envelope-modes.jsonl" --resume --figure "$RUNS/envelope-modes.png"
  for p in random blind-push; do
    python -m insertbench eval --policy $p --tasks all --episodes 100 --workers 1 --out "$RUNS/$p.json" --resume --quiet
  done
}
queue1 & queue2 & wait
