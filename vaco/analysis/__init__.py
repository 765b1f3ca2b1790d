"""Tables, plots and meta-weight studies built from run outputs."""
