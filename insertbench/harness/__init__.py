"""Evaluation harness: the policy protocol, the Algorithm-1 executor for relative-pose
policies, the episode runner, the results schema and the leaderboard."""
