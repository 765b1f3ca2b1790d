"""What finished runs show, in one place: `report` (``vaco report``: the paper's tables in
its layout, ours beside its numbers, Appendices F-H), the meta-weight studies of Appendices F
and G (`weights.study_run`, the one entry point that the report and the benchmarks call),
``vaco data score`` (`scoring`) and the hypergradient's per-sample signal before any network
(`signal`)."""
