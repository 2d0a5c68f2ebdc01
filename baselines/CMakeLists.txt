# capbench_baselines: filled in by its issue.
