# capbench_planners: filled in by its issue.
