"""What a finished run shows: the meta-weight studies of Appendices F and G (`weights`),
``vaco data score`` (`scoring`) and the hypergradient's per-sample signal before any network
(`signal`). `vaco.report` builds the tables and figures of a sweep from them."""
