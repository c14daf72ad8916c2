"""The run: one generation's loop, the schedule of stages, the validation pick, the
weight refinement, the run's state (its one writer) and its files and reports."""
